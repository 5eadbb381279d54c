"""Temporal dependencies among the actions: the partially ordered set ``(P, C)`` of paper IV-B.

The actions come from the edit operations (:mod:`.edits`). With one arm a
pick is directly followed by its place, so the order is kept over *steps*:
a move (a pick and its place, :class:`.edits.Move`), an open, a close.
:func:`temporal_constraints` builds the order; it changes no move except to
add the aside moves that spatial feasibility requires. Three kinds of
constraints:

- action precedence: the moves of an object in their order; the parent (and
  every moving ancestor in the goal) reaches its goal before a child is put
  on it, ``Place(., v_p) < Place(v_p, v_c)``;
- spatial feasibility: before a parent moves, a child resting on it that
  must not come along is cleared: moved first when its goal is elsewhere, or
  put on the swap surface and brought back after the parent's place when it
  returns onto the parent (always when the parent is re-oriented); a child
  whose relation is unchanged rides along;
- accessibility: every container an action reaches into is opened before
  (outer to inner) and, when its goal status is closed, closed after (inner
  to outer), ``... < Open < Pick < ... < Place < Close < ...``. No other
  container is opened.

An *aside* move goes to temporary space at a pose chosen during the sort
(:mod:`.intermediate`); its object's next move brings it back. A *carrying*
move (``carry=True``, an aside or a goal move) takes the object's whole
subtree along: it clears a pick that would leave the object tipping (a
counterweight on it); the children with moves of their own leave it where
it was put, so "cleared before" binds the object's first move that does not
carry.
"""

from __future__ import annotations

from ..errors import InfeasibleGoal
from ..graph import ROOT, ContactGraph, ContainerStatus
from .digraph import DiGraph, find_cycle
from .edits import Move, MoveKind, insert_aside, reoriented
from .sweeps import sweep_edges  # a door's swing is space to clear first


class PartialOrder:
    """The partial order ``(P, C)`` over steps.

    Attributes
    ----------
    moves : list of Move
    extra : list of (int, int)
        The repair constraints, move ``a`` before move ``b``.
    opens, closes : tuple of str
        Containers opened / closed by the plan.
    graph : DiGraph
        Nodes ``("move", id)``, ``("open", c)``, ``("close", c)``; an edge
        ``u -> v`` (attribute ``why``) means ``u`` comes before ``v``.
    """

    def __init__(self, moves: list[Move], opens, closes, graph: DiGraph, extra=()):
        self.moves = moves
        self.extra = list(extra)
        self.opens = tuple(opens)
        self.closes = tuple(closes)
        self.graph = graph
        self._by_id = {m.id: m for m in moves}

    def move(self, mid: int) -> Move:
        return self._by_id[mid]

    def moves_of(self, obj: str) -> list[Move]:
        return [m for m in self.moves if m.object == obj]

    def action_order(self) -> DiGraph:
        """The same order over actions: ``("pick", id) -> ("place", id)`` for each move."""
        first = lambda n: ("pick", n[1]) if n[0] == "move" else n  # noqa: E731
        last = lambda n: ("place", n[1]) if n[0] == "move" else n  # noqa: E731
        A = DiGraph()
        for n in self.graph:
            A.add_node(first(n))
            if n[0] == "move":
                A.add_edge(first(n), last(n), why="pick < place")
        for u, v, why in self.graph.edges(data="why"):
            A.add_edge(last(u), first(v), why=why)
        return A


def _needs(g: ContactGraph, parent: str, surface: str) -> list[str]:
    """Containers with a status that must be opened to touch ``parent:surface`` (R3)."""
    if parent in (None, ROOT):
        return []
    out = [c for c in g.containers_of(parent) if g.nodes[c].has_status]
    if g.node_surface(parent, surface).is_contain and g.nodes[parent].has_status:
        out.insert(0, parent)
    return out


def _status_needs(g: ContactGraph, c: str) -> list[str]:
    return [d for d in g.containers_of(c) if g.nodes[d].has_status]


class ConstraintCycle(InfeasibleGoal):
    """The constraints of ``(P, C)`` form a cycle.

    ``aside`` is the id of a move whose object, sent to the swap surface
    first (:func:`.edits.insert_aside`), would break the cycle, or ``None``
    when no aside move does: then the cycle is a proof.
    """

    def __init__(self, reason: str, aside: int | None):
        super().__init__(reason)
        self.aside = aside


def temporal_constraints(
    g0: ContactGraph, gg: ContactGraph, moves: list[Move], status: dict[str, str], extra=(), *, ride_along: bool = True
) -> PartialOrder:
    """Build ``(P, C)`` (paper IV-B) from the moves of the edit path.

    Parameters
    ----------
    g0, gg : ContactGraph
        Initial and goal scenes.
    moves : list of Move
        The moves, each object's in order (:func:`.edits.goal_moves`, plus repairs).
    status : dict of str to str
        Goal status of every container (:func:`.edits.final_status`).
    extra : iterable of (int, int)
        Constraints ``(a, b)`` found by the sort: move ``a`` before move ``b``.
    ride_along : bool
        Let a child that returns onto a parent which is only moved (not
        re-oriented) ride along and be moved after the parent; otherwise it
        goes to the swap surface first.

    Returns
    -------
    PartialOrder
        Its ``moves`` are ``moves`` plus the aside moves that spatial
        feasibility requires (a child that must leave its parent and come
        back); its ``extra`` names them.

    Raises
    ------
    ConstraintCycle
        When the constraints form a cycle (the sort's repair loop breaks
        it with an aside move when one does, :mod:`.sort`).
    """
    G, opens, closes, moves, extra = _build(g0, gg, list(moves), status, list(extra), ride_along)
    cyc = find_cycle(G)
    if cyc is None:
        return PartialOrder(moves, opens, closes, G, extra)
    fix = next((G.edges[e]["aside"] for e in cyc if G.edges[e].get("aside") is not None), None)
    raise ConstraintCycle("temporal constraints form a cycle: " + "; ".join(G.edges[e]["why"] for e in cyc), fix)


def _build(g0, gg, moves, status, extra, ride_along):
    moves = list(moves)
    extra = list(extra)

    def by_obj() -> dict[str, list[Move]]:
        out: dict[str, list[Move]] = {}
        for m in moves:
            out.setdefault(m.object, []).append(m)
        return out

    def carried(P: str, seq: dict[str, list[Move]]):
        """Objects on ``P`` in ``g0`` that have moves, found through children that ride along."""
        stack = list(g0.children(P))
        while stack:
            c = stack.pop(0)
            if c in seq:
                yield c
            else:
                stack.extend(g0.children(c))

    def must_go_aside(P: str, C: str) -> bool:
        return gg.is_ancestor(P, C) and not (ride_along and not reoriented(g0, gg, P))

    # spatial feasibility, pass 1: children that must leave and come back get an aside move
    changed = True
    while changed:
        changed = False
        seq = by_obj()
        for P in list(seq):
            for C in carried(P, seq):
                if must_go_aside(P, C) and seq[C][0].kind != MoveKind.ASIDE:
                    moves, extra = insert_aside(moves, extra, seq[C][0].id)
                    changed = True
                    break
            if changed:
                break
    seq = by_obj()
    moving = set(seq)
    G = DiGraph()
    node = lambda m: ("move", m.id)  # noqa: E731
    for m in moves:
        G.add_node(node(m))

    def before(u, v, why: str, aside: int | None = None) -> None:
        if u != v:
            G.add_edge(u, v, why=why, aside=aside)

    def aside_hint(m: Move) -> int | None:
        """``m``'s id when an aside move before it may break a cycle through this edge."""
        ms = seq[m.object]
        k = ms.index(m)
        return m.id if m.kind == MoveKind.GOAL and (k == 0 or ms[k - 1].kind != MoveKind.ASIDE) else None

    # action precedence: an object's moves in order; moving goal ancestors first
    for o, ms in seq.items():
        for a, b in zip(ms, ms[1:]):
            before(node(a), node(b), f"moves of {o} in order")
    for m in moves:
        if m.kind != MoveKind.GOAL or m.target == ROOT:
            continue
        for A in [m.target, *gg.ancestors(m.target)]:
            if A in moving and m.object != A:
                before(node(seq[A][-1]), node(m), f"{A} in place before {m.object} goes on it")
    # spatial feasibility, pass 2; P's carrying moves take C along, so C leaves before P's first other move
    for P in seq:
        p0 = next((m for m in seq[P] if not m.carry), None)
        for C in carried(P, seq):
            if seq[C][0].carry and seq[C][0].kind == MoveKind.ASIDE:
                before(node(seq[C][0]), node(seq[P][0]), f"{C} aside with its subtree before {P} moves")
                if gg.is_ancestor(P, C):
                    before(node(seq[P][-1]), node(seq[C][1]), f"{C} back after {P} is placed")
            elif must_go_aside(P, C):
                if p0 is not None:
                    before(node(seq[C][0]), node(p0), f"{C} aside before {P} moves")
                before(node(seq[P][-1]), node(seq[C][1]), f"{C} back after {P} is placed")
            elif gg.is_ancestor(P, C):
                before(node(seq[P][-1]), node(seq[C][0]), f"{C} rides with {P}, then moves on it")
            elif p0 is not None:
                before(node(seq[C][0]), node(p0), f"{C} cleared before {P} moves", aside_hint(seq[C][0]))
    by_id = {m.id: m for m in moves}
    for a, b in extra:
        before(("move", a), ("move", b), f"repair: {by_id[a].object} leaves before {by_id[b]}", aside_hint(by_id[a]))

    # accessibility: which containers each step reaches into
    needs: dict[tuple, list[str]] = {}
    for o, ms in seq.items():
        g_src = gg if any(a in moving for a in g0.ancestors(o)) else g0
        for k, m in enumerate(ms):
            need = []
            if k == 0:
                need += _needs(g_src, g0.parent[o], g0.surface[o])
            elif ms[k - 1].kind == MoveKind.GOAL:
                need += _needs(gg, ms[k - 1].target, ms[k - 1].surface)
            if m.kind == MoveKind.GOAL:
                need += _needs(gg, m.target, m.surface)
            needs[node(m)] = list(dict.fromkeys(need))
    init = g0.status
    opens: list[str] = []
    closes: list[str] = []
    while True:
        reached = {c for n in needs.values() for c in n}
        want_open = [
            c
            for c in init
            if init[c] == ContainerStatus.CLOSED and (c in reached or status.get(c) == ContainerStatus.OPENED)
        ]
        want_close = [
            c
            for c in init
            if status.get(c) == ContainerStatus.CLOSED and (c in want_open or init[c] == ContainerStatus.OPENED)
        ]
        for c in want_open:
            needs[("open", c)] = _status_needs(g0, c)
        for c in want_close:
            needs[("close", c)] = _status_needs(gg, c)
        if want_open == opens and want_close == closes:
            break
        opens, closes = want_open, want_close
    for c in opens:
        G.add_node(("open", c))
    for c in closes:
        G.add_node(("close", c))
        if c in opens:
            before(("open", c), ("close", c), f"open {c} before closing it")
    for n, cs in needs.items():
        if n not in G:
            continue
        for c in cs:
            if c in opens:
                before(("open", c), n, f"{c} opened first")
            if c in closes:
                before(n, ("close", c), f"{c} closed after")
    for u, v, why, leaving in sweep_edges(g0, gg, seq, opens, closes):
        before(u, v, why, None if leaving is None else aside_hint(leaving))
    return G, opens, closes, moves, extra
