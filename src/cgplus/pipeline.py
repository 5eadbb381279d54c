"""The whole method: goal synthesis (section III), then task planning (section IV).

:func:`plan` is the Python API behind ``cgplus plan``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from .errors import InputError, Status
from .goal import synthesize_goal
from .graph import ContactGraph
from .problem import Goal, Plan
from .rules import check_scene


def plan(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | None = 60.0,
    progress: Callable[[str, int, float], None] | None = None,
    ga=None,
    margin: float | None = None,
) -> Plan:
    """Plan the rearrangement of ``scene`` that reaches the rough ``goal``.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene; it must itself be valid (R4-R6), else ``InputError``.
    goal : Goal
        Relations and final statuses (cgplus-goal/1).
    seed : int
        The one source of randomness: the same seed gives the same plan.
    time_limit : float or None
        Seconds for the whole pipeline; on expiry the plan has status ``timeout``.
    progress : callable, optional
        ``progress(phase, step, value)`` for a progress display.
    ga : cgplus.goal.GAParams, optional
        Parameters of the genetic algorithm.
    margin : float, optional
        The planner's stability margin in metres (default
        ``cgplus.goal.DEFAULT_MARGIN``): moved objects are put down on faces
        that keep their centre of mass this deep inside the real contact, so
        that plans also stand in simulation. ``cgplus check`` judges R4 as
        specified either way.

    Returns
    -------
    Plan
        Status ``solved`` (actions pass ``cgplus check``), ``infeasible`` with a
        reason, or ``timeout``; timings of the phases ``structure``, ``poses``,
        ``planning`` and ``total`` in seconds.
    """
    from .task import plan_task

    t0 = time.perf_counter()
    bad = check_scene(scene)
    if bad:
        v = bad[0]
        raise InputError(
            f"the initial scene is invalid: {v.rule}: {', '.join(v.objects)}: {v.message}", path="$.objects"
        )
    cb = None if progress is None else (lambda gen, cost: progress("structure", gen, cost))
    kw = {} if ga is None else {"ga": ga}
    if margin is not None:
        kw["margin"] = margin
    res = synthesize_goal(scene, goal, seed=seed, time_limit=time_limit, progress=cb, **kw)
    timings = {"structure": res.timings.get("structure", 0.0), "poses": res.timings.get("poses", 0.0), "planning": 0.0}
    if not res.solved:
        timings["total"] = time.perf_counter() - t0
        return Plan(res.status, reason=res.reason, seed=seed, timings=timings, stats=dict(res.stats))
    remaining = None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - t0))
    t1 = time.perf_counter()
    out = plan_task(scene, res.goal_scene, goal, seed=seed, time_limit=remaining)
    if out.status is Status.TIMEOUT and time_limit is not None:  # the caller's limit, not the planner's remainder
        out.reason = f"time limit of {time_limit:g} s reached during task planning"
    timings["planning"] = time.perf_counter() - t1
    timings["total"] = time.perf_counter() - t0
    out.timings = timings
    out.seed = seed
    out.stats = {**res.stats, **(out.stats or {})}
    if out.status is Status.SOLVED and out.goal_scene is None:
        out.goal_scene = res.goal_scene
    return out
