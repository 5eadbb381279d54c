"""``cgplus show INPUT -o OUT``: a picture of the contact graph and the scene (or of a plan's edits)."""

from __future__ import annotations

from ..errors import InputError
from .inputs import doc_format
from .output import check_output, check_suffix, out, picture_suffixes
from .process import EXIT_OK


def add_parser(command) -> None:
    s = command(
        "show",
        "draw the contact graph and the scene (or a plan)",
        "0 written, 2 bad input or an output format that cannot be written",
    )
    s.add_argument("input", help="scene or plan file")
    s.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT",
        help="picture to write; its extension picks the format (.png, .jpg, .pdf, .svg, ...)",
    )
    s.add_argument("--scene", help="initial scene, to draw a plan's edits against it")
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_plan, load_scene
    from ..viz import show_plan, show_scene

    check_output(args.output, args.input, args.scene or "")
    check_suffix(args.output, picture_suffixes(), "a picture")
    if doc_format(args.input) == "cgplus-plan/1":
        initial = load_scene(args.scene) if args.scene else None
        plan = load_plan(args.input, initial)
        if initial is None:
            if plan.goal_scene is None:
                raise InputError(
                    "a plan without goal_scene needs --scene to be drawn", path="$.goal_scene", file=args.input
                )
            show_scene(plan.goal_scene, args.output)
        else:
            show_plan(initial, plan, args.output)
    else:
        show_scene(load_scene(args.input), args.output)
    out(f"picture written to {args.output}")
    return EXIT_OK
