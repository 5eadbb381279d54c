"""Goal synthesis on deep stacks: the ancestry, the fitness and the proofs stay exact and iterative."""

from __future__ import annotations

import inspect
import sys
from contextlib import contextmanager

import cgplus
from cgplus.goal.feasibility import _find_cycle, infeasibility_reason
from cgplus.goal.problem import SynthesisProblem
from cgplus.goal.structure import Genome, ancestor_sets, crossover, initial_genome, mutation, rough_goal, unmet_count
from cgplus.graph import ROOT
from cgplus.problem import Goal, Relation
from cgplus.utils import rng as make_rng

from .scenes import plates


@contextmanager
def shallow_stack(frames: int = 120):
    """Allow only ``frames`` Python frames beyond the caller's: code that recurses once per object fails."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(len(inspect.stack(0)) + frames)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def _ancestors(sp: SynthesisProblem, genome: Genome, o: str) -> set[str]:
    """Walk the supports one by one: movable ones from the genome, then the fixture's own, then the root."""
    out, p = set(), genome[o][0]
    while p in genome:
        out.add(p)
        p = genome[p][0]
    if p != ROOT:
        out |= {p, *sp.g0.ancestors(p)}
    return out | {ROOT}


def _genomes(sp: SynthesisProblem, count: int) -> list[Genome]:
    rng = make_rng(3)
    out = [initial_genome(sp), rough_goal(sp, rng)]
    while len(out) < count:
        g = out[int(rng.integers(len(out)))]
        out.append(crossover(sp, g, rng) if rng.random() < 0.6 else mutation(sp, g, rng))
    return out


def test_the_ancestry_answers_as_walking_the_supports_does():
    n = 7
    rels = [Relation(f"plate_{j}", "in", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1)]
    sp = SynthesisProblem.build(plates(n, seed=1), Goal(tuple(rels)))
    names = [ROOT, *sp.g0.nodes]
    for genome in _genomes(sp, 30):
        anc = ancestor_sets(sp, genome)
        for o in genome:
            assert {t for t in names if anc.above(o, t)} == _ancestors(sp, genome, o), (o, genome)
        # the vectorised count of unmet relations agrees with one look-up per relation
        naive = sum(r.target not in _ancestors(sp, genome, r.object) for r in sp.goal.relations)
        assert unmet_count(sp, genome, anc) == naive


def test_a_chain_deeper_than_the_recursion_limit_is_numbered():
    sp = SynthesisProblem.build(plates(2, seed=0), Goal(()))
    n = sys.getrecursionlimit() + 200
    genome = Genome({f"p{i}": (f"p{i - 1}" if i else "table", "top", 0) for i in range(n)})
    anc = ancestor_sets(sp, genome)
    assert anc.above(f"p{n - 1}", "p0") and anc.above("p0", "table") and not anc.above("p0", f"p{n - 1}")
    assert anc.depth[f"p{n - 1}"] - anc.depth["p0"] == n - 1
    assert anc.subtree(f"p{n - 2}") == [f"p{n - 2}", f"p{n - 1}"]


def test_a_goal_cycle_longer_than_the_recursion_limit_is_found():
    n = sys.getrecursionlimit() + 200
    edges = {f"x{i}": {f"x{i + 1}"} for i in range(n)}
    assert _find_cycle(edges) is None
    edges[f"x{n}"] = {"x0"}
    cycle = _find_cycle(edges)
    assert cycle is not None and cycle[0] == cycle[-1] == "x0" and len(cycle) == n + 2


def test_a_long_chain_goal_is_judged_without_recursing_per_plate():
    scene, goal = cgplus.load_example("stacking", n=150, seed=0)
    assert len(goal.relations) == 149  # beyond 100 plates the goal is the chain
    sp = SynthesisProblem.build(scene, goal)
    with shallow_stack():
        assert infeasibility_reason(sp) is None
    start = initial_genome(sp)
    assert unmet_count(sp, start, ancestor_sets(sp, start)) == sum(not r.holds(scene) for r in goal.relations)
    stack = Genome(start)
    for i in range(2, 151):
        stack[f"plate_{i}"] = (f"plate_{i - 1}", "top", start[f"plate_{i}"][2])
    assert unmet_count(sp, stack, ancestor_sets(sp, stack)) == 0
