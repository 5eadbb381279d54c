"""Topological sort of ``(P, C)`` with geometric checks (paper IV-C).

A depth-first search over the linear extensions of the partial order. A
search node is the set of steps done and the contact graph after them;
each step is simulated on a copy (:func:`cgplus.problem.apply_action`) and
checked with the rule predicates on what it changed. One arm: a move is a
pick directly followed by its place.

When a placement is blocked by an object that has not left yet, the sort
stops and proposes repairs, in order of preference: (i) order the blocker's
pending move first; (ii) put the blocker on the swap surface first; (iii)
put the moving object on the swap surface and bring it back once the blocker
has gone. A pick that would leave a support below tipping (the picked
object was its counterweight) proposes, once the search has failed or spent
its budget without another order: (iv) when the lowest tipping object has
to move anyway, move it first with its whole subtree to its goal; (v) send
it with its whole subtree to the swap surface, where its base is fully
supported. The planner adds the first new repair to ``C`` (where
:func:`.dependencies.temporal_constraints` breaks any cycle it closes with
an aside move) and sorts again. Steps are tried opens first (outer to inner), then moves in
the edit path's order, then closes (inner to outer).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from ..errors import Status
from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Action, ActionType, apply_action
from ..utils import Deadline
from ..utils import rng as make_rng
from .dependencies import Move, MoveKind, PartialOrder
from .edits import same_pose
from .feasibility import PlacementChecker, pick_access, place_access, status_access
from .intermediate import NoFreePose, find_free_pose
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
    """Outcome of one sort: status, actions (solved), reason, proposed repairs, nodes expanded."""

    status: Status
    actions: list[Action] = field(default_factory=list)
    reason: str | None = None
    repairs: list[Repair] = field(default_factory=list)
    nodes_expanded: int = 0


class _Blocked(Exception):
    def __init__(self, repairs: list[Repair]):
        self.repairs = repairs


_TIP_BUDGET = 64
"""Nodes the search may still expand, per step, looking for another order once a pick tips a support."""


class _Sorter:
    def __init__(self, g0: ContactGraph, gg: ContactGraph, po: PartialOrder, seed, deadline: Deadline, tries: int):
        self.gg, self.po, self.deadline, self.tries = gg, po, deadline, tries
        self.rng = make_rng(seed)
        self.g = g0.copy()
        # nothing goes down where a door or drawer still has to swing (motion.md, R6 over the sweep)
        self.checker = PlacementChecker(keep_out=SweepGuard(self._pending_sweeps))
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
        self.tip_budget: int | None = None  # node count at which they are proposed without finishing the search
        self.goal_boxes = {o: gg.world_aabb(o) for o in gg.nodes}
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
                if not surf.is_contain:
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
            repairs = [*b.repairs, *(r for r in self.tip_repairs if r not in b.repairs)]
            return SortResult(
                Status.INFEASIBLE,
                reason=self.blocked[1] if self.blocked else None,
                repairs=repairs,
                nodes_expanded=self.nodes,
            )
        if ok:
            return SortResult(Status.SOLVED, list(self.actions), nodes_expanded=self.nodes)
        reason = self.blocked[1] if self.blocked else "no order satisfies the temporal constraints"
        return SortResult(Status.INFEASIBLE, reason=reason, repairs=list(self.tip_repairs), nodes_expanded=self.nodes)

    def _dfs(self) -> bool:
        self.deadline.check()
        if self.tip_budget is not None and self.nodes >= self.tip_budget:
            raise _Blocked([])
        if len(self.done) == len(self.preds):
            return True
        key = frozenset(self.done_set)
        if key in self.failed:
            return False
        ready = [n for n in self.preds if n not in self.done_set and self.preds[n] <= self.done_set]
        ready.sort(key=self.rank.__getitem__)
        for n in ready:
            self.nodes += 1
            out = self._step(n)
            if out is None:
                continue
            g_new, acts = out
            g_old = self.g
            self.g = g_new
            self.done.append(n)
            self.done_set.add(n)
            self.actions.extend(acts)
            if self._dfs():
                return True
            del self.actions[len(self.actions) - len(acts) :]
            self.done_set.discard(n)
            self.done.pop()
            self.g = g_old
        self.failed.add(key)
        return False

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
        pick = Action(ActionType.PICK, o, source=src)
        apply_action(g, pick)
        v = self.checker.after_pick(g, src)
        if not v.ok:
            self._fail(f"pick {o} from {src}: {v.reason}")
            self._tipping(g, src, m)
            return None
        if m.kind == MoveKind.ASIDE:
            place = self._aside(g, o, full_support=m.carry)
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

    def _aside(self, g: ContactGraph, o: str, full_support: bool = False) -> Action | None:
        sub = set(g.subtree(o))
        pending = [
            b for x, b in self.goal_boxes.items() if x not in sub and not same_pose(self.g.pose[x], self.gg.pose[x])
        ]
        avoid = np.stack(pending) if pending else None
        # a carried subtree is unloaded on the swap surface: its base wants full support
        for full in (True, False) if full_support else (False,):
            for use_avoid in (True, False) if avoid is not None else (False,):
                for s, name in self.swap_surfaces:
                    if s in sub or place_access(g, s, name):
                        continue
                    try:
                        T = find_free_pose(
                            g,
                            o,
                            s,
                            name,
                            self.rng,
                            self.tries,
                            avoid=avoid if use_avoid else None,
                            checker=self.checker,
                            full_support=full,
                        )
                    except NoFreePose:
                        continue
                    return Action(ActionType.PLACE, o, target=s, surface=name, pose=T)
        if not self.swap_surfaces:
            self._fail(
                f"no swap surface to put {o} down on: the scene's swap objects offer no support surface that stays put"
            )
        else:
            self._fail(
                f"no free pose for {o} on the swap surfaces ({', '.join(f'{s}:{n}' for s, n in self.swap_surfaces)})"
            )
        return None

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
                    if mv.kind != MoveKind.ASIDE and (k == 0 or moves_x[k - 1].kind != MoveKind.ASIDE):
                        out.append(Repair(RepairKind.ASIDE, mv.id, m.id))
                    mine = self.po.moves_of(m.object)
                    j = mine.index(m)
                    if j == 0 or mine[j - 1].kind != MoveKind.ASIDE:
                        out.append(Repair(RepairKind.ASIDE_SELF, mv.id, m.id))
                    break
        return out


def topological_sort(
    g0: ContactGraph, gg: ContactGraph, po: PartialOrder, *, seed=0, deadline: Deadline | None = None, tries: int = 200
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

    Returns
    -------
    SortResult
        Solved with its actions; or infeasible with the reason of the deepest
        blocked action and, when an object that has yet to move is in the
        way, the repairs to try.
    """
    return _Sorter(g0, gg, po, seed, deadline or Deadline(None), tries).run()
