"""``cgplus execute SCENE PLAN -o TRAJ``: arm trajectories for a plan with the scene's robot."""

from __future__ import annotations

from ..errors import InputError
from . import options
from .output import (
    DOCUMENT_SUFFIXES,
    ActionProgress,
    check_output,
    check_suffix,
    err,
    out,
    print_trajectory,
    shows_progress,
)
from .process import EXIT_INTERRUPTED, EXIT_NO, EXIT_OK


def add_parser(command) -> None:
    s = command(
        "execute",
        "arm trajectories for a plan with the scene's robot (docs/motion.md)",
        "0 every action executed, 1 some action could not be executed (the trajectory says which), 2 bad input",
    )
    s.add_argument("scene", help="scene file with a robot section (the initial scene of the plan)")
    s.add_argument("plan", help="plan file to execute")
    s.add_argument("-o", "--output", required=True, metavar="TRAJ", help="trajectory file (cgplus-trajectory/1)")
    s.add_argument("--gif", metavar="OUT.gif", help="also write an animation of the arm carrying out the plan")
    s.add_argument("--seed", type=options.seed, default=0, help=options.SEED_HELP)
    s.add_argument("--time-limit", type=options.seconds, default=60.0, metavar="S", help="seconds; inf: no limit")
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_plan, load_scene, save_trajectory
    from ..motion.executor import execute

    check_output(args.output, args.scene, args.plan)
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a trajectory")
    if args.gif:
        check_output(args.gif, args.scene, args.plan, args.output)
        check_suffix(args.gif, (".gif",), "an animation")
    time_limit = options.time_limit(args)
    scene = load_scene(args.scene)
    if scene.robot is None:
        raise InputError(
            "the scene has no robot (docs/motion.md: a top-level robot section)", path="$.robot", file=args.scene
        )
    plan = load_plan(args.plan, scene)
    try:
        with ActionProgress(enabled=shows_progress(args)) as prog:
            try:
                traj = execute(scene, plan, seed=args.seed, time_limit=time_limit, progress=prog.update)
            except InputError as exc:  # the plan's fields, or the robot's (the scene's) for the check
                raise exc.with_file(args.scene if exc.path.startswith("$.robot") else args.plan) from None
        save_trajectory(traj, args.output)
    except KeyboardInterrupt:
        err(f"cgplus: interrupted; {args.output} was not written")
        return EXIT_INTERRUPTED
    print_trajectory(traj)
    out(f"trajectory written to {args.output}")
    if args.gif:
        from ..viz.animation import animate_trajectory

        animate_trajectory(scene, plan, traj, args.gif)
        out(f"animation written to {args.gif}")
    return EXIT_OK if traj.solved else EXIT_NO
