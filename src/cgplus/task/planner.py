"""Task planning on cg+ (paper section IV): the short driver over edits, dependencies and the sort.

:func:`plan_task` turns the initial scene and a full goal configuration
into an action sequence: the edit operations give the moves and status
changes (:mod:`.edits`, IV-A); the sort with its repair loop
(:mod:`.sort`, IV-C) orders them under the temporal constraints
(:mod:`.dependencies`, IV-B) until every step is valid.
"""

from __future__ import annotations

import time

from ..errors import PlanningTimeout, Status
from ..graph import ContactGraph
from ..problem import Goal, Plan, apply_action
from ..utils import Deadline
from .edits import edit_cost, edit_operations, final_status, goal_moves, reoriented, same_pose
from .sort import sort_with_repairs
from .sweeps import clear_sweeps, configured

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
        The planner's stability margin (m, issue 12): a movable support that
        a place loads keeps the centre of mass of its load this deep inside
        its real contact, in every intermediate state. When no order keeps
        it, the search runs again without it (R4 alone), so the margin never
        turns a solvable problem into a failure.

    Returns
    -------
    Plan
        ``solved`` with actions, else ``infeasible``, ``timeout``,
        ``gave-up`` or ``error`` with a reason. ``infeasible`` only when
        every order of ``(P, C)`` failed with no repair left and no aside
        move involved; a search that ran out of repairs or temporary poses
        is tried again, larger, then ``gave-up`` (written as ``timeout`` in
        a plan file). ``timings["planning"]`` in seconds; ``stats``:
        ``actions``, ``edit_cost``, ``nodes_expanded``, ``repairs``, ``sorts``.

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
        return finish(Status.INFEASIBLE, reason=f"the goal configuration does not satisfy: {', '.join(unmet)}")
    stats["edit_cost"] = edit_cost(ops)
    moves = clear_sweeps(g0, gg, goal_moves(ops), status)  # what stands in a door's swing goes aside first
    moving = {m.object for m in moves}
    # ride-along is worth trying only when some moving parent is not re-oriented and carries a moving child
    can_ride = any(p in moving and not reoriented(g0, gg, p) for o in moving for p in g0.ancestors(o))
    limit = max_repairs if max_repairs is not None else 4 * len(moves) + 8
    res = None
    try:
        # with the margin first; failing that (no proof: the margin is the planner's, not R4's) without it
        for m in (margin, 0.0) if margin > 0 else (0.0,):
            # a search that ran out of repairs or poses proves nothing: try again harder while time is left
            for attempt in range(_ATTEMPTS):
                res = sort_with_repairs(
                    g0,
                    gg,
                    moves,
                    status,
                    seed=seed if attempt == 0 or not isinstance(seed, int) else [seed, attempt],
                    deadline=deadline,
                    tries=tries * 4**attempt,
                    asides=2 + attempt,
                    max_repairs=limit * 2**attempt,
                    ride_along=(True, False) if can_ride else (False,),
                    margin=m,
                )
                stats["nodes_expanded"] += res.nodes_expanded
                stats["repairs"] += res.repairs_applied
                stats["sorts"] += res.sorts
                if res.status is Status.SOLVED or not res.gave_up:
                    break
            if res.status is Status.SOLVED:
                stats["margin"] = m
                break
    except PlanningTimeout as e:
        return finish(Status.TIMEOUT, reason=str(e))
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
    return finish(Status.INFEASIBLE, reason=res.reason or "no valid order of the actions")
