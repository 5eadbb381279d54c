"""Goal configuration synthesis (paper section III): structure by GA, then poses by Alg. 1.

The driver: :class:`.structure.StructureSearch` proposes valid structures,
fittest first (III-A); :func:`.poses.synthesize_poses` tries each (III-B);
what fails goes into :class:`.nogoods.Nogoods`, which the search reads.

:func:`synthesize_goal` turns a rough goal into a complete, physically valid
goal scene: who supports whom, on which surface and resting face, and every
pose. It is anytime and bounded by ``time_limit``; simple infeasibility is
proven before any search (:mod:`.feasibility`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

from ..constraints import Constraints
from ..errors import PlanningTimeout, Status
from ..geometry.collision import DistanceQuery
from ..graph import ContactGraph
from ..problem import Goal
from ..tolerances import TOL
from ..utils import Deadline
from ..utils import rng as make_rng
from .feasibility import infeasibility_reason
from .nogoods import Nogoods
from .poses import PoseParams, synthesize_poses
from .problem import SynthesisProblem
from .structure import GAParams, StructureSearch

DEFAULT_MARGIN = 0.005
"""Metres: the planner's stability margin when none is given (see :func:`synthesize_goal`).

Measured in PyBullet on the pybullet_data meshes (BENCHMARKS.md): hull faces
whose flat contact keeps the centre of mass 5 mm deep stood in every run, the
ones under 2 mm tipped (a teddy by 44 degrees).
"""


@dataclass
class GoalResult:
    """Outcome of goal synthesis: ``status``, the ``goal_scene`` when solved, a ``reason`` otherwise.

    ``structure`` is the solved configuration's supporting structure, the
    ``(child, parent, surface)`` of every object the search moves: what an
    :class:`cgplus.constraints.ExcludedStructure` names to rule it out.
    """

    status: Status
    goal_scene: ContactGraph | None = None
    reason: str | None = None
    timings: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    structure: frozenset = frozenset()

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED


def synthesize_goal(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | Deadline | None = 30.0,
    ga: GAParams = GAParams(),
    poses: PoseParams = PoseParams(),
    progress: Callable[[int, float], None] | None = None,
    on_poses: Callable[[int], None] | None = None,
    margin: float = DEFAULT_MARGIN,
    constraints: Constraints | None = None,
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
    on_poses : callable, optional
        Called as ``on_poses(attempt)`` before each pose synthesis (III-B), from 1.
    margin : float
        The planner's stability margin (m): an object that is moved
        is put down only on a face whose real contact keeps its centre of mass
        at least this deep and touches at least 1 cm2, and every loaded
        subtree's centre of mass stays this far inside its support. ``cgplus
        check`` judges R4 as specified either way; the margin is for plans that
        also stand in simulation.
    constraints : cgplus.constraints.Constraints, optional
        What the levels below learnt: no structure that holds every edge of
        an :class:`~cgplus.constraints.ExcludedStructure`, and no pose of an
        object inside one of its :class:`~cgplus.constraints.ExcludedRegion`.

    Returns
    -------
    GoalResult
        ``solved`` with ``goal_scene``; ``infeasible`` with a proof; ``timeout``; or ``gave-up`` (generation budget spent).
    """
    stream = goal_stream(scene, goal, seed=seed, time_limit=time_limit, ga=ga, poses=poses,
                         progress=progress, on_poses=on_poses, margin=margin, constraints=constraints)  # fmt: skip
    try:
        return next(stream)
    finally:
        stream.close()


def structure_edges(genome: dict) -> frozenset:
    """The ``(child, parent, surface)`` edges of a structure (:class:`.structure.Genome`)."""
    return frozenset((o, p, s) for o, (p, s, _f) in genome.items())


def goal_stream(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | Deadline | None = 30.0,
    ga: GAParams = GAParams(),
    poses: PoseParams = PoseParams(),
    progress: Callable[[int, float], None] | None = None,
    on_poses: Callable[[int], None] | None = None,
    margin: float = DEFAULT_MARGIN,
    constraints: Constraints | None = None,
) -> Iterator[GoalResult]:
    """Goal configurations one after another, fittest structure first; the last result is not solved.

    The arguments are those of :func:`synthesize_goal`. Each solved result is
    a different structure; between two, whatever the consumer added to
    ``constraints`` (an :class:`~cgplus.constraints.ExcludedStructure` for the
    configuration the task planner could not order, a region the arm cannot
    reach) is read before the search goes on, so that the next configuration
    honours it (paper III-A's stream of valid structures, the levels
    talking). Sending ``True`` instead (``stream.send(True)``) asks once per
    structure for its cautious poses, clear of the whole swing of every door
    the plan may open or close, when the scene has doors or drawers (it
    goes on to the next structure otherwise, or when they do not fit).
    The stream ends with one result that is not solved:
    ``infeasible`` (a proof, before any search), ``timeout`` or ``gave-up``.
    Timings and stats of each result are the totals so far.
    """
    t0 = time.perf_counter()
    deadline = Deadline.of(time_limit)  # the caller's running deadline passes through
    rng = make_rng(seed)
    timings = {"structure": 0.0, "poses": 0.0}
    stats = {
        "generations": 0,
        "evaluations": 0,
        "pose_attempts": 0,
        "pose_iterations": 0,
        "pose_samples": 0,
        "pose_polygons": 0,
        "collision_queries": 0,
    }
    if not (isinstance(margin, int | float) and 0.0 <= margin <= 0.1):
        raise ValueError(f"margin must be a number of metres in [0, 0.1], got {margin!r}")
    if constraints is not None and not isinstance(constraints, Constraints):
        raise TypeError(
            f"constraints must be a cgplus.constraints.Constraints or None, not {type(constraints).__name__}"
        )
    constraints = Constraints() if constraints is None else constraints
    try:
        sp = SynthesisProblem.build(scene, goal, deadline, margin=float(margin))
        if margin > 0:
            poses = replace(poses, com_margin=max(poses.com_margin, margin + TOL.footprint_buffer))
    except PlanningTimeout:
        timings["structure"] = time.perf_counter() - t0
        why = f"time limit of {time_limit:g} s reached while preparing goal synthesis (resting faces, surfaces)"
        yield GoalResult(Status.TIMEOUT, reason=why, timings=timings, stats=stats)
        return

    def result(status: Status, **kw) -> GoalResult:
        timings["structure"] = max(0.0, time.perf_counter() - t0 - timings["poses"])
        stats.update(generations=search.generations, evaluations=search.evaluations)
        if search.restarts:
            stats["restarts"] = search.restarts
        if excluded:
            stats["excluded_structures"] = excluded
        return GoalResult(status, timings=dict(timings), stats=dict(stats), **kw)

    nogoods = Nogoods()
    search = StructureSearch(sp, ga, nogoods, rng, deadline, unlimited=deadline.seconds is not None, progress=progress)
    reason = infeasibility_reason(sp)
    excluded = 0
    if reason:
        yield result(Status.INFEASIBLE, reason=reason)
        return
    query = DistanceQuery()
    seen = 0  # constraints.structures already handed to the nogoods
    swings = any(n.joint is not None for n in scene.nodes.values())

    def learn() -> None:
        """Hand the structures excluded since the last call to the nogoods (the search reads them)."""
        nonlocal seen, excluded, last_reason
        for ex in constraints.structures[seen:]:
            nogoods.exclude(ex.edges)
            excluded += 1
            last_reason = ex.reason or last_reason
        seen = len(constraints.structures)

    def tried() -> str:
        return (
            f"{search.generations} generations, {search.evaluations} structures scored, "
            f"{stats['pose_attempts']} tried for poses, {len(nogoods)} surfaces found too small"
            + (f", {excluded} configurations the task planner could not order" if excluded else "")
        )

    last_reason = "no supporting structure satisfies the goal relations"
    learn()
    try:
        for genome in search:  # valid structures, fittest first (III-A)
            cautious = False
            while True:
                t = time.perf_counter()
                if on_poses is not None:
                    on_poses(stats["pose_attempts"] + 1)
                regions = {r.object: constraints.regions_of(r.object) for r in constraints.regions}
                out = synthesize_poses(  # Algorithm 1 (III-B)
                    sp, genome, rng, deadline, poses, query, regions=regions, whole_swings=cautious
                )
                timings["poses"] += time.perf_counter() - t
                stats["pose_attempts"] += 1
                stats["pose_iterations"] += out.iterations
                stats["pose_samples"] += out.samples
                stats["pose_polygons"] += out.polygons
                stats["collision_queries"] = query.calls
                if out.scene is not None:
                    again = yield result(Status.SOLVED, goal_scene=out.scene, structure=structure_edges(genome))
                    if again and not cautious and swings:
                        cautious = True  # the same structure, its poses clear of every swing (send(True))
                        continue
                    learn()  # the consumer may have learnt that this configuration, or others, cannot be ordered
                    break
                last_reason = out.reason
                if out.failed and not cautious:
                    nogoods.add(genome, *out.failed)
                break
    except PlanningTimeout:
        yield result(
            Status.TIMEOUT,
            reason=f"time limit of {time_limit:g} s reached during goal synthesis, no proof of infeasibility "
            f"({tried()}; last problem: {last_reason})",
        )
        return
    yield result(
        Status.GAVE_UP,  # its own budget, not the caller's time limit: no proof
        reason=f"search budget of {search.limit} generations spent without a valid configuration, no proof of "
        f"infeasibility ({tried()}; last problem: {last_reason})",
    )
