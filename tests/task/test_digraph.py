"""The partial order's small DiGraph agrees with networkx on cycles and edges."""

import networkx as nx
import numpy as np
import pytest

from cgplus.task.digraph import DiGraph, find_cycle, is_directed_acyclic_graph


@pytest.mark.parametrize("seed", range(30))
def test_cycles_agree_with_networkx(seed):
    r = np.random.default_rng(seed)
    n = int(r.integers(1, 12))
    G = DiGraph()
    for k in range(n):
        G.add_node(k)
    for _ in range(int(r.integers(0, 2 * n))):
        u, v = (int(x) for x in r.integers(0, n, 2))
        if u != v:
            G.add_edge(u, v, why=f"{u}<{v}")
    ref = G.to_networkx()
    assert is_directed_acyclic_graph(G) == nx.is_directed_acyclic_graph(ref)
    cyc = find_cycle(G)
    if cyc is not None:
        assert cyc[0][0] == cyc[-1][1]
        assert all(G.has_edge(u, v) for u, v in cyc)
        assert all(a[1] == b[0] for a, b in zip(cyc, cyc[1:]))


def test_edge_views():
    G = DiGraph()
    G.add_edge("a", "b", why="x")
    G.add_edge("b", "c")
    assert list(G.edges) == [("a", "b"), ("b", "c")]
    assert list(G.edges(data="why")) == [("a", "b", "x"), ("b", "c", None)]
    assert G.edges["a", "b"]["why"] == "x"
    assert list(G.predecessors("b")) == ["a"] and list(G.successors("b")) == ["c"]
    assert "c" in G and len(G) == 3 and G.number_of_edges() == 2


@pytest.mark.parametrize("seed", range(10))
def test_reachability_agrees_with_networkx(seed):
    from cgplus.task.digraph import ancestors, descendants

    r = np.random.default_rng(seed)
    G = DiGraph()
    for _ in range(20):
        u, v = (int(x) for x in r.integers(0, 10, 2))
        if u != v:
            G.add_edge(u, v)
    ref = G.to_networkx()
    for n in G:
        assert descendants(G, n) == nx.descendants(ref, n)
        assert ancestors(G, n) == nx.ancestors(ref, n)
