"""The whole method: goal synthesis (section III), then task planning (section IV).

:func:`plan` is the Python API behind ``cgplus plan``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from ._args import callable_arg, goal_arg, scene_arg, seed_arg, time_limit_arg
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
) -> Plan:
    """Plan the rearrangement of ``scene`` that reaches the rough ``goal``.

    Parameters
    ----------
    scene : ContactGraph, path or dict
        The initial scene (a scene file or document is read with
        :func:`cgplus.load_scene`); it must itself be valid (R4-R6), else ``InputError``.
    goal : Goal, path or dict
        Relations and final statuses (cgplus-goal/1).
    seed : int
        The one source of randomness: the same seed gives the same plan.
    time_limit : float or None
        Seconds for the whole pipeline; on expiry the plan has status ``timeout``.
    progress : callable, optional
        ``progress(phase, step, value)`` for a progress display: phase
        ``structure`` (step: generation, value: best fitness cost), ``poses``
        (step: attempt) or ``planning``.
    ga : cgplus.goal.GAParams, optional
        Parameters of the genetic algorithm.

    Raises
    ------
    TypeError, ValueError
        An argument of the wrong type or out of range (``time_limit=-1``), named.
    InputError
        A scene or goal file that breaks formats.md, or an invalid initial scene.

    Returns
    -------
    Plan
        Status ``solved`` (actions pass ``cgplus check``), ``infeasible`` with a
        reason, or ``timeout``; timings of the phases ``structure``, ``poses``,
        ``planning`` and ``total`` in seconds.
    """
    from .goal import GAParams
    from .task import plan_task

    scene = scene_arg(scene)
    goal = goal_arg(goal, scene)
    seed = seed_arg(seed)
    time_limit = time_limit_arg(time_limit)
    callable_arg(progress, "progress")
    if ga is not None and not isinstance(ga, GAParams):
        raise TypeError(f"ga must be a cgplus.goal.GAParams or None, not {type(ga).__name__}")
    t0 = time.perf_counter()
    bad = check_scene(scene)
    if bad:
        v = bad[0]
        raise InputError(
            f"the initial scene is invalid: {v.rule}: {', '.join(v.objects)}: {v.message}", path="$.objects"
        )
    cb = None if progress is None else (lambda gen, cost: progress("structure", gen, cost))
    kw = {} if ga is None else {"ga": ga}
    # the limit is the whole pipeline's: checking the initial scene has used some of it
    left = None if time_limit is None else max(1e-3, time_limit - (time.perf_counter() - t0))
    res = synthesize_goal(scene, goal, seed=seed, time_limit=left, progress=cb, **kw)
    if res.status is Status.TIMEOUT and time_limit is not None and res.reason and "time limit" in res.reason:
        res.reason = res.reason.replace(f"time limit of {left:g} s", f"time limit of {time_limit:g} s")
    timings = {"structure": res.timings.get("structure", 0.0), "poses": res.timings.get("poses", 0.0), "planning": 0.0}
    if not res.solved:
        timings["total"] = time.perf_counter() - t0
        return Plan(res.status, reason=res.reason, seed=seed, timings=timings, stats=dict(res.stats))
    remaining = None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - t0))
    t1 = time.perf_counter()
    if progress is not None:
        progress("planning", 0, 0.0)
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
