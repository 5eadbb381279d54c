"""Topological sort of ``(P, C)`` with geometric checks, and its repair loop (paper IV-C).

:func:`sort_with_repairs` owns the search: it builds the partial order
(:func:`.dependencies.temporal_constraints`), sorts it, and when no order
is valid, repairs ``(P, C)`` and sorts again, until an order passes or no
repair is left.

:func:`topological_sort` is one sort: a depth-first search over the linear
extensions of the partial order. A search node is the set of steps done
and the contact graph after them; each step is simulated on a copy
(:func:`cgplus.problem.apply_action`) and checked with the rule predicates
on what it changed (:mod:`.feasibility`). One arm: a move is a pick
directly followed by its place. Steps are tried opens first (outer to
inner), then moves in the edit path's order, then closes (inner to outer).

When a placement is blocked by an object that has not left yet, the sort
stops and proposes repairs (:class:`Repair`), in order of preference: (i)
order the blocker's pending move first; (ii) put the blocker in temporary
space first; (iii) put the moving object in temporary space and bring it
back once the blocker has gone. A pick that would leave a support below
tipping (the picked object was its counterweight) proposes, once the
search has failed or spent its budget without another order: (iv) when the
lowest tipping object has to move anyway, move it first with its whole
subtree to its goal; (v) send it with its whole subtree to the swap
surface, where its base is fully supported. A cycle in the constraints is
broken with an aside move (ii). The repairs are edits of the move list
(:func:`.edits.insert_aside`, :func:`.edits.insert_carry`,
:func:`.edits.carry_to_goal`) or extra constraints.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from ..errors import Status
from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Action, ActionType, apply_action
from ..tolerances import TOL
from ..utils import Deadline
from ..utils import rng as make_rng
from . import digraph
from .dependencies import ConstraintCycle, PartialOrder, temporal_constraints
from .edits import Move, MoveKind, carry_to_goal, insert_aside, insert_carry, same_pose
from .feasibility import PlacementChecker, pick_access, place_access, status_access
from .intermediate import NoFreePose, find_free_pose, temporary_tops
from .sweeps import SweepGuard, sweep_blocked


class RepairKind(enum.StrEnum):
    """The repairs of a blocked sort (see :class:`Repair`)."""

    ORDER = "order"
    ASIDE = "aside"
    ASIDE_SELF = "aside-self"
    CARRY_GOAL = "carry-goal"
    CARRY = "carry"


@dataclass(frozen=True)
class Repair:
    """A change to ``(P, C)`` that clears a blocked placement.

    ``kind``: ``order`` (move ``first`` before move ``then``), ``aside``
    (insert an aside move before move ``first``, and make it precede move
    ``then``), ``aside-self`` (insert an aside before move ``then`` and
    order move ``first`` before ``then``), ``carry-goal`` (goal move
    ``first`` of ``object`` takes its whole subtree along and precedes move
    ``then``, whose pick would tip ``object``) or ``carry`` (send ``object``
    with its whole subtree to the swap surface before move ``then``;
    ``first`` is unused, -1).
    """

    kind: RepairKind
    first: int
    then: int
    object: str | None = None


@dataclass
class SortResult:
    """Outcome of a sort: status, actions (solved), reason, proposed repairs, nodes expanded.

    From :func:`sort_with_repairs` also ``repairs_applied`` and ``sorts``;
    ``gave_up`` tells a search that ran out of repairs or intermediate poses
    it could find (not a proof) from one that exhausted every order.
    """

    status: Status
    actions: list[Action] = field(default_factory=list)
    reason: str | None = None
    repairs: list[Repair] = field(default_factory=list)
    nodes_expanded: int = 0
    repairs_applied: int = 0
    sorts: int = 0
    gave_up: bool = False
    budget_spent: bool = False


class _Blocked(Exception):
    def __init__(self, repairs: list[Repair]):
        self.repairs = repairs


_KEEP_EVERY = 16
"""The sort keeps the contact graph of one search depth in this many (:meth:`_Sorter._dfs`)."""

_TIP_BUDGET = 64
"""Nodes the search may still expand, per step, looking for another order once a pick tips a support."""


_TOP_TRIES = 8
"""Random samples on an object's top after its free-space candidates (small tops: those are nearly exhaustive)."""


class _Sorter:
    def __init__(
        self,
        g0,
        gg,
        po: PartialOrder,
        seed,
        deadline: Deadline,
        tries: int,
        asides: int = 2,
        margin: float = 0.0,
        regions=(),
    ):
        self.gg, self.po, self.deadline, self.tries, self.asides = gg, po, deadline, tries, asides
        self.regions = [(r.object, np.asarray(r.center, float), float(r.radius)) for r in regions]
        self.rng = make_rng(seed)
        self.g = g0.copy()
        # nothing goes down where a door or drawer still has to swing (motion.md, R6 over the sweep)
        self.checker = PlacementChecker(keep_out=SweepGuard(self._pending_sweeps), margin=margin)
        self.preds = {n: set(po.graph.predecessors(n)) for n in po.graph}
        order = {m.id: k for k, m in enumerate(po.moves)}
        self.rank = {}
        for n in po.graph:
            if n[0] == ActionType.OPEN:
                self.rank[n] = (0, len(g0.containers_of(n[1])), n[1])
            elif n[0] == "move":
                self.rank[n] = (1, order[n[1]], "")
            else:
                self.rank[n] = (2, -len(gg.containers_of(n[1])), n[1])
        self.done: list = []
        self.done_set: set = set()
        self.actions: list[Action] = []
        self.failed: set = set()
        self.nodes = 0
        self.blocked: tuple[int, str] | None = None  # deepest failure: (depth, reason)
        self.tip_repairs: list[Repair] = []  # carrying asides for picks that tip a support
        self.rider_repairs: list[Repair] = []  # clearing what was put for a while on an object that must move
        self.tip_budget: int | None = None  # node count at which they are proposed without finishing the search
        self.gave_up = False  # an intermediate pose was not found: sampling failed, nothing is proven
        idx = gg.spatial_index()
        self.goal_boxes = dict(zip(idx.ids, idx.object_boxes().copy()))
        self.swap_surfaces = self._swap_surfaces(g0)

    def _pending_sweeps(self) -> list[tuple[str, str]]:
        return [n for n in self.preds if n[0] in ("open", "close") and n not in self.done_set]

    def _swap_surfaces(self, g0: ContactGraph) -> list[tuple[str, str]]:
        moving = {m.object for m in self.po.moves}
        out = []
        for s in g0.swap:
            if s not in g0.nodes or s in moving or any(a in moving for a in g0.ancestors(s)):
                continue
            for surf in g0.nodes[s].surfaces:
                # a side face (an "auto" table's) holds nothing: only level support surfaces
                if not surf.is_contain and g0.surface_frame(s, surf.name)[2, 2] >= TOL.cos_angle:
                    out.append((s, surf.name))
        return out

    # -- search ------------------------------------------------------------------
    def _fail(self, reason: str) -> None:
        if self.blocked is None or len(self.done) >= self.blocked[0]:
            self.blocked = (len(self.done), reason)

    def run(self) -> SortResult:
        try:
            ok = self._dfs()
        except _Blocked as b:
            repairs = list(dict.fromkeys([*b.repairs, *self.rider_repairs, *self.tip_repairs]))
            return SortResult(
                Status.INFEASIBLE,
                reason=self.blocked[1] if self.blocked else None,
                repairs=repairs,
                nodes_expanded=self.nodes,
                gave_up=self.gave_up,
            )
        if ok:
            return SortResult(Status.SOLVED, list(self.actions), nodes_expanded=self.nodes)
        reason = self.blocked[1] if self.blocked else "no order satisfies the temporal constraints"
        return SortResult(
            Status.INFEASIBLE,
            reason=reason,
            repairs=list(dict.fromkeys([*self.rider_repairs, *self.tip_repairs])),
            nodes_expanded=self.nodes,
            gave_up=self.gave_up,
        )

    def _dfs(self) -> bool:
        """The depth-first search over orders, on an explicit stack (a plan may have thousands of steps).

        A frame is a search node: the set of steps done (its key), the ready
        steps still to try, and what to undo when the child being explored fails.
        Only every :data:`_KEEP_EVERY`-th frame keeps its contact graph; the
        others are rebuilt on backtracking by replaying the actions from the
        nearest one kept, so memory grows with the plan's length, not its square.
        """
        frames: list[list] = []
        entering = True  # False: the child of the top frame has just failed
        while True:
            if entering:
                self.deadline.check()
                if self.tip_budget is not None and self.nodes >= self.tip_budget:
                    self.gave_up = True
                    raise _Blocked([])
                if len(self.done) == len(self.preds):
                    return True
                key = frozenset(self.done_set)
                if key not in self.failed:
                    ready = [n for n in self.preds if n not in self.done_set and self.preds[n] <= self.done_set]
                    ready.sort(key=self.rank.__getitem__)
                    frames.append([key, iter(ready), None])
                elif not frames:
                    return False
            top = frames[-1]
            if top[2] is not None:  # undo the child that failed
                n, g_old, start = top[2]
                del self.actions[start:]
                self.done_set.discard(n)
                self.done.pop()
                self.g = g_old if g_old is not None else self._rebuild(frames)
                top[2] = None
            entering = False
            for n in top[1]:
                self.nodes += 1
                out = self._step(n)
                if out is None:
                    continue
                g_new, acts = out
                keep = (len(frames) - 1) % _KEEP_EVERY == 0
                top[2] = (n, self.g if keep else None, len(self.actions))
                self.g = g_new
                self.done.append(n)
                self.done_set.add(n)
                self.actions.extend(acts)
                entering = True
                break
            if not entering:
                self.failed.add(top[0])
                frames.pop()
                if not frames:
                    return False

    def _rebuild(self, frames: list[list]) -> ContactGraph:
        """The contact graph of the top frame: the nearest kept one below it, with the actions since replayed."""
        j = len(frames) - 2
        while frames[j][2][1] is None:
            j -= 1
        _, g_kept, start = frames[j][2]
        g = g_kept.copy()
        for a in self.actions[start:]:
            apply_action(g, a)
        return g

    # -- one step ----------------------------------------------------------------
    def _step(self, n) -> tuple[ContactGraph, list[Action]] | None:
        kind, arg = n
        if kind in (ActionType.OPEN, ActionType.CLOSE):
            why = status_access(self.g, kind, arg) or sweep_blocked(self.g, arg, kind)
            if why:
                self._fail(f"{kind} {arg}: {why}")
                return None
            g = self.g.copy()
            a = Action(ActionType(kind), arg)
            apply_action(g, a)
            v = self.checker.after_status(self.g, g, kind, arg)
            if not v.ok:
                # e.g. a lid that cannot swing inside a cabinet: another order (move the container out first) may do
                self._fail(f"{kind} {arg}: {v.reason}")
                return None
            return g, [a]
        return self._move(self.po.move(arg))

    def _move(self, m: Move) -> tuple[ContactGraph, list[Action]] | None:
        o = m.object
        g = self.g.copy()
        src = g.parent[o]
        why = pick_access(g, o)
        if why:
            self._fail(f"pick {o} from {src}: {why}")
            return None
        riders = [] if m.carry else [x for x in g.descendants(o) if self._in_temporary_space(x)]
        if riders:
            # what rests on o for a while leaves before o moves: it is not o's to carry
            self._fail(f"pick {o} from {src}: {', '.join(riders)} put on it for a while must leave first")
            self.rider_repairs.extend(r for r in self._repairs(m, set(riders)) if r not in self.rider_repairs)
            return None
        pick = Action(ActionType.PICK, o, source=src)
        apply_action(g, pick)
        v = self.checker.after_pick(g, src)
        if not v.ok:
            self._fail(f"pick {o} from {src}: {v.reason}")
            self._tipping(g, src, m)
            return None
        if m.kind == MoveKind.ASIDE:
            place = self._aside(g, m, full_support=m.carry)
            if place is None:
                return None
        else:
            why = place_access(g, m.target, m.surface)
            if why:
                self._fail(f"place {o} on {m.target}:{m.surface}: {why}")
                return None
            place = Action(ActionType.PLACE, o, target=m.target, surface=m.surface, pose=self._goal_pose(g, m))
        apply_action(g, place)
        v = self.checker.after_place(g, o)
        if not v.ok:
            self._fail(f"{place}: {v.reason}")
            if m.kind == MoveKind.GOAL and v.blockers:
                repairs = self._repairs(m, v.blockers)
                if repairs:
                    raise _Blocked(repairs)
            return None
        return g, [pick, place]

    def _goal_pose(self, g: ContactGraph, m: Move) -> np.ndarray:
        """``m``'s goal pose, relative to its target where the target is now (a drawer opened, unlike in ``gg``)."""
        if m.target == ROOT:
            return m.pose
        now, goal = g.pose[m.target], self.gg.pose[m.target]
        return m.pose if now is goal or same_pose(now, goal) else now @ tf.inverse(goal) @ m.pose

    def _aside(self, g: ContactGraph, m: Move, full_support: bool = False) -> Action | None:
        """Put ``m``'s object (held, with its subtree) in temporary space: a swap surface, else another's top.

        As in blocksworld, where the blocks are each other's temporary space,
        any stable top can hold it for a while: first those of objects with
        no move left, then of objects whose next move comes after the
        object's own next one (it will have left), then of objects not
        ordered with it, last of those that must move before it leaves;
        never of an object this aside clears the way for (its move directly
        follows). What rests on an object that must move leaves before it
        (:meth:`_move`).
        """
        o = m.object
        sub = set(g.subtree(o))
        swap = [(s, n) for s, n in self.swap_surfaces if s not in sub]
        node = ("move", m.id)
        G = self.po.graph
        clears = {self.po.move(v[1]).object for v in G.successors(node) if v[0] == "move"}
        mine = self.po.moves_of(o)
        nxt = mine[mine.index(m) + 1] if mine.index(m) + 1 < len(mine) else None
        later = digraph.descendants(G, ("move", nxt.id)) if nxt else set()
        earlier = digraph.ancestors(G, ("move", nxt.id)) if nxt else set()
        safe, unordered, blocking, cleared = set(), set(), set(), set()
        for x in g.nodes:
            if x in sub or g.parent.get(x) is None:
                continue
            # x's top moves when x or anything below it moves (what rests there rides along)
            chain = [y for y in [x, *g.ancestors(x)] if y in g.nodes]
            if any(y in clears for y in chain):
                cleared.add(x)
                continue
            firsts = [("move", self._pending(y)[0].id) for y in chain if self._pending(y)]
            if not firsts:
                continue  # nothing under it moves again: the best temporary space
            # o waits on x's top: fine when x moves only after o has left, bad when x must move first
            if any(f in earlier for f in firsts):
                blocking.add(x)
            elif all(f in later for f in firsts):
                safe.add(x)
            else:
                unordered.add(x)
        tops = temporary_tops(g, sub | clears | cleared | {s for s, _ in swap}, [safe, unordered, blocking])
        # the goal places this aside clears the way for stay free; the other pending goal places if possible
        # (an object carried along that then leaves for its goal needs that goal clear of the rest)
        hard = [self.goal_boxes[x] for x in clears if x != o]
        soft = [
            b
            for x, b in self.goal_boxes.items()
            if x not in sub and x not in clears and not same_pose(self.g.pose[x], self.gg.pose[x])
        ]
        passes = [np.stack(hard + soft)] if soft else []
        passes.append(np.stack(hard) if hard else None)
        cache: dict = {}  # free regions per surface and yaw: the passes differ only in what they avoid
        # a carried subtree is unloaded on the swap surface: its base wants full support
        for full in (True, False) if full_support else (False,):
            for avoid in passes:
                for k, (s, name) in enumerate([*swap, *tops]):
                    if place_access(g, s, name):
                        continue
                    try:
                        T = find_free_pose(
                            g,
                            o,
                            s,
                            name,
                            self.rng,
                            self.tries if k < len(swap) else _TOP_TRIES,
                            avoid=avoid,
                            checker=self.checker,
                            full_support=full,
                            cache=cache,
                            deadline=self.deadline,
                            reject=self._excluded(o),
                        )
                    except NoFreePose:
                        continue
                    return Action(ActionType.PLACE, o, target=s, surface=name, pose=T)
        self.gave_up = True
        if not self.swap_surfaces and not tops:
            self._fail(
                f"no swap surface to put {o} down on: the scene's swap objects offer no support surface that stays put"
            )
        else:
            where = ", ".join(f"{s}:{n}" for s, n in self.swap_surfaces)
            self._fail(f"no free pose for {o} on the swap surfaces ({where}) or the tops of {len(tops)} other objects")
        return None

    def _excluded(self, o: str):
        """``reject(T)`` for the intermediate poses of ``o``: inside one of its excluded regions; ``None``: none."""
        balls = [(c, r) for x, c, r in self.regions if x == o]
        if not balls:
            return None
        return lambda T: any(np.linalg.norm(T[:3, 3] - c) < r for c, r in balls)

    # -- repairs -----------------------------------------------------------------
    def _tipping(self, g: ContactGraph, src: str, m: Move) -> None:
        """Record repairs (iv) and (v) when picking ``m``'s object tips a support: carry the lowest one first."""
        tipping = self.checker.tipping_after_pick(g, src)
        if not tipping:
            return
        a = tipping[-1]
        out = []
        mine = self.po.moves_of(a)
        if mine and mine[0].kind == MoveKind.GOAL and not mine[0].carry and ("move", mine[0].id) not in self.done_set:
            out.append(Repair(RepairKind.CARRY_GOAL, mine[0].id, m.id, object=a))
        out.append(Repair(RepairKind.CARRY, -1, m.id, object=a))
        self.tip_repairs.extend(r for r in out if r not in self.tip_repairs)
        if self.tip_budget is None:
            self.tip_budget = self.nodes + _TIP_BUDGET * len(self.preds)

    def _pending(self, obj: str) -> list[Move]:
        return [m for m in self.po.moves_of(obj) if ("move", m.id) not in self.done_set]

    def _in_temporary_space(self, obj: str) -> bool:
        """Whether ``obj``'s last move was an aside and it has moves left (it rests where it was put for a while)."""
        done = [m for m in self.po.moves_of(obj) if ("move", m.id) in self.done_set]
        return bool(done) and done[-1].kind == MoveKind.ASIDE and len(done) < len(self.po.moves_of(obj))

    def _repairs(self, m: Move, blockers: set) -> list[Repair]:
        out: list[Repair] = []
        for b in sorted(blockers):
            for x in [b, *self.g.ancestors(b)]:
                pend = self._pending(x)
                if pend:
                    mv = pend[0]
                    out.append(Repair(RepairKind.ORDER, mv.id, m.id))
                    moves_x = self.po.moves_of(x)
                    k = moves_x.index(mv)
                    # another aside in a row is worth it only when the last put x in the way, and up to a bound
                    run = next((i for i in range(k) if moves_x[k - 1 - i].kind != MoveKind.ASIDE), k)
                    if mv.kind != MoveKind.ASIDE and (run == 0 or (x in blockers and run < self.asides)):
                        out.append(Repair(RepairKind.ASIDE, mv.id, m.id))
                    mine = self.po.moves_of(m.object)
                    j = mine.index(m)
                    if m.kind == MoveKind.GOAL and (j == 0 or mine[j - 1].kind != MoveKind.ASIDE):
                        out.append(Repair(RepairKind.ASIDE_SELF, mv.id, m.id))
                    break
        return out


def topological_sort(
    g0: ContactGraph,
    gg: ContactGraph,
    po: PartialOrder,
    *,
    seed=0,
    deadline: Deadline | None = None,
    tries: int = 200,
    asides: int = 2,
    margin: float = 0.0,
    regions=(),
) -> SortResult:
    """Sort the steps of ``po`` into a valid action sequence ``e_{1:T}`` (paper IV-C).

    Parameters
    ----------
    g0, gg : ContactGraph
        Initial and goal scenes (not modified).
    po : PartialOrder
        From :func:`.dependencies.temporal_constraints`.
    seed : int or numpy.random.Generator
        For the intermediate poses on the swap surface.
    deadline : Deadline, optional
        Raises :class:`cgplus.errors.PlanningTimeout` when spent.
    tries : int
        Samples per swap surface for an intermediate pose.
    asides : int
        Most aside moves in a row of one object that a repair proposes.
    margin : float
        Stability margin (m) for the movable supports a place loads (:class:`.feasibility.PlacementChecker`).

    Returns
    -------
    SortResult
        Solved with its actions; or infeasible with the reason of the deepest
        blocked action and, when an object that has yet to move is in the
        way, the repairs to try.
    """
    return _Sorter(g0, gg, po, seed, deadline or Deadline(None), tries, asides, margin, regions).run()


# -- the repair loop -----------------------------------------------------------


def apply_repair(
    moves: list[Move], extra: list[tuple[int, int]], r: Repair, gg: ContactGraph
) -> tuple[list[Move], list[tuple[int, int]]]:
    """The moves and extra constraints of ``(P, C)`` after repair ``r``."""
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


def acyclic_order(
    g0: ContactGraph, gg: ContactGraph, moves: list[Move], status: dict, extra=(), *, ride_along: bool = True
) -> PartialOrder:
    """``(P, C)`` from :func:`.dependencies.temporal_constraints`, each cycle broken by an aside move.

    Raises
    ------
    ConstraintCycle
        When a cycle has no aside move that breaks it (a proof), or more than
        two asides per move would be needed.
    """
    moves, extra = list(moves), list(extra)
    for _ in range(2 * len(moves) + 1):
        try:
            return temporal_constraints(g0, gg, moves, status, extra, ride_along=ride_along)
        except ConstraintCycle as e:
            if e.aside is None:
                raise
            moves, extra = insert_aside(moves, extra, e.aside)
    raise ConstraintCycle("temporal constraints: too many aside moves needed to break cycles", None)


def _acyclic(g0, gg, cand: tuple[list[Move], list], status: dict, ride: bool, exact: bool = False) -> bool:
    """Whether the constraints of ``cand`` are acyclic (with ``exact``: without an aside move to break a cycle)."""
    try:
        po = acyclic_order(g0, gg, cand[0], status, cand[1], ride_along=ride)
    except ConstraintCycle:
        return False
    return not exact or len(po.moves) == len(cand[0])


def _key(moves: list[Move], extra: list) -> tuple:
    return tuple((m.id, m.object, m.kind, m.carry) for m in moves), frozenset(extra)


def sort_with_repairs(
    g0: ContactGraph,
    gg: ContactGraph,
    moves: list[Move],
    status: dict[str, str],
    *,
    seed=0,
    deadline: Deadline | None = None,
    tries: int = 200,
    max_repairs: int | None = None,
    ride_along: tuple[bool, ...] = (True, False),
    asides: int = 2,
    margin: float = 0.0,
    extra: list[tuple[int, int]] = (),
    regions=(),
) -> SortResult:
    """Sort ``(P, C)`` into a valid action sequence, repairing it until one passes (paper IV-C).

    Parameters
    ----------
    g0, gg : ContactGraph
        Initial and goal scenes (not modified).
    moves : list of Move
        The goal moves of the edit path (:func:`.edits.goal_moves`).
    status : dict of str to str
        Goal status of every container (:func:`.edits.final_status`).
    seed, deadline, tries, asides
        As for :func:`topological_sort`.
    max_repairs : int, optional
        Bound on the repairs per pass (default: 4 per move + 8).
    ride_along : tuple of bool
        The passes: with children riding along on a moved parent (when it
        is not re-oriented), then without (see :func:`temporal_constraints`).
    extra : list of (int, int)
        Constraints that hold from the start: move ``a`` before move ``b`` (the arm's ``MoveFirst``).
    regions : list of cgplus.constraints.ExcludedRegion
        Where no intermediate pose of an object may be.

    Returns
    -------
    SortResult
        Solved with its actions, or the reason of the last failure;
        ``gave_up`` when the repairs ran out, an intermediate pose was not
        found or the failing orders had aside moves (no proof), ``repairs_applied`` and ``sorts`` counted over
        every pass.

    Raises
    ------
    PlanningTimeout
        When ``deadline`` is spent.
    """
    deadline = deadline or Deadline(None)
    out = SortResult(Status.INFEASIBLE)
    limit = max_repairs if max_repairs is not None else 4 * len(moves) + 8
    first = list(extra)
    for ride in ride_along:
        cur, extra = list(moves), list(first)
        seen = {_key(cur, extra)}
        fallbacks: list[tuple[list[Move], list]] = []  # carrying asides not taken for a carry-goal repair
        for k in range(limit + 1):
            try:
                po = acyclic_order(g0, gg, cur, status, extra, ride_along=ride)
            except ConstraintCycle as e:
                out.reason = e.reason
                break
            cur, extra = po.moves, po.extra
            # temporary poses are searched, not enumerated: a failure with any of them proves nothing
            out.gave_up |= any(m.kind == MoveKind.ASIDE for m in cur)
            res = topological_sort(
                g0, gg, po, seed=seed, deadline=deadline, tries=tries, asides=asides, margin=margin, regions=regions
            )
            out.sorts += 1
            out.nodes_expanded += res.nodes_expanded
            out.gave_up |= res.gave_up
            if res.status is Status.SOLVED:
                out.status, out.actions, out.reason = Status.SOLVED, res.actions, None
                return out
            out.reason = res.reason
            nxt = None
            for r in res.repairs:
                cand = apply_repair(cur, extra, r, gg)
                # carrying to the goal is worth it only when it costs no aside move
                if _key(*cand) in seen or not _acyclic(g0, gg, cand, status, ride, r.kind == RepairKind.CARRY_GOAL):
                    continue
                nxt = cand
                if r.kind == RepairKind.CARRY_GOAL:
                    alt = apply_repair(cur, extra, Repair(RepairKind.CARRY, -1, r.then, r.object), gg)
                    if _acyclic(g0, gg, alt, status, ride):
                        fallbacks.append(alt)
                break
            while nxt is None and fallbacks:
                cand = fallbacks.pop()
                nxt = None if _key(*cand) in seen else cand
            if nxt is None:
                break
            if k == limit:
                out.gave_up = out.budget_spent = True  # a repair was left untried
                break
            cur, extra = nxt
            seen.add(_key(cur, extra))
            out.repairs_applied += 1
    return out
