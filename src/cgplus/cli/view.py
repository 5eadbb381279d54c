"""``cgplus view INPUT``: the scene (or a plan over it) in a web browser, or one screenshot of that page."""

from __future__ import annotations

from ..errors import CgplusError, InputError
from . import options
from .inputs import doc_format
from .output import check_output, check_suffix, out
from .process import EXIT_OK


def add_parser(command) -> None:
    s = command(
        "view",
        "the scene, its contact graph and a plan's steps in a web browser (viser)",
        "0 served until Ctrl-C (or screenshot written), 1 no screenshot within --timeout, "
        "2 bad input or no Chromium for --screenshot",
    )
    s.add_argument("input", help="a scene, or a plan (with --scene for its initial scene)")
    s.add_argument("--scene", help="initial scene of a plan")
    s.add_argument("--goal", help="goal, so that the check includes R7")
    s.add_argument("--trajectory", help="the arm's trajectory (cgplus-trajectory/1)")
    s.add_argument("--port", type=options.port, default=8080, help="TCP port; 0: any free port")
    s.add_argument("--host", default="127.0.0.1", help="address to serve on; 0.0.0.0 to serve other machines")
    s.add_argument("--step", type=options.seed, default=None, help="plan step shown first (default: 0)")
    s.add_argument("--screenshot", metavar="OUT.png", help="render one view in headless Chromium and exit")
    s.add_argument(
        "--camera",
        type=options.point3,
        default=None,
        metavar="X,Y,Z",
        help="where the camera stands (world, m); it looks at the scene's centre (default: in front, above)",
    )
    s.add_argument(
        "--timeout",
        type=options.seconds,
        default=60.0,
        metavar="S",
        help="with --screenshot: seconds to wait for the browser (exit 1 past them)",
    )
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_goal, load_plan, load_scene
    from ..viz.viewer import view

    if args.screenshot:
        check_output(args.screenshot, args.input, args.scene or "", args.goal or "")
        check_suffix(args.screenshot, (".png",), "a screenshot")
    plan = None
    if doc_format(args.input) == "cgplus-plan/1":
        scene = load_scene(args.scene) if args.scene else None
        plan = load_plan(args.input, scene)
        if scene is None:
            if plan.goal_scene is None:
                raise InputError("a plan without goal_scene needs --scene", path="$.goal_scene", file=args.input)
            scene, plan = plan.goal_scene, None
    else:
        scene = load_scene(args.input)
    goal = load_goal(args.goal, scene) if args.goal else None
    trajectory = None
    if args.trajectory:
        from .. import io as cgio

        if plan is None:
            raise options.UsageError("view", "--trajectory needs a plan (the trajectory executes its actions)")
        if not hasattr(cgio, "load_trajectory"):
            raise CgplusError("--trajectory needs cgplus.io.load_trajectory (the motion level), not in this build")
        trajectory = cgio.load_trajectory(args.trajectory, scene, plan)
    try:
        view(scene, plan, goal, trajectory=trajectory, port=args.port, host=args.host, screenshot=args.screenshot,
             step=args.step, camera=args.camera, timeout=args.timeout, announce=out)  # fmt: skip
    except KeyboardInterrupt:
        out("viewer stopped")
        return EXIT_OK
    if args.screenshot:
        out(f"screenshot written to {args.screenshot}")
    return EXIT_OK
