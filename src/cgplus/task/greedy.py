"""A forward search for tight tables: goal moves when they can be made, else a clear object aside.

The sort of :mod:`.sort` orders the moves of the edit path and repairs the
order one aside at a time; on a table with room for about half the blocks
(blocksworld, IPC-2000) the asides it needs come one repair and one whole
re-sort each, and the budget runs out. A classical planner solves these
with the other blocks' tops as temporary space; this module does what the
classic blocksworld strategy does, in the geometric state:

1. move an object to its goal placement when it is clear, what it goes on
   is done (at its goal, on a done support) and the place passes the rules;
2. else put a clear object that is not done in temporary space: a swap
   surface (away from the goal places still to be filled, if it can), the
   top of a done object that nothing goes on in the goal (it stays put:
   the best temporary space), then any other clear top.

Objects that bury something not done, or stand where something must go,
are put aside first. Every action is checked as the sort checks it
(:class:`.feasibility.PlacementChecker`). It handles moves only: no
container is opened or closed (:func:`applicable`).
"""

from __future__ import annotations

import numpy as np

from ..graph import ROOT, ContactGraph
from ..problem import Action, ActionType, apply_action
from ..tolerances import TOL
from ..utils import Deadline
from ..utils import rng as make_rng
from .edits import same_pose
from .feasibility import PlacementChecker, pick_access, place_access
from .intermediate import NoFreePose, find_free_pose, temporary_tops


def applicable(g0: ContactGraph, gg: ContactGraph, status: dict[str, str]) -> bool:
    """Whether the problem needs moves only: no status changes, nothing in or out of a container with a status."""
    if any(status.get(c, s) != s for c, s in g0.status.items()):
        return False
    for o, node in g0.nodes.items():
        if not node.movable:
            continue
        for g in (g0, gg):
            if any(g.nodes[c].has_status for c in g.containers_of(o)):
                return False
    return True


class _Search:
    def __init__(self, g0, gg, rng, deadline, checker, avoid_regions):
        self.g0, self.gg, self.rng, self.deadline, self.checker = g0, gg, rng, deadline, checker
        self.g = g0.copy()
        self.movable = [o for o, n in g0.nodes.items() if n.movable]
        self.reject = avoid_regions
        idx = gg.spatial_index()
        self.goal_boxes = dict(zip(idx.ids, idx.object_boxes().copy()))
        self.final_children = {o: gg.children(o) for o in self.movable}
        self.swap = [
            (s, f.name)
            for s in g0.swap
            if s in g0.nodes and not g0.nodes[s].movable
            for f in g0.nodes[s].surfaces
            if not f.is_contain and g0.surface_frame(s, f.name)[2, 2] >= TOL.cos_angle
        ]

    def at_goal(self, o: str) -> bool:
        g, gg = self.g, self.gg
        if g.parent.get(o) != gg.parent[o] or g.surface.get(o) != gg.surface[o]:
            return False
        return g.pose[o] is gg.pose[o] or same_pose(g.pose[o], gg.pose[o])

    def done(self, o: str) -> bool:
        """At its goal placement, on supports that are all done too."""
        x = o
        while x in self.g.nodes and self.g.nodes[x].movable:
            if not self.at_goal(x):
                return False
            x = self.g.parent[x]
        return True

    def _support_done(self, p: str) -> bool:
        return p == ROOT or not self.g.nodes[p].movable or self.done(p)

    def _apply(self, acts: list[Action]) -> None:
        for a in acts:
            apply_action(self.g, a)

    def _try_place(self, o: str, target: str, surface: str, pose) -> list[Action] | None:
        g = self.g.copy()
        src = g.parent[o]
        pick = Action(ActionType.PICK, o, source=src)
        apply_action(g, pick)
        if not self.checker.after_pick(g, src).ok or place_access(g, target, surface):
            return None
        place = Action(ActionType.PLACE, o, target=target, surface=surface, pose=pose)
        apply_action(g, place)
        return [pick, place] if self.checker.after_place(g, o).ok else None

    def goal_move(self, pending: list[str]) -> list[Action] | None:
        gg = self.gg
        for o in sorted(pending, key=lambda x: len(gg.ancestors(x))):  # a tower is built from the bottom
            if self.g.children(o) or pick_access(self.g, o):
                continue
            p = gg.parent[o]
            if not self._support_done(p):
                continue
            acts = self._try_place(o, p, gg.surface[o], gg.pose[o])
            if acts is not None:
                return acts
        return None

    def _wanted(self, pending: list[str]) -> list[str]:
        """Clear objects not done, those in the way first: burying an object not done, or on a goal place to fill."""
        g = self.g
        clear = [o for o in pending if not g.children(o) and not pick_access(g, o)]
        order = {o: k for k, o in enumerate(self.rng.permutation(len(clear)))} if clear else {}
        fillable = [self.goal_boxes[x] for x in pending if self._support_done(self.gg.parent[x]) and not g.children(x)]
        boxes = np.stack(fillable) if fillable else None

        def rank(o: str) -> tuple:
            p = g.parent[o]
            buries = p in g.nodes and g.nodes[p].movable and not self.done(p)
            in_way = False
            if boxes is not None:
                lo, hi = g.world_aabb(o)
                in_way = bool(np.any(np.all((boxes[:, 0] < hi) & (boxes[:, 1] > lo), axis=1)))
            return (not (buries or in_way), order[clear.index(o)])

        return sorted(clear, key=rank)

    def aside(self, pending: list[str], last: str | None) -> list[Action] | None:
        g = self.g
        cands = self._wanted(pending)
        if last in cands and len(cands) > 1:
            cands.remove(last)
            cands.append(last)
        soft = [self.goal_boxes[x] for x in pending]
        avoid = np.stack(soft) if soft else None
        for o in cands:
            h = g.copy()
            src = h.parent[o]
            pick = Action(ActionType.PICK, o, source=src)
            apply_action(h, pick)
            if not self.checker.after_pick(h, src).ok:
                continue
            safe = {x for x in self.movable if x != o and self.done(x) and not self.final_children[x]}
            tops = temporary_tops(h, {o, src}, [set(self.movable) - safe])
            tried: list[tuple] = []
            for where, av in (("swap", avoid), ("safe", None), ("swap", None), ("tops", None)):
                if where == "swap":
                    slots = self.swap
                elif where == "safe":
                    slots = [t for t in tops if t[0] in safe]
                else:
                    slots = [t for t in tops if t[0] not in safe]
                for s, name in slots:
                    if (s, name, av is None) in tried or place_access(h, s, name):
                        continue
                    tried.append((s, name, av is None))
                    try:
                        T = find_free_pose(
                            h, o, s, name, self.rng, 16, avoid=av, checker=self.checker,
                            deadline=self.deadline, reject=self.reject(o),
                        )  # fmt: skip
                    except NoFreePose:
                        continue
                    return [pick, Action(ActionType.PLACE, o, target=s, surface=name, pose=T)]
        return None

    def run(self, max_steps: int) -> list[Action] | None:
        """Best-first over states: goal moves at once when one can be made, else each clear object to each place.

        A successor is scored before its geometry is looked at (where it goes
        is found only when it is taken from the queue): the score counts the
        objects not done, and again those that stand above something not done
        (they move twice). Visited states (who rests on what, and what is at
        its goal) are not entered again.
        """
        import heapq

        start = self.g
        seen = {self._key(start)}
        queue: list = [(self._h(start), 0, 0, start, (), None)]  # (score, depth, tick, ...)
        tick = 1
        expanded = 0
        while queue and expanded < max_steps:
            self.deadline.check()
            _, depth, _, g, acts, move = heapq.heappop(queue)
            if move is not None:  # realise the move now
                self.g = g
                real = self._realise(*move)
                if real is None:
                    continue
                g = g.copy()
                for a in real:
                    apply_action(g, a)
                key = self._key(g)
                if key in seen:
                    continue
                seen.add(key)
                acts = (*acts, *real)
            self.g = g
            expanded += 1
            pending = [o for o in self.movable if not self.done(o)]
            if not pending:
                return list(acts)
            goal = self.goal_move(pending)
            if goal is not None:  # a goal move never hurts: take it and nothing else
                h = g.copy()
                for a in goal:
                    apply_action(h, a)
                seen.add(self._key(h))
                heapq.heappush(queue, (self._h(h), depth + 1, tick, h, (*acts, *goal), None))
                tick += 1
                continue
            base = self._h(g)
            buried = self._buried(g)
            for o in self._wanted(pending):
                tops = [t for t in temporary_tops(g, {o, g.parent[o]}, []) if t[0] != o]
                dests = [("swap", None), *tops]
                for d in dests:
                    on = d[0]
                    now = o in buried
                    then = on != "swap" and (on in buried or not self.done(on) or bool(self.final_children.get(on)))
                    score = base - now + then
                    heapq.heappush(queue, (score, depth + 1, tick, g, acts, (o, d)))
                    tick += 1
        return None

    def _key(self, g: ContactGraph) -> tuple:
        """Who rests on what, and whether at its goal: where on a surface an object waits is not told apart."""
        saved, self.g = self.g, g
        out = tuple((o, g.parent[o], g.surface[o], self.at_goal(o)) for o in self.movable)
        self.g = saved
        return out

    def _buried(self, g: ContactGraph) -> set:
        """Objects that stand above something not done (they must move again)."""
        saved, self.g = self.g, g
        out = set()
        for o in self.movable:
            x = g.parent[o]
            while x in g.nodes and g.nodes[x].movable:
                if not self.at_goal(x):
                    out.add(o)
                    break
                x = g.parent[x]
        self.g = saved
        return out

    def _h(self, g: ContactGraph) -> int:
        """Objects not done, those above something not done again, and goal places taken by another object."""
        saved, self.g = self.g, g
        pending = [o for o in self.movable if not self.done(o)]
        n = len(pending)
        if pending:
            boxes = {o: g.world_aabb(o) for o in self.movable}
            for o in pending:
                lo, hi = self.goal_boxes[o]
                n += any(x != o and np.all(b[0] < hi - 1e-4) and np.all(b[1] > lo + 1e-4) for x, b in boxes.items())
        self.g = saved
        return n + len(self._buried(g))

    def _realise(self, o: str, dest) -> list[Action] | None:
        """The pick of ``o`` and its place at ``dest`` (``("swap", None)``: a swap surface; else a top)."""
        g = self.g
        if g.children(o) or pick_access(g, o):
            return None
        h = g.copy()
        src = h.parent[o]
        pick = Action(ActionType.PICK, o, source=src)
        apply_action(h, pick)
        if not self.checker.after_pick(h, src).ok:
            return None
        pending = [x for x in self.movable if x != o and not self.done(x)]
        soft = [self.goal_boxes[x] for x in pending]
        if dest[0] == "swap":
            tries = [(s, n, av) for av in ((np.stack(soft) if soft else None), None) for s, n in self.swap]
        else:
            tries = [(dest[0], dest[1], None)]
        for s, name, av in tries:
            if s == src and len(tries) > 1 and av is not None:
                pass
            if place_access(h, s, name):
                continue
            try:
                T = find_free_pose(
                    h, o, s, name, self.rng, 16, avoid=av, checker=self.checker,
                    deadline=self.deadline, reject=self.reject(o),
                )  # fmt: skip
            except NoFreePose:
                continue
            if s == src and same_pose(T, g.pose[o]):
                continue  # put back where it was: no move
            return [pick, Action(ActionType.PLACE, o, target=s, surface=name, pose=T)]
        return None


def greedy_plan(
    g0: ContactGraph,
    gg: ContactGraph,
    *,
    seed=0,
    deadline: Deadline | None = None,
    margin: float = 0.0,
    regions=(),
    attempts: int = 4,
) -> list[Action] | None:
    """Actions from ``g0`` to the goal configuration ``gg`` by the forward search of the module, or ``None``.

    ``attempts`` searches, each with its own random tie-breaks (from
    ``seed``) and at most ``6 n + 10`` moves for ``n`` movable objects.
    ``regions`` are :class:`cgplus.constraints.ExcludedRegion` no
    temporary pose may enter. ``None`` proves nothing.
    """
    deadline = deadline or Deadline(None)
    balls = [(r.object, np.asarray(r.center, float), float(r.radius)) for r in regions]

    def reject(o: str):
        mine = [(c, r) for x, c, r in balls if x == o]
        return (lambda T: any(np.linalg.norm(T[:3, 3] - c) < r for c, r in mine)) if mine else None

    n = sum(node.movable for node in g0.nodes.values())
    rng = make_rng(seed)
    for _ in range(attempts):
        search = _Search(g0, gg, make_rng(rng.integers(2**63)), deadline, PlacementChecker(margin=margin), reject)
        out = search.run(40 * n + 100)
        if out is not None:
            return out
    return None
