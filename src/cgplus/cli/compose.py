"""``cgplus compose RECIPE -o SCENE``: a scene from assets (URDFs, meshes, primitives), inferred and checked."""

from __future__ import annotations

from .output import DOCUMENT_SUFFIXES, check_output, check_suffix, out
from .process import EXIT_NO, EXIT_OK


def add_parser(command) -> None:
    s = command(
        "compose",
        "a scene from assets: URDFs, meshes and primitives at poses or on surfaces (a YAML or JSON recipe)",
        "0 written and valid, 1 written but invalid (each violation printed), 2 bad input",
    )
    s.add_argument("recipe", help="recipe file (.yaml, .yml or .json): see cgplus.compose")
    s.add_argument("-o", "--output", required=True, metavar="OUT", help="scene file to write (.json, .yaml or .yml)")
    s.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from ..compose import compose
    from ..io.files import write_document

    check_output(args.output, args.recipe)
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a scene")
    res = compose(args.recipe, out_dir=Path(args.output).resolve().parent)
    for note in res.notes:
        out(f"note: {note}")
    for j in res.joints:
        if j["as"] != "frozen":
            out(f"joint {j['asset']}:{j['joint']} ({j['type']}): a {j['as']} of {j['object']}")
    for i in res.interiors:
        out(f"interior {i['object']}:{i['surface']}")
    write_document(args.output, res.doc)
    for v in res.violations:
        out(str(v))
    n = len(res.doc["objects"])
    out(f"scene with {n} object(s) written to {args.output}" + (": invalid" if res.violations else ""))
    return EXIT_NO if res.violations else EXIT_OK
