"""JSON Schemas of the formats, generated from the records of :mod:`cgplus.io.models`.

The committed files ``cgplus/io/schemas/{scene,goal,plan}.schema.json`` are
the output of :func:`write_schemas`; a test checks they equal freshly
generated ones, so they cannot drift from :mod:`cgplus.io.models`. Regenerate
them with::

    python -m cgplus.io.schema          # write
    python -m cgplus.io.schema --check  # exit 1 if they are stale

A schema catches the structure of a document (types, required fields,
sizes > 0); the checks that need the whole document (ids, the parent tree,
mesh files, simple polygons, finite numbers) are only in the loaders.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .models import (
    GOAL_FORMAT,
    PLAN_FORMAT,
    SCENE_FORMAT,
    TRAJECTORY_FORMAT,
    GoalDoc,
    PlanDoc,
    SceneDoc,
    TrajectoryDoc,
)

SCHEMA_DIR = Path(__file__).with_name("schemas")
MODELS = {
    "scene": (SceneDoc, SCENE_FORMAT),
    "goal": (GoalDoc, GOAL_FORMAT),
    "plan": (PlanDoc, PLAN_FORMAT),
    "trajectory": (TrajectoryDoc, TRAJECTORY_FORMAT),
}


def schema(name: str) -> dict:
    """The JSON Schema (draft 2020-12) of format ``name``: ``scene``, ``goal`` or ``plan``."""
    model, fmt = MODELS[name]
    body = _record_schema(model)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"https://cgplus.invalid/schemas/{name}.schema.json",
        "title": fmt,
        "description": f"The {fmt} format of cgplus (docs/formats.md). Generated from cgplus.io.models; do not edit.",
        **{k: v for k, v in body.items() if k not in ("title", "description")},
    }


def _record_schema(model: type) -> dict:
    """msgspec's schema of ``model``, the root inlined and each record's own keywords (``schema_extra``) added."""
    import msgspec

    (_,), defs = msgspec.json.schema_components([model], ref_template="#/$defs/{name}")
    records = {cls.__name__: cls for cls in _records()}
    for name, body in defs.items():
        extra = getattr(records.get(name), "schema_extra", None)
        if extra:
            body.update(extra)
    body = defs.pop(model.__name__)
    return {**body, "$defs": defs} if defs else body


def _records() -> list[type]:
    """Every record class of :mod:`cgplus.io.models`."""
    import msgspec

    from . import models

    return [v for v in vars(models).values() if isinstance(v, type) and issubclass(v, msgspec.Struct)]


def schema_text(name: str) -> str:
    """The committed text of the schema file of ``name``."""
    return json.dumps(schema(name), indent=2, sort_keys=True) + "\n"


def write_schemas(directory: str | Path = SCHEMA_DIR) -> list[Path]:
    """Write ``{scene,goal,plan}.schema.json`` into ``directory``; returns the paths."""
    from .files import atomic_write_text

    out = []
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for name in MODELS:
        path = directory / f"{name}.schema.json"
        atomic_write_text(path, schema_text(name))
        out.append(path)
    return out


def stale_schemas(directory: str | Path = SCHEMA_DIR) -> list[str]:
    """Names of the schema files in ``directory`` that differ from freshly generated ones."""
    stale = []
    for name in MODELS:
        path = Path(directory) / f"{name}.schema.json"
        if not path.is_file() or path.read_text(encoding="utf-8") != schema_text(name):
            stale.append(name)
    return stale


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cgplus.io.schema", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check that the committed schemas are current")
    parser.add_argument("--dir", default=str(SCHEMA_DIR), help="directory of the schema files")
    args = parser.parse_args(argv)
    if args.check:
        stale = stale_schemas(args.dir)
        for name in stale:
            print(f"{args.dir}/{name}.schema.json is stale: run python -m cgplus.io.schema", file=sys.stderr)
        return 1 if stale else 0
    for path in write_schemas(args.dir):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
