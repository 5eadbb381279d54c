"""``cgplus simulate SCENE PLAN``: replay a plan in PyBullet (``--trajectory``: with the arm) and report drifts."""

from __future__ import annotations

from ..errors import InputError
from .options import UsageError
from .output import check_output, check_suffix, out
from .process import EXIT_NO, EXIT_OK


def add_parser(command) -> None:
    s = command(
        "simulate",
        "replay a plan in PyBullet and report objects that moved",
        "0 nothing moved, 1 something slid, toppled or fell (or the trajectory does not carry out the whole plan), "
        "2 bad input",
    )
    s.add_argument("scene", help="scene file (the initial scene of the plan)")
    s.add_argument("plan", help="plan file to replay")
    s.add_argument("--gif", metavar="OUT.gif", help="also write an animation of the replay (GIF)")
    s.add_argument("--trajectory", help="replay the arm along this trajectory (cgplus-trajectory/1)")
    s.add_argument(
        "--push",
        metavar="OBJ:DX,DY@K",
        help="after K actions push OBJ (with what it carries) by DX, DY metres (world x, y), re-plan the rest "
        "from the pushed scene (cgplus replan) and replay the new plan; exit 0 when it recovers and nothing drifts",
    )
    s.add_argument("--goal", help="with --push: the plan's goal file (default: the plan's goal scene, as replan)")
    s.add_argument("--seed", type=int, default=0, help="with --push: the re-planner's seed")
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_plan, load_scene
    from ..sim import simulate

    scene = load_scene(args.scene)
    plan = load_plan(args.plan, scene)
    if args.push or args.goal:
        return _simulate_push(args, scene, plan)
    if args.gif:
        check_output(args.gif, args.scene, args.plan)
        check_suffix(args.gif, (".gif",), "an animation")
    missing: list[str] = []
    try:
        if args.trajectory:
            report, missing = _simulate_arm(args, scene, plan)
        elif args.gif:
            from ..viz import animate_plan

            report = animate_plan(scene, plan, args.gif)
        else:
            report = simulate(scene, plan)
    except InputError as exc:
        raise exc.with_file(args.plan) from None
    for line in report.lines():
        out(line)
    if args.gif:
        out(f"animation written to {args.gif}")
    for line in missing:
        out(line)
    if report.drifts:
        out(f"{len(report.drifts)} drift(s): the plan does not hold up in simulation")
        return EXIT_NO
    if missing:  # the arm did not do the whole plan: nothing slid, but that says little
        return EXIT_NO
    out(f"simulated {len(plan.actions)} actions: nothing slid, toppled or fell")
    return EXIT_OK


def _simulate_arm(args, scene, plan):
    from ..io import load_trajectory
    from ..sim.arm import simulate_arm

    if scene.robot is None:
        raise InputError("the scene has no robot to replay a trajectory with", path="$.robot", file=args.scene)
    traj = load_trajectory(args.trajectory, scene, plan)
    missing = _not_carried_out(args.trajectory, scene, plan, traj)
    if not args.gif:
        return simulate_arm(scene, plan, traj), missing
    from ..viz.animation import CaptionedFrames, write_gif

    frames = CaptionedFrames()
    report = simulate_arm(scene, plan, traj, recorder=frames)
    report.frames = len(frames.frames)
    write_gif(args.gif, frames.frames)
    return report, missing


def _not_carried_out(path: str, scene, plan, traj) -> list[str]:
    """Lines naming what the arm does not do: a failed trajectory, the actions without segments (empty: all)."""
    from ..rules.motion import actions_not_carried_out

    lines = []
    if not traj.solved:
        lines.append(f"trajectory {path} is {traj.status.value}: {traj.reason or 'no reason given'}")
    undone = actions_not_carried_out(scene, plan, traj)
    if undone:
        named = ", ".join(f"{i} ({plan.actions[i]})" for i in undone)
        lines.append(f"the arm does not carry out {len(undone)} action(s) of the plan: {named}")
    return lines


def _simulate_push(args, scene, plan) -> int:
    """``--push OBJ:DX,DY@K``: replay, push, re-plan, replay the recovered plan (:mod:`cgplus.replanning.push`)."""
    from ..io import load_goal
    from ..replanning.push import Push, simulate_push

    if not args.push:
        raise UsageError("simulate", "--goal is for --push (the goal of the re-plan)")
    if args.gif or args.trajectory:
        raise UsageError("simulate", "--push replays the plan alone: not with --gif or --trajectory")
    try:
        push = Push.parse(args.push)
    except ValueError as exc:
        raise UsageError("simulate", f"--push: {exc}") from None
    if plan.goal_scene is None or not plan.solved:
        raise InputError("--push needs a solved plan with its goal scene", path="$.status", file=args.plan)
    goal = load_goal(args.goal, scene) if args.goal else None
    try:
        rec = simulate_push(scene, plan, push, goal, seed=args.seed)
    except InputError as exc:
        raise exc.with_file(args.plan) from None
    for line in rec.lines():
        out(line)
    if not rec.recovered:
        out("the plan did not recover from the push")
        return EXIT_NO
    if rec.drifts:
        out(f"{len(rec.drifts)} drift(s): the recovered plan does not hold up in simulation")
        return EXIT_NO
    out(f"recovered: {len(rec.replanned.actions)} actions after the push, nothing slid, toppled or fell")
    return EXIT_OK
