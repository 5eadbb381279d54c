"""Scenes from assets: URDFs imported, checked and placed, and several assets put together (``cgplus compose``).

:func:`import_asset` is :func:`cgplus.io.urdf.urdf_scene` followed by what
only the rules can tell: a joint whose part, closed, penetrates the rest of
the asset (a drawer inside a carcass whose mesh overshoots), or whose
opening sweeps through it, is frozen (merged into its carcass) with a note,
and the asset imported again, until it checks.

:func:`compose` builds a scene from a *recipe* (a dict, or a YAML or JSON
file)::

    name: kitchen
    assets:
      - id: cab                     # prefix of the asset's object ids
        urdf: cabinet/mobility.urdf # paths relative to the recipe
        up: z                       # or y
        pose: [0.0, 0.0, 0.0, 0.0]  # x, y, z (its lowest point), yaw
      - id: table
        box: [1.0, 0.6, 0.75]       # or cylinder: [r, h], sphere: r, mesh: path (+ scale)
        movable: false
        pose: [1.5, 0.0, 0.0, 0.0]
      - id: cup
        cylinder: [0.04, 0.1]
        on: table                   # rests on that object's highest support surface there
        at: [0.1, 0.0]              # x, y on it (default: above its centre)

then infers every ``parent`` and ``surface`` and checks the scene (R4-R6).
"""

from __future__ import annotations

import copy
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError
from .tolerances import TOL

_ROUNDS = 6


@dataclass
class Composed:
    """A scene document built from assets, with its notes and the rules it breaks (empty: valid)."""

    doc: dict
    notes: list[str] = field(default_factory=list)
    violations: list = field(default_factory=list)
    joints: list[dict] = field(default_factory=list)
    interiors: list[dict] = field(default_factory=list)


def import_asset(
    path,
    *,
    out_dir=None,
    movable: bool | None = None,
    up: str = "z",
    pose=(0.0, 0.0, 0.0, 0.0),
    on_ground: bool = True,
    freeze: dict[str, str] | None = None,
    prefix: str | None = None,
    skip=frozenset(),
):
    """:func:`cgplus.io.urdf.urdf_scene`, with the joints the rules reject frozen (see the module docstring).

    The arguments are those of :func:`cgplus.io.urdf.import_urdf`: ``out_dir`` the directory the scene will be
    written to, ``movable`` the root link's kind, ``up`` the asset's up axis (``"z"`` or ``"y"``), ``pose``
    ``(x, y, z, yaw)`` where it stands (``z`` of its lowest point when ``on_ground``), ``freeze`` joints to
    keep closed (name -> why), ``prefix`` for the object ids, ``skip`` mesh paths to leave out. Returns an
    ``UrdfImport``: ``.doc`` the scene document, ``.notes`` what was frozen or skipped and why.
    """
    kwargs = {"movable": movable, "up": up, "pose": pose, "on_ground": on_ground, "prefix": prefix}
    from .io import load_scene
    from .io.urdf import urdf_scene
    from .rules.physics import penetrations, sweep_penetrations

    freeze = dict(freeze or {})
    skip = set(skip or ())
    for _ in range(_ROUNDS + 8):
        res = urdf_scene(path, out_dir=out_dir, freeze=freeze, skip=frozenset(skip), **kwargs)
        try:
            g = load_scene(copy.deepcopy(res.doc), base_dir=out_dir)
        except InputError as exc:
            # a mesh the scene loader refuses (flat or unreadable as a whole) is one part skipped, not the end
            m = re.search(r"\$\.objects\[(\d+)\]\.geometry\[(\d+)\]", str(exc))
            if m:
                o, k = int(m.group(1)), int(m.group(2))
                objs = res.doc["objects"]
                bad = objs[o]["geometry"][k].get("path") if o < len(objs) and k < len(objs[o]["geometry"]) else None
                if bad and bad not in skip:
                    skip.add(bad)
                    continue
            raise InputError(f"imports as an invalid scene: {exc}", path="/robot", file=os.fspath(path)) from None
        by_object = {j["object"]: j["joint"] for j in res.joints if j["as"] != "frozen"}
        if not by_object:
            return res
        more: dict[str, str] = {}
        for a, b, sd in penetrations(g, list(g.nodes)):
            for o, other in ((a, b), (b, a)):
                if o in by_object and g.nodes[o].joint is not None and g.nodes[o].joint.moves_all:
                    more[by_object[o]] = f"closed, it penetrates {other} by {-sd * 1000:.1f} mm"
                    break
        for o, jname in by_object.items():
            if jname in more or g.nodes[o].joint is None:
                continue
            hits = sweep_penetrations(g, o, "open")
            if hits:
                other, frac, sd = hits[0]
                more[jname] = f"opening, it passes through {other} by {-sd * 1000:.1f} mm ({frac:.0%} open)"
        if not more:
            return res
        freeze.update(more)
    return res


# -- recipes ---------------------------------------------------------------------------------

_SHAPES = ("urdf", "box", "cylinder", "sphere", "mesh")


def _read_recipe(recipe) -> tuple[dict, Path, str]:
    if isinstance(recipe, dict):
        return recipe, Path.cwd(), "<recipe>"
    from .io.files import read_document

    file = os.fspath(recipe)
    return read_document(file), Path(file).resolve().parent, file


def _bad(msg: str, where: str, file: str):
    return InputError(msg, path=where, file=file)


def _pose4(v, where: str, file: str) -> tuple[float, float, float, float]:
    if v is None:
        return (0.0, 0.0, 0.0, 0.0)
    if not isinstance(v, list | tuple) or len(v) not in (3, 4) or not all(isinstance(x, int | float) for x in v):
        raise _bad("must be [x, y, z] or [x, y, z, yaw] (numbers)", where, file)
    v = [float(x) for x in v]
    if not all(math.isfinite(x) for x in v):
        raise _bad("must be finite numbers", where, file)
    return (v[0], v[1], v[2], v[3] if len(v) == 4 else 0.0)


def _primitive(a: dict, where: str, file: str, base: Path) -> dict:
    def nums(v, n):
        vals = v if isinstance(v, list | tuple) else [v]
        if len(vals) != n or not all(isinstance(x, int | float) and math.isfinite(x) and x > 0 for x in vals):
            raise _bad(f"must be {n} finite number(s) greater than zero", where, file)
        return [float(x) for x in vals]

    if "box" in a:
        return {"type": "box", "size": nums(a["box"], 3)}
    if "cylinder" in a:
        r, h = nums(a["cylinder"], 2)
        return {"type": "cylinder", "radius": r, "height": h}
    if "sphere" in a:
        return {"type": "sphere", "radius": nums(a["sphere"], 1)[0]}
    p = Path(a["mesh"])
    d: dict[str, Any] = {"type": "mesh", "path": str(p if p.is_absolute() else (base / p).resolve())}
    if "scale" in a:
        s = a["scale"]
        d["scale"] = nums(s, 3) if isinstance(s, list) else nums(s, 1)[0]
    return d


def compose(recipe, *, out_dir=None) -> Composed:
    """A scene from a recipe (a dict, or a YAML / JSON file; see the module docstring), inferred and checked.

    ``out_dir`` is where the scene will be written (mesh paths relative to
    it); default the recipe's folder. Bad input (an unknown field, a missing
    file, an ``on`` that names no earlier asset) is one :class:`InputError`
    naming the recipe's field.
    """
    from .geometry import transforms as tf
    from .io import load_scene
    from .io.models import SCENE_FORMAT
    from .io.scene import pose_doc, scene_to_doc
    from .rules import check_scene

    r, base, file = _read_recipe(recipe)
    out = Path(out_dir).resolve() if out_dir is not None else base
    if not isinstance(r, dict) or not isinstance(r.get("assets"), list) or not r["assets"]:
        raise _bad("a recipe has a non-empty list 'assets'", "$.assets", file)
    objects: list[dict] = []
    notes: list[str] = []
    joints: list[dict] = []
    ids: set[str] = set()
    for k, a in enumerate(r["assets"]):
        where = f"$.assets[{k}]"
        if not isinstance(a, dict):
            raise _bad("must be an object", where, file)
        shapes = [s for s in _SHAPES if s in a]
        if len(shapes) != 1:
            raise _bad(f"needs exactly one of {', '.join(_SHAPES)}", where, file)
        unknown = set(a) - {"id", "up", "pose", "on", "at", "movable", "class", "scale", "mass", *_SHAPES}
        if unknown:
            raise _bad(f"unknown field(s) {sorted(unknown)}", where, file)
        aid = a.get("id", f"asset{k}")
        if not isinstance(aid, str) or not aid or aid in ids:
            raise _bad("must be a unique identifier", where + ".id", file)
        ids.add(aid)
        x, y, z, yaw = _pose4(a.get("pose"), where + ".pose", file)
        on = a.get("on")
        if on is not None:
            x, y, z = _on(objects, on, a.get("at"), where, file, out)
        if shapes[0] == "urdf":
            p = Path(a["urdf"])
            p = p if p.is_absolute() else base / p
            up = a.get("up", "z")
            if up not in ("y", "z"):
                raise _bad("must be 'y' or 'z'", where + ".up", file)
            res = import_asset(p, out_dir=out, up=up, pose=(x, y, z, yaw), prefix=aid, movable=a.get("movable"))
            objects.extend(res.doc["objects"])
            notes += [f"{aid}: {n}" for n in res.notes]
            joints += [dict(j, asset=aid) for j in res.joints]
            continue
        geom = _primitive(a, where, file, base)
        o: dict[str, Any] = {"id": aid, "class": a.get("class", aid), "movable": bool(a.get("movable", True))}
        probe = load_scene({"format": SCENE_FORMAT, "objects": [dict(o, geometry=[geom])]}, base_dir=out)
        low = float(probe.world_aabb(aid)[0, 2])
        c, s = math.cos(yaw), math.sin(yaw)
        T = tf.make(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), [x, y, z - low])
        o["pose"] = pose_doc(T)
        o["geometry"] = [geom]
        if "mass" in a:
            o["mass"] = float(a["mass"])
        objects.append(o)
    doc = {"format": SCENE_FORMAT, "name": str(r.get("name", "composed")), "objects": objects}
    g = load_scene(copy.deepcopy(doc), base_dir=out, file=file)
    final = scene_to_doc(g, base_dir=out)
    bad = check_scene(g)
    interiors = [
        {"object": o, "surface": s.name} for o, n in g.nodes.items() for s in n.surfaces if s.type == "contain"
    ]
    return Composed(final, notes, bad, joints, interiors)


def _on(objects: list[dict], on, at, where: str, file: str, out: Path) -> tuple[float, float, float]:
    """The point above ``at`` (x, y) on the highest upward surface of object ``on`` there (world)."""
    from .io import load_scene
    from .io.models import SCENE_FORMAT

    ids = {o["id"]: o for o in objects}
    if on not in ids:
        raise _bad(f"names no earlier object: {on!r}", where + ".on", file)
    g = load_scene({"format": SCENE_FORMAT, "objects": copy.deepcopy([ids[on]])}, base_dir=out)
    box = g.world_aabb(on)
    if at is None:
        x, y = (box[0, :2] + box[1, :2]) / 2.0
    else:
        if not isinstance(at, list | tuple) or len(at) != 2:
            raise _bad("must be [x, y]", where + ".at", file)
        x, y = float(at[0]), float(at[1])
    best = None
    from shapely.geometry import Point

    for s in g.nodes[on].surfaces:
        if s.type != "support":
            continue
        F = g.pose[on] @ s.frame
        if F[2, 2] < TOL.cos_angle:
            continue
        local = np.linalg.solve(F, np.array([x, y, F[2, 3], 1.0]))
        if s.region.polygon.contains(Point(local[0], local[1])) and (best is None or F[2, 3] > best):
            best = float(F[2, 3])
    if best is None:
        raise _bad(f"{on} has no upward surface under ({x:g}, {y:g})", where + ".on", file)
    return x, y, best


__all__ = ["Composed", "compose", "import_asset"]
