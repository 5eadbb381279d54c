"""Task planning on cg+ (paper section IV): the short driver over edits, dependencies and the sort.

:func:`plan_task` turns the initial scene and a full goal configuration
into an action sequence: the edit operations give the moves and status
changes (:mod:`.edits`, IV-A); the sort with its repair loop
(:mod:`.sort`, IV-C) orders them under the temporal constraints
(:mod:`.dependencies`, IV-B) until every step is valid.
"""

from __future__ import annotations

import time

import numpy as np

from ..constraints import Constraints
from ..errors import PlanningTimeout, Status
from ..graph import ROOT, ContactGraph
from ..problem import Goal, Plan, apply_action
from ..utils import Deadline
from . import greedy
from .edits import Move, MoveKind, edit_cost, edit_operations, final_status, goal_moves, reoriented, same_pose
from .sort import sort_with_repairs
from .sweeps import clear_sweeps, configured

_SORT_SHARE_S = 8.0
"""Seconds the sort may take first, at most half of what is left, when the forward search (:mod:`.greedy`) may follow."""
_FORWARD_S = 20.0
"""Seconds the forward search may take next, at most half of what is left; the sort has the rest."""

_ATTEMPTS = 3
"""Searches before giving up: each with 4x the intermediate-pose samples, 2x the repairs and one more aside
move in a row per object than the last."""


def _reaches_goal(g0: ContactGraph, gg: ContactGraph, actions, status: dict) -> str | None:
    g = g0.copy()
    for a in actions:
        apply_action(g, a)
    for o in gg.nodes:
        if g.parent[o] != gg.parent[o] or g.surface[o] != gg.surface[o]:
            return f"{o} does not end at its goal pose"
        if g.pose[o] is not gg.pose[o] and not same_pose(g.pose[o], gg.pose[o]):  # the same array: unmoved
            return f"{o} does not end at its goal pose"
    bad = [c for c, s in status.items() if g.status.get(c) != s]
    return f"{', '.join(bad)} do not end with the goal status" if bad else None


def plan_task(
    g0: ContactGraph,
    gg: ContactGraph,
    goal: Goal,
    *,
    seed=0,
    time_limit: float | Deadline | None = None,
    tries: int = 200,
    max_repairs: int | None = None,
    margin: float = 0.0,
    constraints: Constraints | None = None,
) -> Plan:
    """Plan the actions that turn ``g0`` into ``gg`` (paper section IV).

    Parameters
    ----------
    g0 : ContactGraph
        The initial scene ``cg_0^+``.
    gg : ContactGraph
        The goal configuration ``cg_g^+``: same objects, every one with a
        parent, surface and world pose (from goal synthesis).
    goal : Goal
        The rough goal; its ``status`` gives the final container statuses
        (an unlisted container keeps its initial status).
    seed : int
        Seeds the intermediate poses; the same seed gives the same plan.
    time_limit : float or Deadline, optional
        Seconds, or the caller's running deadline; the plan's status is
        ``timeout`` when they run out.
    tries : int
        Samples per swap surface for an intermediate pose.
    max_repairs : int, optional
        Bound on the repairs of the order (default: 4 per move + 8).
    margin : float
        The planner's stability margin (m): a movable support that
        a place loads keeps the centre of mass of its load this deep inside
        its real contact, in every intermediate state. When no order keeps
        it, the search runs again without it (R4 alone), so the margin never
        turns a solvable problem into a failure.
    constraints : cgplus.constraints.Constraints, optional
        What the arm learnt: each ``MoveFirst(blocker, object)``
        orders a move of ``blocker`` before every move of ``object`` (a
        blocker that has no move of its own is put aside first and brought
        back after); no intermediate pose of an object lies in one of its
        ``ExcludedRegion``, and a goal pose that does is a failure of this
        configuration (``gave-up``: goal synthesis is asked for another).

    Returns
    -------
    Plan
        ``solved`` with actions, else ``timeout``, ``gave-up`` or ``error``
        with a reason; never ``infeasible``: a failure on one goal
        configuration proves nothing about the goal (another configuration
        may be ordered, :func:`cgplus.pipeline.plan` asks for one). A search
        that ran out of repairs or temporary poses is tried again, larger,
        then ``gave-up``; a goal configuration that misses the goal is an
        ``error`` (a bug of goal synthesis). ``timings["planning"]`` in
        seconds; ``stats``: ``actions``, ``edit_cost``, ``nodes_expanded``,
        ``repairs``, ``sorts``.

    Raises
    ------
    ValueError
        When ``gg`` is not a configuration of ``g0``'s objects (different
        objects, one without a parent, a fixture that moves).
    """
    t0 = time.perf_counter()
    deadline = Deadline.of(time_limit)
    stats = {"actions": 0, "edit_cost": 0.0, "nodes_expanded": 0, "repairs": 0, "sorts": 0}

    def finish(status: Status, actions=(), reason=None) -> Plan:
        stats["actions"] = len(actions)
        return Plan(
            status,
            list(actions),
            reason,
            seed=seed,
            goal_scene=gg,
            timings={"planning": time.perf_counter() - t0},
            stats=stats,
        )

    status = final_status(g0, gg, goal.status)
    gg = configured(gg, status)  # doors and drawers where they end (a drawer's load with it)
    ops = edit_operations(g0, gg, status)
    end = gg.copy()
    end.status.update(status)
    unmet = goal.unmet(end)
    if unmet:
        why = f"internal error: the goal configuration does not satisfy: {', '.join(unmet)}"
        return finish(Status.ERROR, reason=why)
    stats["edit_cost"] = edit_cost(ops)
    constraints = Constraints() if constraints is None else constraints
    for r in constraints.regions:
        if r.object in gg.nodes and np.linalg.norm(gg.pose[r.object][:3, 3] - np.asarray(r.center, float)) < r.radius:
            return finish(Status.GAVE_UP, reason=f"the goal pose of {r.object} lies in an excluded region ({r.reason})")
    moves = clear_sweeps(g0, gg, goal_moves(ops), status)  # what stands in a door's swing goes aside first
    moves, first = move_first(g0, gg, moves, constraints.move_first)
    moving = {m.object for m in moves}
    # ride-along is worth trying only when some moving parent is not re-oriented and carries a moving child
    can_ride = any(p in moving and not reoriented(g0, gg, p) for o in moving for p in g0.ancestors(o))
    limit = max_repairs if max_repairs is not None else 4 * len(moves) + 8
    res = None
    # moves only (a tight table, blocksworld): the sort gets a share of the time, then the forward search
    # (.greedy), then the sort again with what is left
    forward = greedy.applicable(g0, gg, status) and not constraints.move_first

    def sort(dl: Deadline, salt: int = 0):
        res = None
        # with the margin first; failing that (no proof: the margin is the planner's, not R4's) without it
        for m in (margin, 0.0) if margin > 0 else (0.0,):
            # a search that ran out of repairs or poses proves nothing: try again harder while time is left
            for attempt in range(_ATTEMPTS):
                k = attempt + salt
                res = sort_with_repairs(
                    g0,
                    gg,
                    moves,
                    status,
                    seed=seed if k == 0 or not isinstance(seed, int) else [seed, k],
                    deadline=dl,
                    tries=tries * 4**attempt,
                    asides=2 + attempt,
                    max_repairs=limit * 2**attempt,
                    ride_along=(True, False) if can_ride else (False,),
                    margin=m,
                    extra=first,
                    regions=constraints.regions,
                )
                stats["nodes_expanded"] += res.nodes_expanded
                stats["repairs"] += res.repairs_applied
                stats["sorts"] += res.sorts
                if res.status is Status.SOLVED or not res.gave_up:
                    break
            if res.status is Status.SOLVED:
                stats["margin"] = m
                break
        return res

    def share(seconds: float) -> Deadline:
        return Deadline(min(seconds, deadline.remaining() / 2)) if deadline.remaining() > 2 * seconds else deadline

    res = None
    try:
        if not forward:
            res = sort(deadline)
        else:
            for phase in ("sort", "forward", "sort again"):
                dl = deadline if phase == "sort again" else share(_SORT_SHARE_S if phase == "sort" else _FORWARD_S)
                try:
                    if phase == "forward":
                        acts = greedy.greedy_plan(
                            g0, gg, seed=seed, deadline=dl, margin=margin, regions=constraints.regions
                        )
                        if acts is not None:
                            stats["forward_search"] = True
                            why = _reaches_goal(g0, gg, acts, status)
                            if why is None:
                                return finish(Status.SOLVED, acts)
                            why = f"internal error: the forward search's plan misses the goal: {why}"
                            return finish(Status.ERROR, reason=why)
                        continue
                    out = sort(dl, salt=0 if phase == "sort" else _ATTEMPTS)
                    res = out
                    if out.status is Status.SOLVED:
                        break
                except PlanningTimeout:
                    if dl is deadline or deadline.expired():
                        raise
    except PlanningTimeout as e:
        return finish(Status.TIMEOUT, reason=str(e))
    if res is None:
        why = "neither the sort nor the forward search found a plan in their shares of the time"
        return finish(Status.GAVE_UP, reason=why)
    if res.status is Status.SOLVED:
        why = _reaches_goal(g0, gg, res.actions, status)
        if why is None:
            return finish(Status.SOLVED, res.actions)
        return finish(Status.ERROR, reason=f"internal error: the sorted plan misses the goal: {why}")
    if res.gave_up:
        spent = (
            f"the budget of {limit * 2 ** (_ATTEMPTS - 1)} repairs of the order is spent, " if res.budget_spent else ""
        )
        return finish(
            Status.GAVE_UP,
            reason=f"gave up after {_ATTEMPTS} searches of growing size ({spent}no proof of infeasibility): {res.reason}",
        )
    # every order of these moves failed: this configuration, with these moves, proves nothing about the goal
    why = res.reason or "no valid order of the actions"
    return finish(Status.GAVE_UP, reason=f"no order of the moves to this goal configuration: {why}")


def move_first(
    g0: ContactGraph, gg: ContactGraph, moves: list[Move], rules
) -> tuple[list[Move], list[tuple[int, int]]]:
    """The moves and ordering constraints ``(a, b)`` (move ``a`` before move ``b``) of the arm's ``MoveFirst`` rules.

    ``blocker`` moves before every move of ``object``: its first move does,
    or, when it has none (it stays where it is), an aside move of it before
    and a move back to its goal pose after. A rule whose object does not
    move, or whose blocker is a fixture, orders nothing.
    """
    moves, extra = list(moves), []
    for r in rules:
        mine = [m for m in moves if m.object == r.object]
        if not mine or r.blocker == r.object or r.blocker not in g0.nodes or not g0.nodes[r.blocker].movable:
            continue
        b = r.blocker
        while (
            g0.parent.get(b) not in (None, ROOT)
            and g0.nodes[g0.parent[b]].movable
            and not any(m.object == b for m in moves)
        ):
            b = g0.parent[b]  # a blocker on a stack that stays: the stack's lowest movable support leaves
        theirs = [m for m in moves if m.object == b]
        if not theirs:
            nid = max((m.id for m in moves), default=-1) + 1
            theirs = [
                Move(nid, b, MoveKind.ASIDE),
                Move(nid + 1, b, MoveKind.GOAL, gg.parent[b], gg.surface[b], gg.pose[b]),
            ]
            moves += theirs
            extra += [(m.id, theirs[1].id) for m in mine]
        extra += [(theirs[0].id, m.id) for m in mine]
    return moves, list(dict.fromkeys(extra))
