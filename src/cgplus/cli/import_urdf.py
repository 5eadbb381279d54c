"""``cgplus import-urdf URDF -o SCENE``: links to objects, fixed joints to fixtures, doors and drawers to joints."""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import InputError
from . import options
from .output import DOCUMENT_SUFFIXES, check_output, check_suffix, out
from .process import EXIT_NO, EXIT_OK


def add_parser(command) -> None:
    s = command(
        "import-urdf",
        "a robot's or a scene's URDF as a scene: links, fixtures, doors, drawers",
        "0 written and valid, 1 written but invalid (each violation printed), 2 bad input",
    )
    s.add_argument("urdf", help="URDF file")
    s.add_argument("-o", "--output", required=True, metavar="OUT", help="scene file to write (.json, .yaml or .yml)")
    m = s.add_mutually_exclusive_group()
    m.add_argument("--movable", dest="movable", action="store_const", const=True, help="the root link is movable")
    m.add_argument("--fixture", dest="movable", action="store_const", const=False, help="the root link is a fixture")
    s.add_argument("--up", choices=("z", "y"), default="z", help="the asset's up axis (y: a y-up asset, habitat's)")
    s.add_argument(
        "--pose",
        nargs=4,
        type=float,
        metavar=("X", "Y", "Z", "YAW"),
        default=[0.0, 0.0, 0.0, 0.0],
        help="where the asset goes: x, y, z (of its lowest point, with --on-ground), yaw (rad)",
    )
    g = s.add_mutually_exclusive_group()
    g.add_argument("--on-ground", dest="on_ground", action="store_true", help="lowest point at z (the default)")
    g.add_argument("--no-on-ground", dest="on_ground", action="store_false", help="the asset frame at z, as written")
    options.add_snap_options(s)
    s.set_defaults(func=run, movable=None, on_ground=True)


def run(args) -> int:
    from ..compose import import_asset
    from ..io import load_scene, save_scene
    from ..io.files import write_document
    from ..rules import check_scene

    check_output(args.output, args.urdf)
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a scene")
    out_dir = Path(args.output).resolve().parent
    if not all(math.isfinite(v) for v in args.pose):
        raise InputError("--pose: must be finite numbers", path="--pose", file=args.urdf)
    res = import_asset(
        args.urdf, out_dir=out_dir, movable=args.movable, up=args.up, pose=tuple(args.pose), on_ground=args.on_ground
    )
    try:
        g = load_scene(res.doc, base_dir=out_dir, file=args.output)
    except InputError as exc:  # what the URDF says breaks the scene format (a flat mesh, say): name the URDF
        raise InputError(f"imports as an invalid scene: {exc}", path="/robot", file=args.urdf) from None
    for note in res.notes:
        out(f"note: {note}")
    for line in res.report():
        out(line)
    if args.snap is not None:
        from ..graph.snap import snap_scene

        report = snap_scene(g, args.snap)
        for line in report.lines():
            out(f"snap: {line}")
        g = report.scene
        save_scene(g, args.output)
    else:
        write_document(args.output, res.doc)
    for o in g.nodes:
        kind = "movable" if g.nodes[o].movable else "fixture"
        out(f"{o}: {kind}, on {g.parent[o]}:{g.surface[o]}")
    bad = check_scene(g)
    for v in bad:
        out(str(v))
    out(f"scene with {len(g.nodes)} object(s) written to {args.output}" + (": invalid" if bad else ""))
    return EXIT_NO if bad else EXIT_OK
