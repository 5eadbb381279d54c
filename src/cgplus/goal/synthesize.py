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
from collections.abc import Callable
from dataclasses import dataclass, field, replace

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
    """Outcome of goal synthesis: ``status``, the ``goal_scene`` when solved, a ``reason`` otherwise."""

    status: Status
    goal_scene: ContactGraph | None = None
    reason: str | None = None
    timings: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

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
        The planner's stability margin (m, issue 12): an object that is moved
        is put down only on a face whose real contact keeps its centre of mass
        at least this deep and touches at least 1 cm2, and every loaded
        subtree's centre of mass stays this far inside its support. ``cgplus
        check`` judges R4 as specified either way; the margin is for plans that
        also stand in simulation.

    Returns
    -------
    GoalResult
        ``solved`` with ``goal_scene``; ``infeasible`` with a proof; ``timeout``; or ``gave-up`` (generation budget spent).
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
    try:
        sp = SynthesisProblem.build(scene, goal, deadline, margin=float(margin))
        if margin > 0:
            poses = replace(poses, com_margin=max(poses.com_margin, margin + TOL.footprint_buffer))
    except PlanningTimeout:
        timings["structure"] = time.perf_counter() - t0
        why = f"time limit of {time_limit:g} s reached while preparing goal synthesis (resting faces, surfaces)"
        return GoalResult(Status.TIMEOUT, reason=why, timings=timings, stats=stats)

    def result(status: Status, **kw) -> GoalResult:
        timings["structure"] = max(0.0, time.perf_counter() - t0 - timings["poses"])
        stats.update(generations=search.generations, evaluations=search.evaluations)
        if search.restarts:
            stats["restarts"] = search.restarts
        return GoalResult(status, timings=timings, stats=stats, **kw)

    nogoods = Nogoods()
    search = StructureSearch(sp, ga, nogoods, rng, deadline, unlimited=deadline.seconds is not None, progress=progress)
    reason = infeasibility_reason(sp)
    if reason:
        return result(Status.INFEASIBLE, reason=reason)
    query = DistanceQuery()

    def tried() -> str:
        return (
            f"{search.generations} generations, {search.evaluations} structures scored, "
            f"{stats['pose_attempts']} tried for poses, {len(nogoods)} surfaces found too small"
        )

    last_reason = "no supporting structure satisfies the goal relations"
    try:
        for genome in search:  # valid structures, fittest first (III-A)
            t = time.perf_counter()
            if on_poses is not None:
                on_poses(stats["pose_attempts"] + 1)
            out = synthesize_poses(sp, genome, rng, deadline, poses, query)  # Algorithm 1 (III-B)
            timings["poses"] += time.perf_counter() - t
            stats["pose_attempts"] += 1
            stats["pose_iterations"] += out.iterations
            stats["pose_samples"] += out.samples
            stats["pose_polygons"] += out.polygons
            stats["collision_queries"] = query.calls
            if out.scene is not None:
                return result(Status.SOLVED, goal_scene=out.scene)
            last_reason = out.reason
            if out.failed:
                nogoods.add(genome, *out.failed)
    except PlanningTimeout:
        return result(
            Status.TIMEOUT,
            reason=f"time limit of {time_limit:g} s reached during goal synthesis, no proof of infeasibility "
            f"({tried()}; last problem: {last_reason})",
        )
    return result(
        Status.GAVE_UP,  # its own budget, not the caller's time limit: written as timeout, but no proof
        reason=f"search budget of {search.limit} generations spent without a valid configuration, no proof of "
        f"infeasibility ({tried()}; last problem: {last_reason})",
    )
