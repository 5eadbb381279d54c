"""The swing of a door and the travel of a drawer as space the task plan must keep free (motion.md).

An ``open`` or ``close`` of an articulated container sweeps its moving part
(a drawer with its load) through space; R6 holds over the sweep. The task
planner treats it like the other spatial-feasibility constraints of paper
IV-B, on top of the moves of the edit path:

- an object that stands in the sweep and has no move of its own is put on
  the swap surface before the sweep and brought back after it
  (:func:`clear_sweeps`, two extra moves);
- an object that leaves the sweep moves before it, one that arrives in it
  moves after it (:func:`sweep_edges`, constraints of ``(P, C)``);
- during the sort, nothing is put down where a pending ``open`` / ``close``
  would sweep (:class:`SweepGuard`, a hook of
  :class:`~.feasibility.PlacementChecker`), and an ``open`` / ``close`` whose
  sweep is not free is not taken (:func:`sweep_blocked`).
"""

from __future__ import annotations

from ..graph import ROOT, ContactGraph
from ..rules.physics import describe_sweep, sweep_penetrations
from .edits import Move


def configured(g: ContactGraph, status: dict[str, str]) -> ContactGraph:
    """``g`` with ``status`` applied (a copy): every articulated container in its final configuration."""
    out = g.copy()
    for c, s in status.items():
        if c in out.nodes and out.nodes[c].has_status and out.status.get(c) != s:
            out.set_status(c, s)
    return out


def swept_containers(g0: ContactGraph, gg: ContactGraph, moves: list[Move], status: dict[str, str]) -> list[str]:
    """Articulated containers the plan may open or close: their status changes, or a move reaches into them."""
    moving = {m.object for m in moves}
    reached = set()
    for o in moving:
        reached.update(g0.containers_of(o))
        reached.update(gg.containers_of(o))
    out = []
    for c, node in g0.nodes.items():
        if node.joint is None:
            continue
        if status.get(c, g0.status.get(c)) != g0.status.get(c) or (c in reached and g0.status.get(c) == "closed"):
            out.append(c)
    return out


_MEMO_SIZE = 64
"""Sweeps each scene remembers (its :attr:`~cgplus.graph.ContactGraph.memo`), the oldest forgotten first."""


def _in_sweep(g: ContactGraph, c: str) -> frozenset[str]:
    """Objects of ``g`` that the moving part of ``c`` passes through between closed and opened.

    Remembered per configuration: the repair loop of the sort rebuilds ``(P, C)``
    from the same initial and goal scenes many times (paper IV-C). The scene
    remembers it (:attr:`ContactGraph.memo`, shared by its copies), keyed by
    what the sweep depends on: the (never mutated,
    :func:`cgplus.graph.contact_graph.frozen_pose`) pose arrays by identity,
    the parents and the joint values; the entry keeps those arrays alive so
    that no identity is reused while it is remembered.
    """
    memo = g.memo.setdefault("in_sweep", {})
    poses = tuple(g.pose.values())
    key = (c, tuple(g.pose), tuple(map(id, poses)), tuple(g.parent.items()), tuple(g.q.items()))
    hit = memo.get(key)
    if hit is not None:
        return hit[1]
    kind = "open" if g.status.get(c) == "closed" else "close"
    out = frozenset(o for o, _, _ in sweep_penetrations(g, c, kind))
    if len(memo) >= _MEMO_SIZE:
        del memo[next(iter(memo))]  # the oldest
    memo[key] = (poses, out)
    return out


def clear_sweeps(g0: ContactGraph, gg: ContactGraph, moves: list[Move], status: dict[str, str]) -> list[Move]:
    """Moves with an aside and a move back for each object that stands in a sweep and would not move.

    The move back returns it to its goal pose (in ``gg``); :func:`sweep_edges`
    orders the aside before the sweep and the return after it.
    """
    moving = {m.object for m in moves}
    out = list(moves)
    for c in swept_containers(g0, gg, moves, status):
        for b in sorted(_in_sweep(g0, c)):
            x = _mover(g0, b)
            if x is None or x in moving:
                continue
            nid = max((m.id for m in out), default=-1) + 1
            out += [Move(nid, x, "aside"), Move(nid + 1, x, "goal", gg.parent[x], gg.surface[x], gg.pose[x])]
            moving.add(x)
    return out


def _mover(g: ContactGraph, b: str) -> str | None:
    """The object to pick so that ``b`` leaves: ``b`` itself, or its lowest movable support; ``None`` for a fixture."""
    x = b
    if not g.nodes[x].movable:
        return None
    while g.parent.get(x) not in (None, ROOT) and g.nodes[g.parent[x]].movable:
        x = g.parent[x]
    return x


def sweep_edges(
    g0: ContactGraph, gg: ContactGraph, seq: dict[str, list[Move]], opens, closes
) -> list[tuple[tuple, tuple, str, Move | None]]:
    """Constraints ``(u, v, why, leaving)`` of ``(P, C)``: leave a sweep before it, arrive in it after it.

    ``seq`` maps each moving object to its moves in order; ``opens`` and
    ``closes`` are the containers the plan opens and closes. ``leaving`` is
    the move that takes an object out of the sweep (an aside move before it
    breaks a cycle through the constraint), else ``None``.
    """
    out = []
    node = lambda m: ("move", m.id)  # noqa: E731
    for c in dict.fromkeys([*opens, *closes]):
        if g0.nodes[c].joint is None:
            continue
        step_in = ("open", c) if c in opens else ("close", c)
        step_out = ("close", c) if c in closes else ("open", c)
        for b in _in_sweep(g0, c):
            x = _mover(g0, b)
            if x in seq:
                out.append((node(seq[x][0]), step_in, f"{x} leaves the sweep of {c} first", seq[x][0]))
        for b in _in_sweep(gg, c):
            x = _mover(gg, b)
            if x in seq:
                # an aside before the arrival breaks a cycle through it (x leaves c while it is open, waits, arrives)
                out.append((step_out, node(seq[x][-1]), f"{x} arrives in the sweep of {c} after it", seq[x][-1]))
    return out


def sweep_blocked(g: ContactGraph, c: str, kind: str) -> str | None:
    """Why ``kind`` (``open`` / ``close``) of ``c`` cannot be done now: what its sweep passes through."""
    if g.nodes[c].joint is None:
        return None
    hits = sweep_penetrations(g, c, kind)
    if not hits:
        return None
    o, f, _ = hits[0]
    return f"its {'door' if g.nodes[c].joint.type == 'revolute' else 'drawer'} would pass through {o} {describe_sweep(f, kind)}"


class SweepGuard:
    """Refuses placements in the sweep of an ``open`` / ``close`` still to come (a PlacementChecker hook).

    ``pending()`` returns the ``(kind, container)`` steps not done yet.
    """

    def __init__(self, pending):
        self.pending = pending

    def __call__(self, g: ContactGraph, moved: list[str]) -> str | None:
        mset = set(moved)
        for kind, c in self.pending():
            node = g.nodes[c]
            if node.joint is None or c in mset or any(a in mset for a in g.ancestors(c)):
                continue
            if (kind == "open") != (g.status.get(c) == "closed"):
                continue
            riding = set(g.subtree(c)) if node.joint.moves_all else {c}
            against = [o for o in moved if o not in riding]
            if not against:
                continue
            # a close comes after every door and drawer inside is closed (R3): sweep in that configuration
            h = g
            for d in g.descendants(c):
                if g.nodes[d].joint is not None and g.status.get(d) == "opened" and c in g.containers_of(d):
                    h = h.copy() if h is g else h
                    h.set_status(d, "closed")
            hits = sweep_penetrations(h, c, kind, against=against)
            if hits:
                o, f, _ = hits[0]
                return f"{o} would be in the way of {kind} {c} ({describe_sweep(f, kind)})"
        return None
