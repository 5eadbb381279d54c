"""Task planning on cg+ (paper section IV): edit path, temporal dependencies, topological sort.

:func:`plan_task` turns the initial scene and a full goal configuration
into an action sequence: the edit operations give the moves and status
changes (IV-A), the temporal dependencies order them (IV-B), and the sort
finds an order whose every step is valid, repairing the order with the swap
surface when placements block each other (IV-C), or carrying a tipping
support's whole subtree there when a pick would take its counterweight.
"""

from __future__ import annotations

import time

from ..errors import InfeasibleGoal, PlanningTimeout, Status
from ..graph import ContactGraph
from ..problem import Goal, Plan, apply_action
from ..utils import Deadline
from .dependencies import Move, carry_to_goal, goal_moves, insert_aside, insert_carry, temporal_constraints
from .edits import edit_cost, edit_operations, final_status, reoriented, same_pose
from .sort import Repair, RepairKind, topological_sort
from .sweeps import clear_sweeps, configured


def _apply_repair(moves: list[Move], extra: list, r: Repair, gg: ContactGraph) -> tuple[list[Move], list]:
    match r.kind:
        case RepairKind.CARRY:
            moves, extra, _ = insert_carry(moves, extra, r.object, r.then, gg)
            return moves, extra
        case RepairKind.CARRY_GOAL:
            return carry_to_goal(moves, extra, r.first, r.then)
        case RepairKind.ORDER:
            return moves, [*extra, (r.first, r.then)]
        case RepairKind.ASIDE:
            moves, extra = insert_aside(moves, extra, r.first)
            return moves, [*extra, (moves[[m.id for m in moves].index(r.first) - 1].id, r.then)]
        case RepairKind.ASIDE_SELF:
            moves, extra = insert_aside(moves, extra, r.then)
            return moves, [*extra, (r.first, r.then)]
    raise ValueError(f"unknown repair kind {r.kind!r}")


def _consistent(
    g0: ContactGraph, gg: ContactGraph, cand: tuple[list[Move], list], status: dict, ride: bool, exact: bool = False
) -> bool:
    """Whether the constraints of ``cand`` are acyclic (with ``exact``: without an aside move to break a cycle)."""
    try:
        po = temporal_constraints(g0, gg, cand[0], status, cand[1], ride_along=ride)
    except InfeasibleGoal:
        return False
    return not exact or len(po.moves) == len(cand[0])


def _key(moves: list[Move], extra: list) -> tuple:
    return tuple((m.id, m.object, m.kind, m.carry) for m in moves), frozenset(extra)


def _reaches_goal(g0: ContactGraph, gg: ContactGraph, actions, status: dict) -> str | None:
    g = g0.copy()
    for a in actions:
        apply_action(g, a)
    for o in gg.nodes:
        if g.parent[o] != gg.parent[o] or g.surface[o] != gg.surface[o] or not same_pose(g.pose[o], gg.pose[o]):
            return f"{o} does not end at its goal pose"
    bad = [c for c, s in status.items() if g.status.get(c) != s]
    return f"{', '.join(bad)} do not end with the goal status" if bad else None


def plan_task(
    g0: ContactGraph,
    gg: ContactGraph,
    goal: Goal,
    *,
    seed=0,
    time_limit: float | None = None,
    tries: int = 200,
    max_repairs: int | None = None,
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
    time_limit : float, optional
        Seconds; the plan's status is ``timeout`` when they run out.
    tries : int
        Samples per swap surface for an intermediate pose.
    max_repairs : int, optional
        Bound on the repairs of the order (default: 4 per move + 8).

    Returns
    -------
    Plan
        ``solved`` with actions, else ``infeasible``, ``timeout``,
        ``gave-up`` (the repair budget ran out) or ``error`` with a reason. ``timings["planning"]`` in seconds; ``stats``: ``actions``,
        ``edit_cost``, ``nodes_expanded``, ``repairs``, ``sorts``.

    Raises
    ------
    ValueError
        When ``gg`` is not a configuration of ``g0``'s objects (different
        objects, one without a parent, a fixture that moves).
    """
    t0 = time.perf_counter()
    deadline = Deadline(time_limit)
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
    moves0 = clear_sweeps(g0, gg, goal_moves(ops), status)  # what stands in a door's swing goes aside first
    moving = {m.object for m in moves0}
    # ride-along is worth trying only when some moving parent is not re-oriented and carries a moving child
    can_ride = any(p in moving and not reoriented(g0, gg, p) for o in moving for p in g0.ancestors(o))
    reason = None
    gave_up = False  # a repair budget ran out: what follows is no proof
    try:
        for ride in (True, False) if can_ride else (False,):
            moves, extra = list(moves0), []
            seen = {_key(moves, extra)}
            fallbacks: list[tuple[list[Move], list]] = []  # carrying asides not taken for a carry-goal repair
            limit = max_repairs if max_repairs is not None else 4 * len(moves0) + 8
            for _ in range(limit + 1):
                try:
                    po = temporal_constraints(g0, gg, moves, status, extra, ride_along=ride)
                except InfeasibleGoal as e:
                    reason = e.reason
                    break
                moves, extra = po.moves, po.extra
                res = topological_sort(g0, gg, po, seed=seed, deadline=deadline, tries=tries)
                stats["sorts"] += 1
                stats["nodes_expanded"] += res.nodes_expanded
                if res.status is Status.SOLVED:
                    why = _reaches_goal(g0, gg, res.actions, status)
                    if why is None:
                        return finish(Status.SOLVED, res.actions)
                    return finish(Status.ERROR, reason=f"internal error: the sorted plan misses the goal: {why}")
                reason = res.reason
                nxt = None
                for r in res.repairs:
                    cand = _apply_repair(moves, extra, r, gg)
                    # carrying to the goal is worth it only when it costs no aside move
                    if _key(*cand) in seen or not _consistent(
                        g0, gg, cand, status, ride, r.kind == RepairKind.CARRY_GOAL
                    ):
                        continue
                    nxt = cand
                    if r.kind == RepairKind.CARRY_GOAL:
                        alt = _apply_repair(moves, extra, Repair(RepairKind.CARRY, -1, r.then, r.object), gg)
                        if _consistent(g0, gg, alt, status, ride):
                            fallbacks.append(alt)
                    break
                while nxt is None and fallbacks:
                    cand = fallbacks.pop()
                    nxt = None if _key(*cand) in seen else cand
                if nxt is None:
                    break
                moves, extra = nxt
                seen.add(_key(moves, extra))
                stats["repairs"] += 1
            else:
                gave_up = True
    except PlanningTimeout as e:
        return finish(Status.TIMEOUT, reason=str(e))
    if gave_up:
        why = f"gave up: the budget of {limit} repairs of the order is spent"
        return finish(Status.GAVE_UP, reason=f"{why} (last problem: {reason})" if reason else why)
    return finish(Status.INFEASIBLE, reason=reason or "no valid order of the actions")
