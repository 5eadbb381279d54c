"""A minimal directed graph for the partial order of paper IV-B.

The temporal constraints need nodes, attributed edges, predecessors, an
acyclicity test and one cycle to report; networkx offers all that and much
more, but importing it costs more than planning a ten-plate stack.
The methods used here keep networkx's names and meaning, so a reader who
knows ``nx.DiGraph`` knows this one.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterator


class _EdgeView:
    """``G.edges``: iterate ``(u, v)``, call with ``data=`` for attributes, index ``G.edges[u, v]``."""

    def __init__(self, succ: dict):
        self._succ = succ

    def __iter__(self) -> Iterator[tuple]:
        return ((u, v) for u, nbrs in self._succ.items() for v in nbrs)

    def __len__(self) -> int:
        return sum(len(n) for n in self._succ.values())

    def __getitem__(self, e: tuple) -> dict:
        u, v = e
        return self._succ[u][v]

    def __contains__(self, e) -> bool:
        u, v = e
        return u in self._succ and v in self._succ[u]

    def __call__(self, data: str | bool = False, default=None):
        if data is False:
            return iter(self)
        if data is True:
            return ((u, v, d) for u, nbrs in self._succ.items() for v, d in nbrs.items())
        return ((u, v, d.get(data, default)) for u, nbrs in self._succ.items() for v, d in nbrs.items())


class DiGraph:
    """Directed graph: nodes in insertion order, one attribute dict per edge ``u -> v``."""

    def __init__(self):
        self._succ: dict[Hashable, dict[Hashable, dict]] = {}
        self._pred: dict[Hashable, dict[Hashable, dict]] = {}

    def add_node(self, n: Hashable) -> None:
        if n not in self._succ:
            self._succ[n] = {}
            self._pred[n] = {}

    def add_edge(self, u: Hashable, v: Hashable, **attr) -> None:
        """Add ``u -> v`` (and the nodes); attributes of an existing edge are updated."""
        self.add_node(u)
        self.add_node(v)
        d = self._succ[u].setdefault(v, {})
        d.update(attr)
        self._pred[v][u] = d

    def has_edge(self, u: Hashable, v: Hashable) -> bool:
        return u in self._succ and v in self._succ[u]

    def predecessors(self, n: Hashable) -> Iterator:
        return iter(self._pred[n])

    def successors(self, n: Hashable) -> Iterator:
        return iter(self._succ[n])

    @property
    def nodes(self) -> list:
        return list(self._succ)

    @property
    def edges(self) -> _EdgeView:
        return _EdgeView(self._succ)

    def number_of_nodes(self) -> int:
        return len(self._succ)

    def number_of_edges(self) -> int:
        return len(self.edges)

    def __contains__(self, n) -> bool:
        return n in self._succ

    def to_networkx(self):
        """The same graph as a ``networkx.DiGraph`` (for analysis and tests; imports networkx)."""
        import networkx as nx

        G = nx.DiGraph()
        G.add_nodes_from(self)
        G.add_edges_from(self.edges(data=True))
        return G

    def __iter__(self) -> Iterator:
        return iter(self._succ)

    def __len__(self) -> int:
        return len(self._succ)


def find_cycle(G: DiGraph) -> list[tuple] | None:
    """The edges ``[(u, v), ...]`` of one directed cycle of ``G``, or ``None`` when it is acyclic.

    Iterative depth-first search with three colours; a grey node met again
    closes a cycle, read back along the DFS stack.
    """
    WHITE, GREY, BLACK = 0, 1, 2
    colour = dict.fromkeys(G, WHITE)
    for root in G:
        if colour[root] != WHITE:
            continue
        colour[root] = GREY
        path = [root]
        stack = [iter(G.successors(root))]
        while stack:
            v = next(stack[-1], None)
            if v is None:
                colour[path.pop()] = BLACK
                stack.pop()
            elif colour[v] == GREY:
                cyc = path[path.index(v) :] + [v]
                return list(zip(cyc, cyc[1:]))
            elif colour[v] == WHITE:
                colour[v] = GREY
                path.append(v)
                stack.append(iter(G.successors(v)))
    return None


def _reach(nbrs, n) -> set:
    seen, stack = set(), [n]
    while stack:
        for m in nbrs(stack.pop()):
            if m not in seen:
                seen.add(m)
                stack.append(m)
    return seen


def descendants(G: DiGraph, n) -> set:
    """Every node reachable from ``n`` (``n`` excluded, as in networkx)."""
    return _reach(G.successors, n) - {n}


def ancestors(G: DiGraph, n) -> set:
    """Every node from which ``n`` is reachable (``n`` excluded)."""
    return _reach(G.predecessors, n) - {n}


def is_directed_acyclic_graph(G: DiGraph) -> bool:
    return find_cycle(G) is None
