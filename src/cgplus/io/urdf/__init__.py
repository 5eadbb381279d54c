"""URDF import: a robot's or an asset's URDF as a ``cgplus-scene/1`` document (``cgplus import-urdf``).

The URDF is read with ``yourdfpy`` (optional extra ``motion``), in four steps,
one module each.

- **Reading** (:mod:`._read`): the kinematic tree and every link's pose in
  the *closed* configuration (each joint at 0, or at the limit nearest 0);
  PartNet-Mobility's ``semantics.txt`` and ``meta.json`` give class names.
- **Geometry** (:mod:`._geometry`): each link's *collision* elements (its
  visuals when it has none) in the upright *asset frame*, z up: ``up="y"``
  turns a y-up asset (habitat's, or any whose root frame is y-up) about x.
  Boxes, cylinders and spheres stay primitives; a mesh becomes convex parts
  (:func:`cgplus.geometry.meshes.convex_parts`: split, flat pieces
  thickened, concave ones decomposed with CoACD, an asset's own ``*_vhacd`` /
  ``*_convex`` parts used as they are), the file itself when it is one convex
  piece. A bad element (a missing or unreadable mesh, a zero size, a
  degenerate mesh) is a note naming it, ``/robot/link[@name='L']/collision[K]``,
  and is skipped: one bad part never ends the import.
- **Structure** (:mod:`._build`): links joined by ``fixed`` joints are one
  object. A ``floating`` or ``planar`` joint's child is a movable object. A
  ``prismatic`` joint with limits whose child holds an open-top box is a
  *drawer* (its own object, ``part: "all"``, a ``contain`` surface
  ``inside``, resting on a support surface ``<drawer>_bay`` of the carcass);
  a ``revolute`` one (or a ``prismatic`` one that is no drawer: a *sliding
  door*) whose child closes an enclosed space of the carcass is a *door*:
  its pieces are the carcass's joint ``part`` and the space its ``contain``
  surface ``inside`` (motion.md). Interiors are free boxes grown in the
  asset frame (:mod:`._interiors`), so their floors are where gravity
  presses, whatever the joint frames. A carcass has one joint: of several
  doors, the one with the largest interior. Every other moving joint (an
  arm's, a knob's, a button's, one without limits, one on a moving part) is
  frozen at its closed value and merged into the object it hangs from, with
  a note saying why.
- **Placement**: ``pose`` ``(x, y, z, yaw)`` puts the asset frame in the
  world; with ``on_ground`` (the default) its lowest point is at height
  ``z``.

A carcass with a door or a drawer lists its surfaces explicitly (the upward
faces of its own pieces, the bays, ``inside``), since ``auto`` never yields a
``contain`` surface. The root of a URDF with joints, or of zero mass
(PyBullet's "static"), is a fixture; a URDF of one free body (one object, no
joints but fixed ones, positive mass: a mug, a block) is movable, and
:func:`urdf_scene` turns it onto its resting face nearest to the URDF's
orientation.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError
from ...geometry import transforms as tf
from ..models import SCENE_FORMAT
from . import _read
from ._build import Body, build, support_surfaces
from ._read import ID

UP = ("z", "y")


@dataclass
class UrdfImport:
    """What :func:`import_urdf` returns: the scene document, notes on what was frozen or skipped, a report."""

    doc: dict
    notes: list[str] = field(default_factory=list)
    joints: list[dict] = field(default_factory=list)
    """Every moving joint: ``{"joint", "type", "as": "door" | "sliding door" | "drawer" | "frozen", ...}``."""

    def interiors(self) -> list[dict]:
        """``{"object", "surface", "size"}`` of every ``contain`` surface (m)."""
        out = []
        for o in self.doc["objects"]:
            for s in o["surfaces"] if isinstance(o["surfaces"], list) else []:
                if s["type"] == "contain":
                    size = [round(b - a, 4) for a, b in zip(s["box"]["min"], s["box"]["max"])]
                    out.append({"object": o["id"], "surface": s["name"], "size": size})
        return out

    def report(self) -> list[str]:
        """Lines for a person: each joint, each interior, the support surfaces."""
        lines = []
        for j in self.joints:
            if j["as"] == "frozen":
                continue
            lines.append(f"joint {j['joint']} ({j['type']}): a {j['as']} of {j['object']}, opened {j['opened']:g}")
        for i in self.interiors():
            x, y, z = i["size"]
            lines.append(f"interior {i['object']}:{i['surface']}: {x * 100:.1f} x {y * 100:.1f} x {z * 100:.1f} cm")
        n = sum(
            sum(s["type"] == "support" for s in o["surfaces"]) if isinstance(o["surfaces"], list) else 0
            for o in self.doc["objects"]
        )
        auto = [o["id"] for o in self.doc["objects"] if o["surfaces"] == "auto"]
        lines.append(f"support surfaces: {n} listed" + (f"; auto on {', '.join(auto)}" if auto else ""))
        return lines


def asset_rotation(up: str) -> np.ndarray:
    """The rotation that makes an asset's ``up`` axis the world's z (x stays x)."""
    if up not in UP:
        raise ValueError(f"up must be one of {UP}, not {up!r}")
    if up == "z":
        return np.eye(4)
    from scipy.spatial.transform import Rotation

    return tf.make(Rotation.from_euler("x", math.pi / 2).as_matrix())


def placement(pose) -> np.ndarray:
    """``(x, y, z, yaw)`` as a transform (yaw about z, radians)."""
    x, y, z, yaw = (float(v) for v in pose)
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (x, y, z)
    return T


def import_urdf(
    path: str | os.PathLike,
    *,
    out_dir: str | os.PathLike | None = None,
    movable: bool | None = None,
    up: str = "z",
    pose=(0.0, 0.0, 0.0, 0.0),
    on_ground: bool = True,
    freeze: dict[str, str] | None = None,
    prefix: str | None = None,
    skip: frozenset[str] = frozenset(),
) -> UrdfImport:
    """Read a URDF into a ``cgplus-scene/1`` document (the mapping is in the module docstring).

    Parameters
    ----------
    path : str or path-like
        The URDF file.
    out_dir : str or path-like, optional
        Directory the scene will be written to: mesh paths inside it are
        relative to it, others absolute.
    movable : bool, optional
        Force the root link to be movable (True) or a fixture (False); by
        default a root is movable only as a free body of positive mass.
    up : ``"z"`` or ``"y"``
        The asset's up axis (``"y"`` for a y-up asset).
    pose : (x, y, z, yaw)
        Where the asset frame goes in the world.
    on_ground : bool
        Put the asset's lowest point (closed) at height ``z`` of ``pose``.
    freeze : dict, optional
        Joint names to freeze, each with the reason for the notes.
    prefix : str, optional
        Put before every object id (``prefix.link``), for several assets in one scene.
    skip : set of str, optional
        Mesh paths (as the document writes them) to leave out, each with a note.

    Returns
    -------
    UrdfImport

    Raises
    ------
    InputError
        An unreadable URDF, a tree that is not one, a zero axis, no usable
        collision geometry at all; the path is an XPath into the URDF.
    """
    file = os.fspath(path)
    u = _read.load(file)
    t = _read.tree(u, file)
    urdf_dir = Path(file).resolve().parent
    base = None if out_dir is None else Path(out_dir).resolve()
    labels, category = _read.semantics(Path(file))
    args = (t, asset_rotation(up), urdf_dir, base, movable, dict(freeze or {}), labels, category)
    # trimesh divides by the volume of what it is given: a flat pane (no volume) is thickened or skipped with a
    # note of ours, so numpy's warning on the way would only be noise on stderr (even under -q)
    with np.errstate(divide="ignore", invalid="ignore"):
        built = build(*args, skip=frozenset(skip))
        if built.concave:  # a concave carcass or part: again, with its meshes decomposed
            built = build(*args, decompose=built.concave, skip=frozenset(skip))
    if not any(b.pieces for b in built.bodies):
        bad = [n.removesuffix("; skipped") for n in built.notes if n.startswith("/robot") and n.endswith("skipped")]
        if not bad:
            raise InputError("no link has collision geometry", path="/robot", file=file)
        where, why = bad[0].split(": ", 1)
        more = f" ({len(bad) - 1} other element(s) skipped too)" if len(bad) > 1 else ""
        raise InputError(f"no usable collision geometry: {why}{more}", path=where, file=file)
    G = placement(pose)
    if on_ground:
        low = min(float(p.box[0, 2]) for b in built.bodies for p in b.pieces)
        G = G @ tf.translation([0.0, 0.0, -low])
    objects = [_object(b, G, prefix) for b in built.bodies]
    name = ID.sub("_", t.robot.name or Path(file).stem) or "urdf"
    doc = {"format": SCENE_FORMAT, "name": name, "objects": objects}
    joints = [dict(j, object=f"{prefix}.{j['object']}") if prefix and "object" in j else j for j in built.joints]
    return UrdfImport(doc, built.notes, joints)


def _object(b: Body, G: np.ndarray, prefix: str | None) -> dict[str, Any]:
    from ..scene import pose_doc

    def pid(x: str) -> str:
        return x if prefix is None else f"{prefix}.{x}"

    Finv = tf.inverse(b.frame)
    o: dict[str, Any] = {"id": pid(b.id), "class": b.cls, "movable": bool(b.movable)}
    if b.parent is not None:
        o["parent"], o["surface"] = pid(b.parent[0]), b.parent[1]
    o["pose"] = pose_doc(G @ b.frame)
    geometry = []
    for p in b.pieces:
        d = dict(p.doc)
        T = Finv @ p.T
        if not np.allclose(T, np.eye(4)):
            d["pose"] = pose_doc(T)
        geometry.append(d)
    o["geometry"] = geometry
    if b.mass > 0:
        o["mass"] = round(b.mass, 9)
        o["com"] = [round(float(v), 9) + 0.0 for v in tf.apply(Finv, b.com[None])[0]]
    inside = None
    if b.interior is not None:
        lo, hi = (tf.apply(Finv, b.interior)).tolist()
        inside = {"name": "inside", "type": "contain", "box": {"min": _r(lo), "max": _r(hi)}}
    if b.joint is not None and b.joint["part"] == "all":
        o["surfaces"] = [inside]
    elif inside is not None or b.bays:
        o["surfaces"] = support_surfaces(b) + b.bays + ([inside] if inside else [])
    else:
        o["surfaces"] = "auto"
    if b.joint is not None:
        o["status"] = "closed"
        o["joint"] = b.joint
    return o


def _r(v) -> list[float]:
    return [round(float(x), 9) + 0.0 for x in v]


def lower_free_bodies(doc: dict, base_dir=None) -> list[str]:
    """Turn each movable object of ``doc`` onto its nearest resting face and put it on the ground (in place).

    For a URDF of one free body, whose frame is wherever its author put it
    (often its centre). Returns one note per object moved.
    """
    from ...graph.resting import level_pose
    from ..scene import load_scene, pose_doc

    g = load_scene(doc, base_dir=base_dir)
    notes = []
    for o in doc["objects"]:
        if not o.get("movable", True):
            continue
        node = g.nodes[o["id"]]
        lev = level_pose(node.resting_faces, node.com, g.pose[o["id"]], math.pi)
        T = g.pose[o["id"]] if lev is None else lev[0]
        T = T.copy()
        T[2, 3] -= float(node.world_aabb(T)[0, 2])
        o["pose"] = pose_doc(T)
        tilt = 0.0 if lev is None else math.degrees(lev[1])
        if not node.resting_faces:
            notes.append(
                f"{o['id']}: no resting face (no hull face over 1 cm2 that holds its centre of mass): "
                "it cannot rest stably (R4)"
            )
        notes.append(
            f"{o['id']}: a free body, put on the ground"
            + (f" on its resting face (turned {tilt:.1f} deg)" if tilt > 1e-6 else "")
        )
    return notes


def urdf_scene(path, *, out_dir=None, movable: bool | None = None, **placement_args) -> UrdfImport:
    """:func:`import_urdf`, and a free body put on its resting face: the document ``cgplus import-urdf`` writes."""
    res = import_urdf(path, out_dir=out_dir, movable=movable, **placement_args)
    if len(res.doc["objects"]) == 1 and res.doc["objects"][0]["movable"] and placement_args.get("on_ground", True):
        try:
            res.notes += lower_free_bodies(res.doc, base_dir=out_dir)
        except InputError as exc:
            raise InputError(
                f"the imported scene is not loadable: {exc}", path="/robot", file=os.fspath(path)
            ) from None
    return res


__all__ = ["UrdfImport", "import_urdf", "urdf_scene", "lower_free_bodies", "asset_rotation", "placement"]
