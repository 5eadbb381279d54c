"""Supporting structure synthesis by a genetic algorithm (paper section III-A).

A genome is a parse tree over the movable objects: for each one, its parent,
the parent's surface and its own resting face. ``crossover`` transplants a
subtree to another admissible parent (one that is not its descendant and whose
supporting attribute admits it), ``mutation`` switches a node's supporting
surface or resting face, the fitness is the area-occupation score of eq. (4)
plus penalties for unmet goal relations and for slots that cannot hold what
they carry, and selection is by tournament.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..graph import ROOT
from ..problem import RelationKind
from ..utils import rng as make_rng
from .nogoods import Nogoods
from .problem import SynthesisProblem

Placement = tuple[str, str, int]  # (parent, surface, face)


@dataclass(frozen=True)
class GAParams:
    """Parameters of the genetic algorithm (defaults work for every built-in scenario)."""

    population: int = 24
    generations: int | None = None
    """Generation budget; ``None`` searches until the time limit (400 when there is none)."""
    restart_after: int = 60
    """Generations without improvement before the population is refreshed."""
    tournament: int = 3
    crossover_rate: float = 0.8
    mutation_rate: float = 0.3
    elites: int = 2
    theta: float = 0.9
    """Area-occupation threshold of eq. (4)."""
    w_relation: float = 100.0
    w_infeasible: float = 50.0
    w_move: float = 0.1
    w_reorient: float = 0.05
    """Cost of each object not resting on the face it starts on (turning things over is work)."""
    w_overhang: float = 0.5
    """Cost of a child whose outline is larger than the surface it rests on (stable only by balance)."""
    w_overfull: float = 5.0
    """Cost of a support surface whose children's outlines add up to more than its area."""
    polish: int = 200
    """Scorings the single-move polish of the best structure may spend before it is tried."""
    patience: int = 15
    """Generations to keep searching after the first valid structure, for a fitter one."""
    rough: bool = True
    """Start from the scene edited by the goal relations; ``False`` starts from the scene as it is."""


class Genome(dict):
    """``{object: (parent, surface, face)}`` for every movable object."""

    def key(self) -> tuple:
        return tuple(sorted(self.items()))

    def children(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for o, (p, _, _) in self.items():
            out.setdefault(p, []).append(o)
        return out

    def path_to_fixture(self, o: str) -> list[str]:
        """``o``'s movable supports in this genome, nearest first, then the fixture (or root) below them."""
        out = []
        p = self[o][0]
        while p in self:
            out.append(p)
            p = self[p][0]
        out.append(p)  # a fixture or the root
        return out

    def subtree(self, o: str, children: dict[str, list[str]] | None = None) -> list[str]:
        ch = self.children() if children is None else children
        out, stack = [], [o]
        while stack:
            x = stack.pop()
            out.append(x)
            stack.extend(ch.get(x, []))
        return out


@dataclass
class Score:
    """Cost of a genome (lower is better) and its parts."""

    cost: float
    unmet: int
    infeasible: int
    occupation: float
    moved: int

    @property
    def valid(self) -> bool:
        return self.unmet == 0 and self.infeasible == 0


def initial_genome(sp: SynthesisProblem) -> Genome:
    """The scene as it is, as a genome."""
    g0 = sp.g0
    return Genome({o: (g0.parent[o], g0.surface[o], sp.face0[o]) for o in sp.movable})


def _fixture_and_supports(sp: SynthesisProblem, x: str) -> list[str]:
    return [] if x == ROOT else [x, *sp.g0.ancestors(x)]


def need_pairs(sp: SynthesisProblem) -> tuple[dict[str, int], list[tuple[str, str]], np.ndarray, np.ndarray]:
    """Node numbers (the root 0, then the scene's objects) and ``need_in`` as pairs ``(object, target)``.

    Pairs are in ``need_in``'s order, targets sorted, with the arrays of their
    objects' and targets' numbers: unmet relations are counted with one
    vectorised interval test instead of one look-up per relation.
    """
    if sp.need_pairs is None:
        index = {ROOT: 0, **{o: k + 1 for k, o in enumerate(sp.g0.nodes)}}
        pairs = [(o, t) for o, ts in sp.need_in.items() for t in sorted(ts)]
        objs = np.array([index[o] for o, _ in pairs], dtype=np.intp)
        targets = np.array([index[t] for _, t in pairs], dtype=np.intp)
        sp.need_pairs = (index, pairs, objs, targets)
    return sp.need_pairs


class Ancestry:
    """Who supports whom in a genome: the forest of supports numbered in pre-order (Euler tour).

    The forest has the root ``scene``, the fixtures (under their nearest fixed
    support in the scene) and the movable objects (under their genome parent).
    ``t`` supports ``o``, directly or not, exactly when ``o``'s number lies in
    ``t``'s interval, so every question is ``O(1)`` and the whole is ``O(n)``
    to build and to keep, whatever the depth of the stacks (a chain of a
    thousand plates has half a million ancestor pairs). Do not modify.
    """

    __slots__ = ("tin", "tout", "depth", "order", "_arrays")

    def __init__(self, sp: SynthesisProblem, genome: Genome):
        g0 = sp.g0
        fixed = sp.fixture_tree
        if fixed is None:  # the same for every structure: once per problem (a large scene has thousands of nodes)
            fixed = {}
            for o, node in g0.nodes.items():
                if not node.movable:
                    p = g0.parent.get(o)
                    while p not in (None, ROOT) and g0.nodes[p].movable:
                        p = g0.parent.get(p)  # a fixture's place is fixed: it hangs under fixed supports only
                    fixed.setdefault(ROOT if p is None else p, []).append(o)
            sp.fixture_tree = fixed
        children: dict[str, list[str]] = {p: list(cs) for p, cs in fixed.items()}
        for o, (p, _, _) in genome.items():
            children.setdefault(p, []).append(o)
        self.tin: dict[str, int] = {}
        self.tout: dict[str, int] = {}
        self.depth: dict[str, int] = {ROOT: 0}
        self.order: list[str] = []
        """Every node reached from the root, in pre-order: a subtree is a contiguous slice."""
        self._arrays = None
        stack = [(ROOT, False)]
        while stack:
            x, done = stack.pop()
            if done:
                self.tout[x] = len(self.order) - 1
                continue
            self.tin[x] = len(self.order)
            self.order.append(x)
            stack.append((x, True))
            d = self.depth[x] + 1
            for c in reversed(children.get(x, ())):
                if c not in self.tin:
                    self.depth[c] = d
                    stack.append((c, False))

    def above(self, o: str, t: str) -> bool:
        """Whether ``t`` supports ``o`` directly or not (``t`` an ancestor of ``o``; the root supports all)."""
        if t == ROOT:
            return True
        i, a = self.tin.get(o), self.tin.get(t)
        return i is not None and a is not None and a < i <= self.tout[t]

    def under(self, o: str, t: str) -> bool:
        """Whether ``o`` is ``t`` or in ``t``'s subtree."""
        return o == t or self.above(o, t)

    def subtree(self, t: str) -> list[str]:
        """``t`` and everything it supports (fixtures included), in pre-order."""
        i = self.tin.get(t)
        return [] if i is None else self.order[i : self.tout[t] + 1]

    def holds_in(self, sp: SynthesisProblem) -> np.ndarray:
        """For each pair of :func:`need_pairs`, whether its target supports its object."""
        index, _, objs, targets = need_pairs(sp)
        if self._arrays is None:
            tin = np.full(len(index), -1, dtype=np.intp)
            tout = np.full(len(index), -2, dtype=np.intp)
            for x, k in self.tin.items():
                tin[index[x]] = k
                tout[index[x]] = self.tout[x]
            self._arrays = (tin, tout)
        tin, tout = self._arrays
        i, a = tin[objs], tin[targets]
        return (i >= 0) & (a >= 0) & (a < i) & (i <= tout[targets])


def holds(sp: SynthesisProblem, genome: Genome, rel, anc: Ancestry | None = None) -> bool:
    """Whether goal relation ``rel`` holds in the structure ``genome`` (``anc``: :func:`ancestor_sets`)."""
    if rel.object not in genome:  # a fixture: it cannot move
        g0 = sp.g0
        return (
            g0.parent[rel.object] == rel.target
            if rel.kind == RelationKind.ON
            else g0.is_ancestor(rel.target, rel.object)
        )
    if rel.kind == RelationKind.ON:
        return genome[rel.object][0] == rel.target
    if rel.target == ROOT:
        return True
    if anc is None:
        anc = ancestor_sets(sp, genome)
    return anc.above(rel.object, rel.target)


def unmet_count(sp: SynthesisProblem, genome: Genome, anc: Ancestry) -> int:
    """How many goal relations do not hold in ``genome`` (``anc``: :func:`ancestor_sets`)."""
    n = sp.fixture_unmet
    met = anc.holds_in(sp)
    n += len(met) - int(met.sum())
    for o, ts in sp.need_on.items():
        p = genome[o][0]
        n += sum(t != p for t in ts)
    return n


def unmet_relations(sp: SynthesisProblem, genome: Genome, anc: Ancestry) -> list[tuple[str, str, str]]:
    """The goal relations of movable objects that do not hold in ``genome``, as ``(object, kind, target)``, sorted."""
    pairs = need_pairs(sp)[1]
    out = [(o, RelationKind.IN, t) for k in np.flatnonzero(~anc.holds_in(sp)) for o, t in [pairs[k]]]
    for o, ts in sp.need_on.items():
        p = genome[o][0]
        out.extend((o, RelationKind.ON, t) for t in ts if t != p)
    return out


def ancestor_sets(sp: SynthesisProblem, genome: Genome) -> Ancestry:
    """Who supports whom in ``genome`` (:class:`Ancestry`).

    Remembered for the last few hundred structures (fewer in a large scene,
    so that they hold about 64,000 nodes): a child starts as a copy of a
    parent whose ancestry the fitness has just computed. Do not modify.
    """
    key = tuple(genome.items())
    hit = sp.ancestor_cache.get(key)
    if hit is not None:
        return hit
    if len(sp.ancestor_cache) > max(16, 64_000 // max(1, len(genome))):  # at most about 64,000 numbered nodes
        sp.ancestor_cache.clear()
    out = Ancestry(sp, genome)
    sp.ancestor_cache[key] = out
    return out


def best_slot(sp: SynthesisProblem, o: str, f: int, p: str, pface: int | None, rng: np.random.Generator) -> str | None:
    """A usable surface of ``p`` that fits ``o`` on face ``f``, preferring contain surfaces, else any usable one."""
    names = sp.slots_of(p, pface)
    if not names:
        return None
    fit = [s for s in names if sp.fits(o, f, (p, s))]
    pool = fit or names
    contain = [s for s in pool if np.isfinite(sp.slot_height[p, s])]
    pool = contain or pool
    return pool[int(rng.integers(len(pool)))]


def rough_goal(sp: SynthesisProblem, rng: np.random.Generator, deadline=None) -> Genome:
    """The initial scene edited by the goal relations (the rough goal ``cg_g^+'``)."""
    genome = initial_genome(sp)
    known: dict[str, set[str]] = {}  # ancestors of objects looked at since the last edit

    def above(o: str, t: str) -> bool:
        if o not in known:
            chain = genome.path_to_fixture(o)
            known[o] = {*chain, *_fixture_and_supports(sp, chain[-1])}  # a fixture's own ancestors count too
        return t in known[o]

    for _ in range(3):
        for k, rel in enumerate(sp.goal.relations):
            if deadline is not None and k % 64 == 0:
                deadline.check()
            o, t = rel.object, rel.target
            if o not in genome:
                continue
            if (genome[o][0] == t) if rel.kind == RelationKind.ON else (t == ROOT or above(o, t)):
                continue
            if t in genome and (t == o or above(t, o)):
                continue  # would make a cycle; the GA has to rearrange
            f = genome[o][2]
            s = best_slot(sp, o, f, t, genome[t][2] if t in genome else None, rng)
            if s is not None:
                genome[o] = (t, s, f)
                known.clear()
    return genome


def evaluate(sp: SynthesisProblem, genome: Genome, params: GAParams, nogoods: Nogoods | None = None) -> Score:
    """Fitness of ``genome``: eq. (4) plus penalties (see the module docstring)."""
    anc = ancestor_sets(sp, genome)
    unmet = unmet_count(sp, genome, anc)
    infeasible = 0
    if nogoods:
        groups: dict[tuple[str, str], list[str]] = {}
        for o, (p, s, _) in genome.items():
            groups.setdefault((p, s), []).append(o)
        infeasible += nogoods.count(genome, groups)
    if sp.ends_opened:
        infeasible += len(shut_in(sp, genome))
    occupation = 0.0
    overhang = overfull = moved = turned = 0
    load: dict[tuple[str, str], float] = {}
    contained = []
    terms = sp.placement_terms
    for o, (p, s, f) in genome.items():
        pface = genome[p][2] if p in genome else None
        key = (o, p, s, f, pface)
        t = terms.get(key)
        if t is None:
            t = terms[key] = _placement_terms(sp, o, p, s, f, pface)
        bad, area, over, mv, tr, inside = t
        infeasible += bad
        moved += mv
        turned += tr
        if inside:
            contained.append(o)
        if area is None:
            continue  # not a slot it can use
        load[p, s] = load.get((p, s), 0.0) + area
        overhang += over
    for slot, area in load.items():
        ratio = area / sp.slot_area[slot]
        if ratio > 1.0:
            if np.isfinite(sp.slot_height[slot]):
                infeasible += 1  # outlines must lie inside a container's floor: they cannot all fit
            else:
                overfull += 1  # on a support surface they might, by overhanging it
        occupation += max(ratio, params.theta) - params.theta
    # a contained stack must fit under the container's ceiling: each rider above it counts, as each object
    # too tall for its container does (counted by fits above), so piling the misfits up is no cheaper
    if contained:
        children = genome.children()
        for o in contained:
            p, s, _f = genome[o]
            infeasible += len(_above_ceiling(sp, genome, children, o, sp.slot_height[p, s]))
    cost = (
        params.w_relation * unmet
        + params.w_infeasible * infeasible
        + occupation
        + params.w_move * moved
        + params.w_overhang * overhang
        + params.w_reorient * turned
        + params.w_overfull * overfull
    )
    return Score(cost, unmet, infeasible, occupation, moved)


def shut_in(sp: SynthesisProblem, genome: Genome) -> list[tuple[str, str]]:
    """``(x, c)``: a container ``x`` that ends opened inside a container ``c`` that ends closed (R3 forbids it).

    Closing ``c`` needs every container inside it closed, and opening ``x``
    needs every container it is inside opened: the pair can end so only when
    it already stands so (``x`` opened inside ``c`` closed in the initial
    scene, on the same supports).
    """
    g0, out = sp.g0, []
    for x in sp.ends_opened:
        chain, cur = [], x
        while cur in genome:
            p, s, _ = genome[cur]
            chain.append((cur, p, s))
            cur = p
        while cur != ROOT and cur in g0.nodes and g0.parent.get(cur) is not None:
            chain.append((cur, g0.parent[cur], g0.surface[cur]))
            cur = g0.parent[cur]
        for y, p, s in chain:
            if p == ROOT or sp.end_status(p) != "closed" or not g0.node_surface(p, s).is_contain:
                continue
            as_now = g0.status.get(x) == "opened" and all(
                g0.parent.get(z) == q and g0.surface.get(z) == t for z, q, t in chain[: chain.index((y, p, s)) + 1]
            )
            if not as_now:
                out.append((x, p))
                break
    return out


def _placement_terms(sp: SynthesisProblem, o: str, p: str, s: str, f: int, pface) -> tuple:
    """``o`` on ``p:s`` on face ``f`` (``p`` on ``pface``): what it adds to the fitness, whatever the rest is.

    ``(infeasible, area, overhangs, moved, turned, contained)``; ``area`` is
    ``None`` when ``s`` is no slot ``p`` offers on that face.
    """
    g0 = sp.g0
    moved = int((p, s, f) != (g0.parent[o], g0.surface[o], sp.face0[o]))
    turned = int(f != sp.face0[o])
    contained = bool(np.isfinite(sp.slot_height.get((p, s), np.inf)))
    if s not in sp.slots_of(p, pface):
        return 1, None, 0, moved, turned, contained
    bad = 0
    if f not in sp.steady[o] and moved:
        bad += 1  # put down on a face that would not stand with the planner's margin
    if not sp.fits(o, f, (p, s)):
        bad += 1
    # eq. (4) counts the overlap of child and parent regions: at most the parent's area
    area = min(sp.fp_area[o, f], sp.slot_area[p, s])
    return bad, area, int(sp.overhangs(o, f, (p, s))), moved, turned, contained


def _above_ceiling(sp: SynthesisProblem, genome: Genome, children: dict[str, list[str]], o: str, h: float) -> list[str]:
    """The riders of ``o`` (not ``o``) whose top is above ``h``, the ceiling over ``o``'s resting face.

    The stack on ``o`` fits under ``h`` exactly when ``o`` does (:meth:`.SynthesisProblem.fits`) and this is empty.
    """
    out = []
    todo = [(c, 0.0, o) for c in children.get(o, [])]
    while todo:
        x, z, p = todo.pop()
        zx = sp.surface_z.get((p, genome[p][2], genome[x][1]))
        if zx is None:
            continue
        z += zx
        f = genome[x][2]
        if z + sp.height[x, f] > h + 1e-9:
            out.append(x)
        todo.extend((c, z, x) for c in children.get(x, []))
    return out


def _unhappy(sp: SynthesisProblem, genome: Genome) -> tuple[str, ...]:
    """Objects worth moving: with an unmet relation, on a slot that cannot hold them, or riding too high.

    A rider on a stack that does not fit under its container's ceiling is
    one: taking it off is how the stack comes to fit. Remembered
    for the last few hundred structures: crossover and mutation start from
    a copy of a parent that the tournament picks again and again.
    """
    key = tuple(genome.items())
    hit = sp.unhappy_cache.get(key)
    if hit is None:
        if len(sp.unhappy_cache) > 256:
            sp.unhappy_cache.clear()
        hit = sp.unhappy_cache[key] = tuple(_unhappy_objects(sp, genome))
    return hit


def _unhappy_objects(sp: SynthesisProblem, genome: Genome) -> list[str]:
    anc = ancestor_sets(sp, genome)
    out = list(dict.fromkeys(o for o, _, _ in unmet_relations(sp, genome, anc)))
    if sp.ends_opened:
        out.extend(x for x, _ in shut_in(sp, genome))
    children = None
    for o, (p, s, f) in genome.items():
        pface = genome[p][2] if p in genome else None
        if s not in sp.slots_of(p, pface) or not sp.fits(o, f, (p, s)):
            out.append(o)
            continue
        h = sp.slot_height.get((p, s), np.inf)
        if np.isfinite(h):
            children = genome.children() if children is None else children
            high = _above_ceiling(sp, genome, children, o, h)
            if high:
                # what may go without breaking a relation: a rider that sticks out and need not stay on its
                # parent (it may lie down, or stand elsewhere in the container), and a rider free of relations
                # (offering the riders "on" relations hold, or the base, sent the GA of the random suite's
                # shuffles after stacks those relations keep together)
                free = [c for c in genome.subtree(o, children)[1:] if c not in sp.need_in and c not in sp.need_on]
                out.extend(dict.fromkeys([*(c for c in high if c not in sp.need_on), *free]))
    return out


def chain_move(sp: SynthesisProblem, genome: Genome, rng: np.random.Generator) -> Genome | None:
    """Meet an unmet relation by moving a subtree under the node it must be above; ``None`` if none is unmet.

    For ``o in t``: if ``t`` stands on ``o``, ``t`` first takes ``o``'s place;
    then ``o`` goes onto the highest node of ``t``'s subtree that it must be
    above, and whatever stood there that must be above ``o`` moves onto
    ``o``. Repeated, this sorts a chain by insertion instead of waiting for
    random transplants to line it up.
    """
    anc = ancestor_sets(sp, genome)
    unmet = unmet_relations(sp, genome, anc)
    if not unmet:
        return None
    o, kind, t = unmet[int(rng.integers(len(unmet)))]
    child = Genome(genome)
    children = child.children()
    f = child[o][2]
    if t in child and t in child.subtree(o, children):
        p0, s0, _ = child[o]
        child[t] = (p0, s0, child[t][2])  # t takes o's place, o is now free to go above it
        children = child.children()
    blocked = set(child.subtree(o, children))
    if t in blocked:
        return child
    must = sp.need_in.get(o, frozenset())
    above_o = sp.above.get(o, frozenset())
    if kind == RelationKind.ON:
        hosts = [t]
    else:
        hosts = [x for x in ([t, *child.subtree(t, children)] if t in child else [t]) if x not in blocked]
        hosts = [x for x in hosts if x == t or x in must] or hosts[:1]
        dep = ancestor_sets(sp, child).depth
        depth = {x: dep.get(x, 0) if x in child else 0 for x in hosts}
        top = max(depth.values())
        hosts = [x for x in hosts if depth[x] == top]
    p = hosts[int(rng.integers(len(hosts)))]
    pface = child[p][2] if p in child else None
    slot = best_slot(sp, o, f, p, pface, rng)
    if slot is None and p in child:
        # p lies on a face with nothing usable on top (a plate upside down): turn it back first
        pp, ps, _ = child[p]
        for f2 in sorted(sp.faces(p), key=lambda x: x != sp.face0[p]):
            if sp.slots_of(p, f2) and ps in sp.slots_of(pp, child[pp][2] if pp in child else None):
                child[p] = (pp, ps, f2)
                pface = f2
                slot = best_slot(sp, o, f, p, pface, rng)
                break
    if slot is None or not sp.fits(o, f, (p, slot)):
        return child
    riders = [c for c in children.get(p, []) if c != o and c in above_o and child[c][1] == slot]
    child[o] = (p, slot, f)
    for c in riders:  # splice: o goes between p and what must be above o
        s2 = best_slot(sp, c, child[c][2], o, f, rng)
        if s2 is not None:
            child[c] = (o, s2, child[c][2])
    return child


def crossover(sp: SynthesisProblem, genome: Genome, rng: np.random.Generator) -> Genome:
    """Break a supporting relation and transplant the child's subtree to another admissible parent.

    Half the time, when a goal relation is unmet, the transplant is aimed
    (:func:`chain_move`).
    """
    if rng.random() < 0.5:
        aimed = chain_move(sp, genome, rng)
        if aimed is not None:
            return aimed
    child = Genome(genome)
    unhappy = _unhappy(sp, child)
    pool = unhappy if unhappy and rng.random() < 0.7 else list(child)
    c = pool[int(rng.integers(len(pool)))]
    f = child[c][2]
    blocked = set(child.subtree(c))
    anc = ancestor_sets(sp, child)
    targets = [t for x, _, t in unmet_relations(sp, child, anc) if x == c]
    if targets and rng.random() < 0.5:
        t = targets[int(rng.integers(len(targets)))]
        # "in": the target itself or anything that ends up in it
        inside = [x for x in child if x not in blocked and anc.above(x, t)]
        candidates = [t, *inside] if t not in blocked else inside
    else:
        candidates = [x for x in [ROOT, *sp.g0.nodes] if x not in blocked]
    rng.shuffle(candidates)
    for p in candidates:
        pface = child[p][2] if p in child else None
        s = best_slot(sp, c, f, p, pface, rng)
        if s is not None and sp.fits(c, f, (p, s)):
            child[c] = (p, s, f)
            return child
    return child


def mutation(sp: SynthesisProblem, genome: Genome, rng: np.random.Generator) -> Genome:
    """Switch a random node's resting face or its supporting surface on the same parent."""
    child = Genome(genome)
    unhappy = _unhappy(sp, child)
    pool = unhappy if unhappy and rng.random() < 0.5 else list(child)
    m = pool[int(rng.integers(len(pool)))]
    p, s, f = child[m]
    nfaces = len(sp.g0.nodes[m].resting_faces)
    if nfaces > 1 and rng.random() < 0.5:
        f = int(rng.integers(nfaces))
        pface = child[p][2] if p in child else None
        s2 = best_slot(sp, m, f, p, pface, rng)
        child[m] = (p, s2 if s2 is not None else s, f)
    else:
        pface = child[p][2] if p in child else None
        names = sp.slots_of(p, pface)
        if names:
            child[m] = (p, names[int(rng.integers(len(names)))], f)
    return child


def tournament(scores: list[Score], k: int, rng: np.random.Generator) -> int:
    idx = rng.integers(len(scores), size=k)
    return int(min(idx, key=lambda i: scores[i].cost))


class StructureSearch:
    """The genetic algorithm of paper III-A as a stream of valid structures, fittest first.

    Iterating yields each valid structure (every goal relation met, no slot
    known to fail) at most once, the fittest found so far first, after the
    population has had ``patience`` generations to improve on it (or at once
    when it reaches the lower bound). Between yields the GA evolves on; what
    the consumer learns about a yielded structure goes into ``nogoods`` and
    changes the fitness of similar structures from then on. Iteration ends
    when the generation budget is spent; :class:`PlanningTimeout` ends it at
    the deadline.
    """

    def __init__(
        self,
        sp: SynthesisProblem,
        params: GAParams,
        nogoods: Nogoods,
        rng: np.random.Generator,
        deadline,
        *,
        unlimited: bool = False,
        progress=None,
    ):
        self.sp, self.params, self.nogoods, self.rng, self.deadline = sp, params, nogoods, rng, deadline
        self.progress = progress
        if params.generations is not None:
            self.limit: int | None = params.generations
        else:
            self.limit = None if unlimited else 400
        self.generations = self.evaluations = self.restarts = 0
        self.tried: set[tuple] = set()
        self._scores: dict[tuple, tuple[int, Score]] = {}

    def score(self, genome: Genome) -> Score:
        """Fitness of ``genome`` under what is known now (cached per genome and nogood version)."""
        k = genome.key()
        hit = self._scores.get(k)
        if hit is None or hit[0] != self.nogoods.version:
            hit = (self.nogoods.version, evaluate(self.sp, genome, self.params, self.nogoods))
            self.evaluations += 1
            self._scores[k] = hit
        sc = hit[1]
        if k in self.tried:
            sc = Score(sc.cost + self.params.w_infeasible, sc.unmet, sc.infeasible + 1, sc.occupation, sc.moved)
        return sc

    def lower_bound(self) -> float:
        """No structure costs less than moving each object whose relation is unmet at the start."""
        sp = self.sp
        start = initial_genome(sp)
        anc0 = ancestor_sets(sp, start)
        return self.params.w_move * len({o for o, _, _ in unmet_relations(sp, start, anc0)})

    def polish(self, genome: Genome) -> Genome:
        """Hill-climb from ``genome`` by single moves (one object to another parent's slot, or a face), fittest first.

        The GA finds a good structure; the best one is often one move away
        (an object that need not be moved put back, one not turned over).
        """
        best, cost = genome, self.score(genome).cost
        budget = self.params.polish  # scorings: a large structure has many neighbours, most no better
        improved = True
        while improved and budget > 0:
            improved = False
            self.deadline.check()
            for nb in self._neighbours(best):
                budget -= 1
                if budget < 0:
                    break
                sc = self.score(nb)
                if sc.valid and sc.cost < cost - 1e-9:
                    best, cost, improved = nb, sc.cost, True
                    break
        return best

    def _neighbours(self, genome: Genome):
        """Single moves that keep every goal relation met (checked on the ancestry before any scoring)."""
        sp = self.sp
        g0 = sp.g0
        initial = initial_genome(sp)
        anc = ancestor_sets(sp, genome)

        # what each subtree must be in, outside itself: summed from the leaves up, once
        outside: dict[str, set[str]] = {}
        pending: dict[str, set[str]] = {}
        for x in reversed(anc.order):
            if x not in genome:
                continue
            need = {t for t in [*sp.need_in.get(x, ()), *pending.pop(x, ())] if not anc.under(t, x)}
            outside[x] = need
            pending.setdefault(genome[x][0], set()).update(need)

        def deepest_need(o: str) -> str | None | bool:
            """The deepest of what ``o``'s subtree must be in outside itself (``None``: nothing).

            The targets must lie on one chain of supports for any new parent to
            keep them all; ``False`` when they do not.
            """
            need = outside.get(o)
            if not need:
                return None
            d = max(sorted(need), key=lambda t: anc.depth.get(t, -1))
            return d if all(anc.under(d, t) for t in need) else False

        for o in genome:
            p, s, f = genome[o]
            d = deepest_need(o)
            if d is False:
                continue  # what o's subtree must be in does not lie on one chain: every move breaks it

            def keeps_relations(q: str, o=o, d=d) -> bool:
                # what the moved subtree must be in, outside itself, must be q or below q
                return (d is None or anc.under(q, d)) and all(t == q for t in sp.need_on.get(o, ()))

            if genome[o] != initial[o]:
                ip = initial[o][0]
                if not anc.under(ip, o) and keeps_relations(ip):
                    yield Genome({**genome, o: initial[o]})  # put it back where it was
            for q in [ROOT, *g0.nodes]:
                if q == p or anc.under(q, o) or not keeps_relations(q):
                    continue
                qface = genome[q][2] if q in genome else None
                for s2 in sp.slots_of(q, qface):
                    if sp.fits(o, f, (q, s2)):
                        yield Genome({**genome, o: (q, s2, f)})
            for f2 in sp.faces(o):
                if f2 != f:
                    s2 = s if s in sp.slots_of(p, genome[p][2] if p in genome else None) else None
                    if s2 is not None:
                        yield Genome({**genome, o: (p, s2, f2)})

    def _seed(self) -> Genome:
        if self.params.rough:
            return rough_goal(self.sp, make_rng(self.rng.integers(2**63)), self.deadline)
        return initial_genome(self.sp)

    def __iter__(self):
        sp, ga, rng = self.sp, self.params, self.rng
        pop = [self._seed()]
        while len(pop) < ga.population:
            pop.append(crossover(sp, pop[0], rng) if rng.random() < 0.5 else mutation(sp, pop[0], rng))
        candidates: dict[tuple, tuple[float, Genome]] = {}
        lower_bound = self.lower_bound()
        first_valid: int | None = None
        best_seen, stale = np.inf, 0
        gen = -1
        while self.limit is None or gen + 1 < self.limit:
            gen += 1
            self.deadline.check()
            self.generations = gen + 1
            scores = [self.score(g) for g in pop]
            order = np.argsort([s.cost for s in scores], kind="stable")
            if self.progress:
                self.progress(gen, float(scores[order[0]].cost))
            for i in order:
                if scores[i].valid:
                    candidates.setdefault(pop[i].key(), (scores[i].cost, pop[i]))
            if first_valid is None and candidates:
                first_valid = gen
            best_cost = min((c for c, _ in candidates.values()), default=np.inf)
            if candidates and (
                gen - first_valid >= ga.patience
                or (self.limit is not None and gen == self.limit - 1)
                or best_cost <= lower_bound + 1e-9
            ):
                _, best = min(candidates.values(), key=lambda cg: cg[0])
                del candidates[best.key()]
                if best_cost > lower_bound + 1e-9:
                    best = self.polish(best)
                self.tried.add(best.key())
                yield best
                # what the consumer learnt may have ruled out other candidates
                candidates = {k: (self.score(g).cost, g) for k, (_, g) in candidates.items() if self.score(g).valid}
                first_valid = gen if candidates else None
            if scores[order[0]].cost < best_seen - 1e-9:
                best_seen, stale = scores[order[0]].cost, 0
            else:
                stale += 1
            if stale >= ga.restart_after:
                # stagnation: keep the elites, refill with fresh variations of the rough goal
                seed_genome = self._seed()
                pop = [pop[i] for i in order[: ga.elites]] + [
                    mutation(sp, crossover(sp, seed_genome, rng), rng) for _ in range(ga.population - ga.elites)
                ]
                best_seen, stale = np.inf, 0
                self.restarts += 1
                continue
            nxt = [pop[i] for i in order[: ga.elites]]
            while len(nxt) < ga.population:
                child = pop[tournament(scores, ga.tournament, rng)]
                if rng.random() < ga.crossover_rate:
                    child = crossover(sp, child, rng)
                if rng.random() < ga.mutation_rate:
                    child = mutation(sp, child, rng)
                nxt.append(child)
            pop = nxt
