"""The whole method: goal synthesis (section III), then task planning (section IV), in a loop.

:func:`plan` is the Python API behind ``cgplus plan``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from ._args import callable_arg, goal_arg, scene_arg, seed_arg, time_limit_arg
from .constraints import Constraints, ExcludedStructure
from .errors import InputError, PlanningTimeout, Status
from .goal import DEFAULT_MARGIN
from .goal.synthesize import goal_stream
from .graph import ContactGraph
from .problem import Goal, Plan
from .rules import check_scene
from .utils import Deadline


def plan(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | Deadline | None = 60.0,
    progress: Callable[[str, int, float], None] | None = None,
    ga=None,
    margin: float | None = None,
    snap: float | None = None,
    constraints: Constraints | None = None,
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
    margin : float, optional
        The planner's stability margin in metres (default
        ``cgplus.goal.DEFAULT_MARGIN``): moved objects are put down on faces
        that keep their centre of mass this deep inside the real contact, so
        that plans also stand in simulation. ``cgplus check`` judges R4 as
        specified either way.
    snap : float, optional
        Snap a perception-grade scene first (metres, :func:`cgplus.graph.snap.snap_scene`):
        the plan then starts from the snapped scene, which ``snap_scene(scene, snap).scene``
        gives again (snapping is deterministic); ``stats["snap"]`` lists the corrections.
    constraints : cgplus.constraints.Constraints, optional
        What a lower level learnt (the arm's executor): structures
        to avoid (``ExcludedStructure``), places no goal or intermediate pose
        may take (``ExcludedRegion``), orderings (``MoveFirst``: a blocker
        moved before an object). The pipeline adds to it an
        ``ExcludedStructure`` for every goal configuration the task planner
        could not order, and goal synthesis yields the next one (the loop
        between the levels), until a plan, a proof or the time limit.

    Raises
    ------
    TypeError, ValueError
        An argument of the wrong type or out of range (``time_limit=-1``), named.
    InputError
        A scene or goal file that breaks formats.md, or an invalid initial scene.

    Returns
    -------
    Plan
        Status ``solved`` (actions pass ``cgplus check``); ``infeasible`` with
        the proof in its reason (never because one configuration failed);
        ``timeout``; ``gave-up`` (the search's own budget spent, no proof; only
        without a time limit) or ``error`` (a bug). Timings of the phases
        ``structure``, ``poses``, ``planning`` and ``total`` in seconds;
        ``stats["goal_configurations"]`` counts the configurations tried when
        more than one was.
    """
    from .goal import GAParams
    from .task import plan_task

    scene = scene_arg(scene)
    goal = goal_arg(goal, scene)
    seed = seed_arg(seed)
    # a running Deadline (cgplus plan starts one before loading) or seconds
    deadline = time_limit if isinstance(time_limit, Deadline) else Deadline(time_limit_arg(time_limit))
    time_limit = deadline.seconds
    callable_arg(progress, "progress")
    if ga is not None and not isinstance(ga, GAParams):
        raise TypeError(f"ga must be a cgplus.goal.GAParams or None, not {type(ga).__name__}")
    if constraints is not None and not isinstance(constraints, Constraints):
        raise TypeError(
            f"constraints must be a cgplus.constraints.Constraints or None, not {type(constraints).__name__}"
        )
    t0 = time.perf_counter()
    snapped = None
    if snap is not None:
        from .graph.snap import snap_scene

        snapped = snap_scene(scene, snap)
        scene = snapped.scene
    try:
        deadline.phase = "the check of the initial scene"
        require_valid_scene(scene, snapped, deadline=deadline)
    except PlanningTimeout as exc:
        return Plan(Status.TIMEOUT, reason=str(exc), seed=seed, timings={"total": time.perf_counter() - t0})
    cb = None if progress is None else (lambda gen, cost: progress("structure", gen, cost))
    kw = {} if ga is None else {"ga": ga}
    if margin is not None:
        kw["margin"] = margin
    if progress is not None:
        kw["on_poses"] = lambda attempt: progress("poses", attempt, 0.0)
    deadline.phase = "goal synthesis"  # one clock for the whole pipeline: the phases share what is left
    constraints = Constraints() if constraints is None else constraints
    stream = goal_stream(scene, goal, seed=seed, time_limit=deadline, progress=cb, constraints=constraints, **kw)
    planning = 0.0
    failures: list[str] = []  # why the task planner could not order each configuration, in turn
    errors: list[str] = []
    res = None
    out = None
    cautious: set = set()  # structures whose cautious poses (clear of every swing) were asked for
    swings = any(n.joint is not None for n in scene.nodes.values())
    ask = None  # what to send the stream: None for the next structure, True for this one's cautious poses
    try:
        while True:
            try:
                res = stream.send(ask) if ask is not None else next(stream)
            except StopIteration:
                res = None
                break
            ask = None
            if not res.solved:
                break  # the stream's last word: a proof, its own budget spent, or the time limit
            t1 = time.perf_counter()
            if progress is not None:
                progress("planning", len(failures), 0.0)
            deadline.phase = "task planning"
            out = plan_task(
                scene,
                res.goal_scene,
                goal,
                seed=seed,
                time_limit=deadline,
                margin=DEFAULT_MARGIN if margin is None else float(margin),
                constraints=constraints,
            )
            planning += time.perf_counter() - t1
            deadline.phase = "goal synthesis"
            if out.status in (Status.SOLVED, Status.TIMEOUT):
                break
            # this configuration cannot be ordered (as far as the task planner searched): in a scene with doors,
            # the same structure once more with poses clear of every swing; then goal synthesis rules the
            # structure out and yields the next one (paper III-A's stream)
            why = out.reason or str(out.status)
            (errors if out.status is Status.ERROR else failures).append(why)
            out = None
            if swings and res.structure not in cautious:
                cautious.add(res.structure)  # first the same structure with poses clear of every door's swing
                ask = True
                continue
            constraints.add(ExcludedStructure(res.structure, reason=f"task planning: {why}"))
    except PlanningTimeout as exc:  # the stream raises nothing, but a progress callback may
        return Plan(Status.TIMEOUT, reason=str(exc), seed=seed, timings={"total": time.perf_counter() - t0})
    finally:  # closed here, not by the garbage collector at the interpreter's exit (a noisy "Exception ignored")
        stream.close()
    syn = res.timings if res is not None else {}
    timings = {"structure": syn.get("structure", 0.0), "poses": syn.get("poses", 0.0), "planning": planning}
    stats = dict(res.stats) if res is not None else {}
    if failures or errors:
        stats["goal_configurations"] = len(failures) + len(errors) + (1 if out is not None else 0)
    if out is None:  # no configuration could be ordered
        status = res.status if res is not None else Status.GAVE_UP
        reason = res.reason if res is not None else "goal synthesis ended without an answer"
        if failures or errors:
            tried = f"; the task planner could not order {len(failures) + len(errors)} goal configuration(s), last: "
            reason = f"{reason}{tried}{(failures or errors)[-1]}"
            if errors and not failures and status is Status.GAVE_UP:
                status = Status.ERROR  # every configuration hit a bug: say so, never infeasible
        timings["total"] = time.perf_counter() - t0
        return Plan(status, reason=reason, seed=seed, timings=timings, stats=stats)
    if out.status is Status.TIMEOUT and time_limit is not None:  # the caller's limit, not the planner's remainder
        out.reason = f"time limit of {time_limit:g} s reached during task planning"
        if failures:
            out.reason += f" ({len(failures)} goal configuration(s) before could not be ordered)"
    timings["total"] = time.perf_counter() - t0
    out.timings = timings
    out.seed = seed
    out.stats = {**stats, **(out.stats or {})}
    if errors:
        out.stats["internal_errors"] = errors
    if out.status is Status.SOLVED and out.goal_scene is None:
        out.goal_scene = res.goal_scene
    if snapped is not None:
        out.stats["snap"] = snapped.lines()
    return out


def plan_and_execute(
    scene: ContactGraph,
    goal: Goal,
    *,
    seed: int = 0,
    time_limit: float | None = 120.0,
    attempts: int = 6,
    progress: Callable[[str, int, float], None] | None = None,
    motion_progress: Callable[[int, int, str], None] | None = None,
):
    """Plan, then execute with the scene's robot; re-plan honouring what each failure taught.

    The initial scene is judged by the rules alone (R4-R6 on its real
    supports; ``InputError`` only when they fail). Planning then runs on
    :func:`cgplus.motion.reach.reachable_scene`: support regions clipped to
    the arm's reach, the footprints of the objects already there kept, so
    goal and swap poses are put where a grasp can reach while every valid
    scene stays valid. An object out of reach is not bad input: its action
    comes back ``unreachable`` with the cause.

    Each failed execution names its typed cause
    (:class:`cgplus.constraints.Failure`); :func:`cgplus.motion.lessons.learn`
    turns it into constraints (a place excluded, an object to move first),
    and the next plan honours all of them (``plan(constraints=...)``). A
    failure no plan can mend (no grasp fits, the object's initial pose out of
    reach) ends the loop at once; one that taught nothing new re-plans with
    the next seed. Place poses may turn about an object's symmetry axis when
    that makes them reachable (the plan is updated and re-checked by R1-R7).

    Returns
    -------
    (Plan, Trajectory or None)
        The first plan whose trajectory is solved; else the last plan with its
        ``unreachable`` / ``timeout`` trajectory, whose reason lists every
        attempt. The trajectory is None when no plan was found.
        ``plan.stats`` has ``motion_attempts`` and ``constraints`` (what was learned).
    """
    import inspect
    from dataclasses import replace

    from .constraints import Constraints
    from .motion.executor import execute
    from .motion.lessons import learn
    from .motion.reach import reachable_scene
    from .rules import check_plan
    from .trajectory import MotionStatus

    scene = scene_arg(scene)
    goal = goal_arg(goal, scene)
    t0 = time.perf_counter()
    require_valid_scene(scene)  # the rules alone judge the scene; reach only guides the planner
    reasons: list[str] = []
    learned: list[str] = []
    result = traj = None
    constraints = Constraints()
    takes_constraints = "constraints" in inspect.signature(plan).parameters
    radii: dict = {}

    def planning_scene() -> ContactGraph:
        if scene.robot is None:
            return scene
        # until the planners take constraints, an excluded place is cut out of the copy's supports
        cut = () if takes_constraints else tuple(constraints.regions)
        return reachable_scene(scene, scene.robot, seed=seed, excluded=cut, cache=radii)

    reachable = planning_scene()
    s = seed
    for _ in range(attempts):
        left = None if time_limit is None else time_limit - (time.perf_counter() - t0)
        if left is not None and left <= 0:
            break
        kw = {"constraints": constraints} if takes_constraints and constraints else {}
        answer = plan(reachable, goal, seed=s, time_limit=left, progress=progress, **kw)
        if not answer.solved:
            if traj is None:
                return _real_goal_scene(answer, scene), None
            reasons.append(f"no plan honours what was learned ({answer.status.value}: {answer.reason})")
            break
        result = _real_goal_scene(answer, scene)
        left = None if time_limit is None else max(1.0, time_limit - (time.perf_counter() - t0))
        traj = execute(scene, result, seed=s, time_limit=left, progress=motion_progress, symmetric_places=True)
        if traj.place_poses:
            turned = list(result.actions)
            for j, T in traj.place_poses.items():
                turned[j] = replace(turned[j], pose=T)
            candidate = replace(result, actions=turned)
            if result.goal_scene is not None:
                gs = result.goal_scene.copy()
                for j, T in traj.place_poses.items():
                    o = turned[j].object
                    if all(a.object != o or a.type != "place" for a in turned[j + 1 :]):
                        gs.pose[o] = T
                candidate.goal_scene = gs
            if check_plan(scene, candidate, goal):
                traj.status = MotionStatus.UNREACHABLE
                traj.reason = "a place pose turned about the object's symmetry axis broke the plan's rules"
            else:
                result = candidate
        if traj.solved or traj.status is MotionStatus.TIMEOUT:
            break
        reasons.append(f"seed {s}: {traj.reason}")
        lessons = [learn(constraints, f, scene) for f in traj.causes]
        if any(x.final for x in lessons):
            break
        new = [c for x in lessons for c in x.learned]
        learned += [_describe(c) for c in new]
        if new and not takes_constraints and constraints.regions:
            reachable = planning_scene()
        if not new or not takes_constraints:
            s += 1  # nothing new to honour (or no planner to honour it yet): another seed, another plan
    if traj is not None and not traj.solved and len(reasons) > 1:
        traj.reason = f"{traj.reason} (re-planned {len(reasons) - 1} times: " + "; ".join(reasons[:-1]) + ")"
    if result is not None:
        result.stats = {
            **(result.stats or {}),
            "motion_attempts": len(reasons) + (1 if traj and traj.solved else 0),
            "constraints": learned,
        }
    return result, traj


def _real_goal_scene(answer: Plan, scene: ContactGraph) -> Plan:
    """``answer`` planned on the reachable copy, its goal scene given the real scene's objects and surfaces."""
    if answer.goal_scene is not None:
        gs = answer.goal_scene.copy()
        gs.nodes = scene.nodes
        answer.goal_scene = gs
    return answer


def _describe(c) -> str:
    from .constraints import ExcludedRegion, MoveFirst

    if isinstance(c, MoveFirst):
        return f"move {c.blocker} before {c.object} ({c.reason})"
    if isinstance(c, ExcludedRegion):
        x, y, z = c.center
        return f"no pose of {c.object} within {c.radius * 1000:.0f} mm of ({x:.3f}, {y:.3f}, {z:.3f}) ({c.reason})"
    return str(c)


def require_valid_scene(scene: ContactGraph, snapped=None, deadline=None) -> None:
    """``InputError`` listing every violation of R4-R6 in the initial scene (and why snapping left them)."""
    bad = check_scene(scene, deadline=deadline)
    if not bad:
        return
    from .graph import ROOT
    from .graph.snap import unassigned_report

    items = [f"{v.rule}: {', '.join(v.objects)}: {v.message}" for v in bad]
    if snapped is not None:
        items += [str(u) for u in snapped.unassigned] + snapped.unresolved
    else:  # an object put on the ground because it rests on nothing: name what is nearest
        far = [v.objects[0] for v in bad if v.rule == "R4" and scene.parent.get(v.objects[0]) == ROOT]
        items += [str(u) for u in unassigned_report(scene, far) if u.parent != ROOT]
    hint = "" if snapped is not None else " (poses from perception? snap them: --snap TOL, snap= in the API)"
    raise InputError(
        f"the initial scene is invalid, {len(bad)} violation(s): " + "; ".join(items) + hint, path="$.objects"
    )
