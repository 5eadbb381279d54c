"""``cgplus simulate SCENE PLAN``: replay a plan in PyBullet (``--trajectory``: with the arm) and report drifts."""

from __future__ import annotations

from ..errors import InputError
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
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_plan, load_scene
    from ..sim import simulate

    scene = load_scene(args.scene)
    plan = load_plan(args.plan, scene)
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
