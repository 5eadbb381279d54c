"""Goal configuration synthesis (paper section III): structure by GA, then poses by Alg. 1.

:func:`synthesize_goal` turns a rough goal into a complete, physically valid
goal scene: who supports whom, on which surface and resting face, and every
pose. It is anytime and bounded by ``time_limit``; simple infeasibility is
proven before any search (:mod:`.feasibility`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import PlanningTimeout, Status
from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery
from ..graph import ROOT, ContactGraph
from ..problem import Goal
from ..rules import check_scene
from ..rules.physics import support_region
from ..utils import Deadline
from ..utils import rng as make_rng
from .feasibility import infeasibility_reason
from .keep_out import keep_out, keep_out_for, swept_by_goal
from .poses import Ancestor, PoseParams, SurfaceProblem
from .problem import SynthesisProblem
from .structure import (
    GAParams,
    Genome,
    ancestor_sets,
    crossover,
    evaluate,
    holds,
    initial_genome,
    mutation,
    rough_goal,
    slot_key,
    tournament,
)


@dataclass
class GoalResult:
    """Outcome of goal synthesis: ``status``, the ``goal_scene`` when solved, a ``reason`` otherwise."""

    status: Status
    goal_scene: ContactGraph | None = None
    reason: str | None = None
    timings: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED


def place_structure(
    sp: SynthesisProblem,
    genome: Genome,
    rng: np.random.Generator,
    deadline: Deadline,
    params: PoseParams = PoseParams(),
    query: DistanceQuery | None = None,
) -> tuple[ContactGraph | None, str | None, int]:
    """Algorithm 1: find poses for the structure ``genome``, breadth first, layer by layer.

    Children whose placement is unchanged keep their pose relative to their
    parent unless they are in the way, in which case they are moved as little
    as the optimiser needs. Returns ``(goal_scene, None, iterations)``, or
    ``(None, reason, iterations)``.
    """
    g0 = sp.g0
    query = query or DistanceQuery()
    gg = g0.copy()
    faces = {o: g0.nodes[o].resting_faces[f] for o, (_, _, f) in genome.items()}
    initial = initial_genome(sp)
    children = genome.children()
    placed = [o for o in g0.nodes if not g0.nodes[o].movable]
    placed_movable: list[str] = []
    layer = [o for o in genome if genome[o][0] not in genome]
    iterations = 0
    loads = _Loads(gg, genome, ancestor_sets(sp, genome))
    zones = keep_out(g0, swept_by_goal(g0, sp.goal)) if any(n.joint is not None for n in g0.nodes.values()) else {}
    while layer:
        groups: dict[tuple[str, str], list[str]] = {}
        for o in layer:
            groups.setdefault(genome[o][:2], []).append(o)
        for (p, s), kids in sorted(groups.items()):
            unchanged = [k for k in kids if genome[k] == initial[k]]
            T_keep = {}
            for k in unchanged:
                base = np.eye(4) if p == ROOT else gg.pose[p] @ tf.inverse(g0.pose[p])
                T_keep[k] = base @ g0.pose[k]
                gg.pose[k] = T_keep[k]
            Finv = tf.inverse(gg.surface_frame(p, s))
            keep = {k: np.array(tf.planar_of(Finv @ T_keep[k] @ tf.inverse(faces[k].rest))) for k in unchanged}
            chain = [a for a in [p, *genome.ancestors(p)] if a in genome] if p in genome else []
            attempts = [([k for k in kids if k not in keep], unchanged), (list(kids), [])]
            if not unchanged:
                attempts = attempts[1:]
            solution = None
            for free, fixed in attempts:
                for k in fixed:
                    loads.moment.pop(k, None)  # kept children sit at their kept pose now
                ancestors = loads.ancestors(chain, [*placed_movable, *fixed])
                prob = SurfaceProblem(
                    gg, p, s, free, fixed, placed, faces, params, query, ancestors, keep_out_for(gg, p, zones)
                )
                if not free:
                    solution = {}
                    if any(prob.ancestor_violations({})):
                        solution = None
                else:
                    solution, n = prob.solve(rng, keep, deadline)
                    iterations += n
                if solution is not None and fixed:
                    # kept children must not be in the way of what was placed around them
                    check = SurfaceProblem(gg, p, s, fixed, [], placed, faces, params, query)
                    if any(sd < 0 for k in fixed for sd, _ in check.pair_distances(k, T_keep[k], solution)):
                        solution = None
                if solution is not None:
                    for k in fixed:
                        solution[k] = T_keep[k]
                    break
            if solution is None:
                where, what = slot_key(genome, p, s, kids)
                sp.nogoods.setdefault(where, []).append(what)
                return None, f"no collision-free, stable poses for {', '.join(sorted(kids))} on {p}:{s}", iterations
            for k in kids:
                gg.move_subtree(k, p, s, solution[k])
                loads.moment.pop(k, None)
            placed.extend(kids)
            placed_movable.extend(kids)
        layer = [c for o in layer for c in children.get(o, [])]
    bad = check_scene(gg)
    if bad:
        return None, str(bad[0]), iterations
    return gg, None, iterations


class _Loads:
    """Support polygons and placed mass of movable ancestors, cached: placed objects never move again."""

    def __init__(self, gg: ContactGraph, genome: Genome, anc: dict):
        self.gg, self.genome, self.anc = gg, genome, anc
        self.support: dict[str, tuple] = {}
        self.moment: dict[str, tuple[float, np.ndarray]] = {}

    def _own(self, x: str) -> tuple[float, np.ndarray]:
        if x not in self.moment:
            m = self.gg.nodes[x].mass
            c = tf.apply(self.gg.pose[x], np.asarray(self.gg.nodes[x].com, float)[None])[0]
            self.moment[x] = (m, m * c)
        return self.moment[x]

    def ancestors(self, chain: list[str], placed: list[str]) -> list[Ancestor]:
        out = []
        for a in chain:
            if a not in self.support:
                self.support[a] = support_region(self.gg, a)
            why, Finv, support = self.support[a]
            if why or support is None:
                continue
            members = [a, *[x for x in placed if x != a and a in self.anc[x]]]
            loads = [self._own(x) for x in members]
            out.append(Ancestor(a, Finv, support, float(sum(m for m, _ in loads)), sum(mc for _, mc in loads)))
        return out


def synthesize_goal(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | None = 30.0,
    ga: GAParams = GAParams(),
    poses: PoseParams = PoseParams(),
    progress: Callable[[int, float], None] | None = None,
) -> GoalResult:
    """Find a complete, physically valid goal configuration for the rough ``goal``.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene ``cg_0^+`` (valid).
    goal : Goal
        The rough goal: relations and container statuses.
    seed : int
        Every random choice flows from it; the same seed gives the same goal.
    time_limit : float or None
        Wall-clock budget in seconds.
    progress : callable, optional
        Called as ``progress(generation, best_cost)`` once per generation.

    Returns
    -------
    GoalResult
        ``solved`` with ``goal_scene``; ``infeasible`` with a reason; or ``timeout``.
    """
    t0 = time.perf_counter()
    deadline = Deadline(time_limit)
    rng = make_rng(seed)
    sp = SynthesisProblem.build(scene, goal)
    timings = {"structure": 0.0, "poses": 0.0}
    stats = {"generations": 0, "evaluations": 0, "pose_attempts": 0, "pose_iterations": 0}
    reason = infeasibility_reason(sp)
    if reason:
        timings["structure"] = time.perf_counter() - t0
        return GoalResult(Status.INFEASIBLE, reason=reason, timings=timings, stats=stats)
    query = DistanceQuery()
    tried: dict[tuple, str | None] = {}
    cache: dict[tuple, object] = {}
    last_reason = "no supporting structure satisfies the goal relations"

    def attempt(genome: Genome) -> ContactGraph | None:
        nonlocal last_reason
        t = time.perf_counter()
        gg, why, n = place_structure(sp, genome, rng, deadline, poses, query)
        timings["poses"] += time.perf_counter() - t
        stats["pose_attempts"] += 1
        stats["pose_iterations"] += n
        tried[genome.key()] = why
        if why:
            last_reason = why
            cache.clear()  # a new nogood changes the scores of similar structures
        return gg

    try:
        t_struct = time.perf_counter()
        pop = [rough_goal(sp, make_rng(rng.integers(2**63)), deadline) if ga.rough else initial_genome(sp)]
        while len(pop) < ga.population:
            child = pop[0]
            child = crossover(sp, child, rng) if rng.random() < 0.5 else mutation(sp, child, rng)
            pop.append(child)
        candidates: dict[tuple, tuple[float, Genome]] = {}
        # no structure can cost less than moving each object whose relation is unmet at the start
        start = initial_genome(sp)
        anc0 = ancestor_sets(sp, start)
        lower_bound = ga.w_move * len({r.object for r in goal.relations if not holds(sp, start, r, anc0)})
        first_valid: int | None = None
        limit = ga.generations if ga.generations is not None else (None if time_limit is not None else 400)
        best_seen, stale = np.inf, 0
        gen = -1
        while limit is None or gen + 1 < limit:
            gen += 1
            deadline.check()
            stats["generations"] = gen + 1
            scores = []
            for gnm in pop:
                k = gnm.key()
                sc = cache.get(k)
                if sc is None:
                    sc = evaluate(sp, gnm, ga)
                    stats["evaluations"] += 1
                    cache[k] = sc
                if k in tried:
                    sc = type(sc)(sc.cost + ga.w_infeasible, sc.unmet, sc.infeasible + 1, sc.occupation, sc.moved)
                scores.append(sc)
            order = np.argsort([s.cost for s in scores], kind="stable")
            if progress:
                progress(gen, float(scores[order[0]].cost))
            for i in order:
                if scores[i].valid and pop[i].key() not in tried:
                    candidates.setdefault(pop[i].key(), (scores[i].cost, pop[i]))
            if first_valid is None and candidates:
                first_valid = gen
            best_cost = min((c for c, _ in candidates.values()), default=np.inf)
            if candidates and (
                gen - first_valid >= ga.patience
                or (limit is not None and gen == limit - 1)
                or best_cost <= lower_bound + 1e-9
            ):
                # try the fittest valid structure found so far; on failure search on
                cost, best = min(candidates.values(), key=lambda cg: cg[0])
                del candidates[best.key()]
                timings["structure"] += time.perf_counter() - t_struct
                gg = attempt(best)
                t_struct = time.perf_counter()
                if gg is not None:
                    return GoalResult(Status.SOLVED, goal_scene=gg, timings=timings, stats=stats)
                first_valid = gen if candidates else None
            if scores[order[0]].cost < best_seen - 1e-9:
                best_seen, stale = scores[order[0]].cost, 0
            else:
                stale += 1
            if stale >= ga.restart_after:
                # stagnation: keep the elites, refill with fresh variations of the rough goal
                seed_genome = (
                    rough_goal(sp, make_rng(rng.integers(2**63)), deadline) if ga.rough else initial_genome(sp)
                )
                pop = [pop[i] for i in order[: ga.elites]] + [
                    mutation(sp, crossover(sp, seed_genome, rng), rng) for _ in range(ga.population - ga.elites)
                ]
                best_seen, stale = np.inf, 0
                stats["restarts"] = stats.get("restarts", 0) + 1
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
        timings["structure"] += time.perf_counter() - t_struct
        return GoalResult(
            Status.TIMEOUT,
            reason=f"search budget of {limit} generations spent without a valid "
            f"configuration (last problem: {last_reason})",
            timings=timings,
            stats=stats,
        )
    except PlanningTimeout:
        timings["structure"] = max(0.0, time.perf_counter() - t0 - timings["poses"])
        return GoalResult(
            Status.TIMEOUT,
            reason=f"time limit of {time_limit:g} s reached during goal synthesis (last problem: {last_reason})",
            timings=timings,
            stats=stats,
        )
