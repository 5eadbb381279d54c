"""``cgplus infer SCENE -o OUT``: every parent and surface from geometry (``--snap``: poses snapped onto them)."""

from __future__ import annotations

from . import options
from .inputs import load_snapped
from .output import DOCUMENT_SUFFIXES, check_output, check_suffix, out
from .process import EXIT_NO, EXIT_OK

FAST_EXIT = True


def add_parser(command) -> None:
    s = command(
        "infer",
        "fill in every parent and surface from geometry",
        "0 written, 1 some object rests on nothing, 2 bad input",
    )
    s.add_argument("scene", help="scene file; parent and surface may be missing")
    s.add_argument("-o", "--output", required=True, metavar="OUT", help="scene file to write (.json, .yaml or .yml)")
    options.add_snap_options(s)
    s.set_defaults(func=run)


def run(args) -> int:
    from ..graph.infer import infer_parents_report
    from ..io import load_scene, save_scene

    check_output(args.output, args.scene)
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a scene")
    if args.snap is not None:
        return _run_snapped(args)
    from ..io.scene import closed_configuration

    g = load_scene(args.scene)
    c = closed_configuration(g)  # where the file's poses are: a drawer's load rests in it in every configuration
    _, _, floating = infer_parents_report(c.nodes, c.pose, {o: None for o in c.nodes}, {o: None for o in c.nodes})
    save_scene(g, args.output)
    for o in g.nodes:
        out(f"{o}: on {g.parent[o]}:{g.surface[o]}")
    out(f"scene with parents written to {args.output}")
    if floating:
        from ..graph.snap import unassigned_report

        for u in unassigned_report(g, floating):
            out(str(u))
        out(f"resting on nothing: {', '.join(floating)} (poses from perception? try --snap 0.005)")
        return EXIT_NO
    return EXIT_OK


def _run_snapped(args) -> int:
    """``infer --snap TOL``: snap the scene onto its supports, report each correction, write it."""
    from ..io import save_scene
    from ..rules import check_scene

    g, report = load_snapped(args.scene, args.snap)
    save_scene(g, args.output)
    for o in g.nodes:
        out(f"{o}: on {g.parent[o]}:{g.surface[o]}")
    bad = check_scene(g)
    for v in bad:
        out(str(v))
    out(f"snapped scene written to {args.output}: {len(report.corrections)} correction(s)")
    if report.unassigned or bad:
        left = [u.object for u in report.unassigned]
        out(f"still invalid: {len(bad)} violation(s)" + (f"; resting on nothing: {', '.join(left)}" if left else ""))
        return EXIT_NO
    return EXIT_OK
