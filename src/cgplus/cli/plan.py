"""``cgplus plan SCENE GOAL -o PLAN``: synthesise the goal configuration and the task plan (``--execute``: and run it)."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from ..errors import InputError, Status
from . import options
from .inputs import load_snapped
from .output import (
    DOCUMENT_SUFFIXES,
    ActionProgress,
    PlanProgress,
    check_output,
    check_suffix,
    err,
    out,
    print_plan,
    print_trajectory,
    shows_progress,
)
from .process import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_NO,
    EXIT_OK,
    Alarm,
    TimeUp,
    fast_exit,
    is_the_program,
    keep_unfreed,
)

FAST_EXIT = True
"""Run as the program, the command ends without tearing the heap down (its files are written and synced)."""


def add_parser(command) -> None:
    s = command(
        "plan",
        "synthesise the goal configuration and the task plan",
        "0 solved, 1 infeasible, timeout or gave up (PLAN still written, with its reason), 2 bad input, 3 internal error",
    )
    s.add_argument("scene", help="scene file (cgplus-scene/1, JSON or YAML)")
    s.add_argument("goal", help="goal file (cgplus-goal/1)")
    s.add_argument("-o", "--output", required=True, metavar="PLAN", help="plan file to write (.json, .yaml or .yml)")
    s.add_argument("--seed", type=options.seed, default=0, help=options.SEED_HELP)
    s.add_argument(
        "--time-limit",
        type=options.seconds,
        default=60.0,
        metavar="S",
        help="seconds for the whole search; inf: no limit",
    )
    s.add_argument(
        "--margin",
        type=options.margin,
        default=None,
        metavar="M",
        help=f"stability margin in metres for the placements the planner chooses (default: {options.HELP_MARGIN:g}, 5 mm)",
    )
    s.add_argument(
        "--execute", metavar="TRAJ", help="also execute the plan with the scene's robot and write its trajectory"
    )
    options.add_snap_options(s, snapped=True)
    s.set_defaults(func=run)


class _Execute(Exception):
    """``plan --execute``: leave the loading block (and its alarm) to plan and execute."""


def run(args) -> int:
    from ..errors import PlanningTimeout
    from ..io import load_goal, save_plan
    from ..pipeline import plan
    from ..problem import Plan
    from ..utils import Deadline

    check_output(args.output, args.scene, args.goal)
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a plan")
    if args.execute:
        check_output(args.execute, args.scene, args.goal, args.output)
        check_suffix(args.execute, DOCUMENT_SUFFIXES, "a trajectory")
    snapped_out = snapped_path(args)
    time_limit = options.time_limit(args)
    deadline = Deadline(time_limit, start=getattr(args, "started", None))  # imports and loading count

    def timeout_plan_now() -> Plan:
        return timeout_plan(deadline, args.seed, f" during {deadline.phase}" if deadline.phase else "")

    def answer_now() -> None:
        # run as the program, the alarm answers at once: unwinding what loading had built (the parser's
        # half-made objects of a 40,000-object scene) would take a good part of the second of slack
        result = timeout_plan_now()
        save_plan(result, args.output)
        print_plan(result)
        out(f"plan written to {args.output}")
        fast_exit(plan_exit(result.status))

    try:
        try:
            with Alarm(deadline, on_ring=answer_now if is_the_program() else None):
                deadline.phase = "loading"
                scene, snapped = load_snapped(args.scene, args.snap, deadline)
                if snapped is not None:
                    save_snapped(scene, snapped, snapped_out, args.scene)
                goal = load_goal(args.goal, scene)
                if args.execute:  # planning and execution keep their own clocks
                    raise _Execute()
                with PlanProgress(enabled=shows_progress(args)) as prog:
                    try:
                        result = plan(
                            scene, goal, seed=args.seed, time_limit=deadline, progress=prog.update, margin=args.margin
                        )
                    except InputError as exc:  # the initial scene breaks R4-R6: name its file
                        raise exc.with_file(args.scene) from None
                if snapped is not None:
                    result.stats["snap"] = snapped.lines()
        except (PlanningTimeout, TimeUp) as exc:
            keep_unfreed(exc)
            result = timeout_plan_now()
        result = save_in_time(result, args.output, deadline)
    except _Execute:
        return plan_execute(args, scene, goal, time_limit)
    except KeyboardInterrupt:
        err(f"cgplus: interrupted; {args.output} was not written")
        return EXIT_INTERRUPTED
    print_plan(result)
    out(f"plan written to {args.output}")
    return plan_exit(result.status)


SAVE_GRACE_S = 0.6
"""Writing the plan may run this long past the deadline (a 10,000-object goal scene takes seconds to write)."""


def timeout_plan(deadline, seed, when: str):
    """The plan of a spent ``deadline``: status ``timeout``, the reason saying ``when`` it ran out."""
    from ..problem import Plan

    return Plan(
        Status.TIMEOUT,
        reason=f"time limit of {deadline:g} s reached{when}",
        seed=seed,
        timings={"total": time.perf_counter() - deadline.start},
    )


def save_in_time(result, path: str, deadline):
    """Write the plan and return it; one still being written well past the deadline becomes a timeout instead.

    The plan is written atomically, so an interrupted write leaves nothing
    behind and the short timeout document takes its place (the answer
    arrives within the limit plus 1 s, whatever the scene's size).
    """
    from ..io import save_plan

    if result.status is Status.TIMEOUT and result.goal_scene is not None:
        result = replace(result, goal_scene=None)  # the search's last goal scene: not worth the time
    try:
        with Alarm(deadline, grace=SAVE_GRACE_S):
            save_plan(result, path)
        return result
    except TimeUp as exc:
        keep_unfreed(exc)
        late = timeout_plan(deadline, result.seed, f" while writing the {result.status} plan (its goal scene)")
        save_plan(late, path)
        return late


def plan_exit(status: Status) -> int:
    """0 solved, 1 infeasible, timeout or gave up; an internal error is none of these."""
    match status:
        case Status.SOLVED:
            return EXIT_OK
        case Status.INFEASIBLE | Status.TIMEOUT | Status.GAVE_UP:
            return EXIT_NO
        case Status.ERROR:
            return EXIT_INTERNAL
    raise ValueError(f"unknown status {status!r}")


def plan_execute(args, scene, goal, time_limit) -> int:
    """``cgplus plan --execute TRAJ``: plan, execute with the robot, re-plan around unreachable actions."""
    from ..io import save_plan, save_trajectory
    from ..pipeline import plan_and_execute

    if scene.robot is None:
        raise InputError("--execute needs a scene with a robot (docs/motion.md)", path="$.robot", file=args.scene)
    with PlanProgress(enabled=shows_progress(args)) as prog, ActionProgress(enabled=False) as mprog:
        try:
            result, traj = plan_and_execute(
                scene, goal, seed=args.seed, time_limit=time_limit, progress=prog.update, motion_progress=mprog.update
            )
        except InputError as exc:
            raise exc.with_file(args.scene) from None
    if traj is not None:  # the plan file says whether the arm could carry it out, and why not
        result.execution = {"status": traj.status.value, "reason": traj.reason, "trajectory": args.execute}
    save_plan(result, args.output)
    print_plan(result)
    out(f"plan written to {args.output}")
    if traj is None:
        return EXIT_NO
    save_trajectory(traj, args.execute)
    print_trajectory(traj)
    out(f"trajectory written to {args.execute}")
    return EXIT_OK if result.status is Status.SOLVED and traj.solved else EXIT_NO


def snapped_path(args) -> str | None:
    """Where ``plan --snap`` writes the snapped scene (the plan starts from it): ``--snapped`` or PLAN.scene.json."""
    if args.snap is None:
        return None
    path = args.snapped or str(Path(args.output).with_suffix("")) + ".scene.json"
    check_output(path, args.scene, args.goal)
    return path


def save_snapped(scene, report, path: str, source: str) -> None:
    from ..io import save_scene
    from ..pipeline import require_valid_scene

    try:
        require_valid_scene(scene, report)
    except InputError as exc:
        raise exc.with_file(source) from None
    save_scene(scene, path)
    out(f"snapped scene written to {path} (the plan starts from it: check the plan against it)")
