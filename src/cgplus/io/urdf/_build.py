"""From a URDF's tree to objects: fixed links merged, joints made doors, drawers and sliding doors, or frozen."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...geometry import primitives as prim
from ...geometry import transforms as tf
from ...graph.surfaces import auto_surfaces
from ...tolerances import TOL
from . import _interiors as interiors
from ._geometry import Piece, link_pieces
from ._read import ID, Tree, class_name, closed, limits, origin, unit

_OPENS_NOTHING = ("knob", "button", "handle", "switch", "dial", "wheel", "lever", "faucet", "spout")
"""Labels of parts (PartNet-Mobility's semantics.txt) that move but open nothing."""
HANDLE_OUT = 0.01
"""A handle is this far (m) in front of the door's outer face, or of the drawer's front."""


@dataclass
class Body:
    """One object being built, in the upright asset frame."""

    id: str
    cls: str
    link: str
    frame: np.ndarray  # object frame in the asset frame
    movable: bool
    pieces: list[Piece] = field(default_factory=list)
    part: list[int] = field(default_factory=list)
    joint: dict | None = None
    interior: np.ndarray | None = None  # asset frame
    bays: list[dict] = field(default_factory=list)
    parent: tuple[str, str] | None = None
    mass: float = 0.0
    com: np.ndarray | None = None  # asset frame
    joint_name: str | None = None


@dataclass
class Built:
    bodies: list[Body]
    notes: list[str]
    joints: list[dict]  # the report: every non-fixed joint and what it became
    concave: set[str] = field(default_factory=set)  # links whose meshes a second pass should decompose


def _aabb(pieces: list[Piece]) -> np.ndarray:
    b = np.stack([p.box for p in pieces])
    return np.vstack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])


HANDLE_PROTRUDES = 0.015
"""A part of a door or drawer that stands this far (m) in front of its panel, with a small face, is its handle."""


def _handle(pieces: list[Piece], ax: int, out: float) -> np.ndarray | None:
    """The centre of the handle among ``pieces`` (the part that protrudes furthest along ``out`` times axis ``ax``
    in front of the panel, the piece of largest face across that axis), or None when nothing protrudes."""
    if len(pieces) < 2:
        return None
    boxes = np.stack([p.box for p in pieces])
    ext = boxes[:, 1] - boxes[:, 0]
    across = [k for k in range(3) if k != ax]
    face = ext[:, across[0]] * ext[:, across[1]]
    front = boxes[:, 1, ax] if out > 0 else -boxes[:, 0, ax]
    panel = int(np.argmax(face))
    stands = (front - front[panel] >= HANDLE_PROTRUDES) & (face <= 0.1 * face[panel])
    if not stands.any():
        return None
    k = int(np.argmax(np.where(stands, front, -np.inf)))
    return boxes[k].mean(axis=0)


def _num(x) -> float:
    return round(float(x), 9) + 0.0


def _vec(v) -> list[float]:
    return [_num(x) for x in v]


def build(
    t: Tree,
    A: np.ndarray,
    urdf_dir: Path,
    out_dir: Path | None,
    movable: bool | None,
    freeze: dict[str, str],
    labels: dict[str, str],
    category: str | None,
    decompose: set[str] = frozenset(),
    skip: frozenset[str] = frozenset(),
) -> Built:
    """Objects of the URDF in the asset frame ``A @ URDF root`` (z up); ``freeze``: joint name -> why.

    The meshes of the links in ``decompose`` are decomposed into convex parts
    where concave. A first pass without any says in ``concave`` which links
    a second one should decompose: those of the carcass and of its joints'
    parts, when a joint found no interior or its part sinks into the
    carcass's hull (a concave carcass collides as its hull).
    """
    notes: list[str] = []
    report: list[dict] = []
    W = {n: A @ t.world[n] for n in t.order}
    pieces = {n: link_pieces(t.links[n], W[n], urdf_dir, out_dir, notes, n in decompose) for n in t.order}
    for n in t.order:  # mesh files the scene loader refused (a first import said which)
        bad = [p for p in pieces[n] if p.doc.get("path") in skip]
        for p in bad:
            notes.append(f"{p.where}: {Path(p.doc['path']).name}: the scene loader cannot read it; skipped")
        pieces[n] = [p for p in pieces[n] if p.doc.get("path") not in skip]

    # -- who owns each link: the root's body, a candidate joint's body, a free body -----------
    free_body = all(j.type == "fixed" for j in t.robot.joints)
    root_mass = sum(float(t.links[n].inertial.mass or 0.0) for n in t.order if t.links[n].inertial is not None)
    root_movable = (free_body and root_mass > 0) if movable is None else movable
    owner: dict[str, str] = {t.root: t.root}
    kind: dict[str, str] = {t.root: "movable" if root_movable else "fixture"}  # per body key (its top link)
    frozen: dict[str, str] = {}  # joint -> why
    candidates = []
    for n in t.order[1:]:
        j = t.parent[n]
        up = owner[j.parent]
        if j.type == "fixed":
            owner[n] = up
            continue
        if j.type in ("floating", "planar"):
            owner[n], kind[n] = n, "movable"
            continue
        why = freeze.get(j.name)
        if why is None and limits(j) is None:
            why = (
                "turns without limits (a knob, a wheel): it opens nothing"
                if j.type == "continuous" or j.type == "revolute"
                else "no finite limits"
            )
        if why is None and any(w in labels.get(n, "").lower() for w in _OPENS_NOTHING):
            why = f"semantics.txt calls it a {labels[n]}: it opens nothing"
        if why is None and kind[up] != "fixture":
            why = "it is on a moving part" if kind[up] == "joint" else "it is on a movable object"
        if why is None:
            owner[n], kind[n] = n, "joint"
            candidates.append(j)
        else:
            owner[n] = up
            frozen[j.name] = why
    # an arm, a mechanism: more than one moving joint below it is no door (a door may carry a handle's)
    nested: dict[str, int] = {}
    for n in t.order[1:]:
        j = t.parent[n]
        if j.type not in ("fixed", "floating", "planar") and kind.get(owner[j.parent]) == "joint":
            nested[owner[j.parent]] = nested.get(owner[j.parent], 0) + 1
    for j in list(candidates):
        if nested.get(j.child, 0) >= 2:
            candidates.remove(j)
            frozen[j.name] = f"{nested[j.child]} moving joints below it (an arm, a mechanism): it opens nothing"
            for n in t.order:
                if owner[n] == j.child:
                    owner[n] = owner[j.parent]
            kind.pop(j.child)
    of: dict[str, list[Piece]] = {}
    for n in t.order:
        of.setdefault(owner[n], []).extend(pieces[n])

    # -- candidates: a drawer, a door (revolute, or a sliding one) or frozen ----------------------
    every = [p for k, ps in of.items() if kind[k] != "movable" for p in ps]
    obstacles = np.zeros((0, 2, 3))
    if every and candidates:
        boxes = [p.box for p in every if p.box_like()]
        rest = [p.surface_points() for p in every if not p.box_like()]
        pts = np.vstack(rest) if rest else np.zeros((0, 3))
        obstacles = np.concatenate([np.asarray(boxes).reshape(-1, 2, 3), np.stack([pts, pts], axis=1)])
    solids = [e for e in (p.hull_equations() for p in every) if e is not None] if candidates else []
    bound = _aabb(every) if every else None
    found: dict[str, tuple] = {}  # child link -> ("drawer", box) or ("door", box, n, inward)
    for j in candidates:
        c = j.child
        if not of.get(c):
            frozen[j.name] = "its links have no collision geometry"
            continue
        box = _aabb(of[c])
        if j.type == "prismatic":
            inside = interiors.within(box, obstacles, solids)
            if inside is not None:
                found[c] = ("drawer", inside)
                continue
        got = interiors.behind(box, obstacles, bound, solids)
        if got is None:
            frozen[j.name] = (
                "it opens nothing: no enclosed space behind it or in it (a knob, a button, a handle)"
                if j.type == "revolute"
                else "it opens nothing: no drawer interior in it and no enclosed space behind it"
            )
            continue
        found[c] = ("door", *got)
    concave: set[str] = set()
    if not decompose and candidates:
        fixed_boxes = np.stack([p.box for p in of.get(t.root, [])]) if of.get(t.root) else np.zeros((0, 2, 3))
        sunk = any(_sinks(p.box, fixed_boxes) for j in candidates if j.child in found for p in of.get(j.child, []))
        if sunk or any(j.child not in found for j in candidates):
            movers = {j.child for j in candidates}
            concave = {n for n in t.order if owner[n] == t.root or owner[n] in movers}
            if not any(p.doc["type"] == "mesh" for n in concave for p in pieces[n]):
                concave = set()
    # one door per carcass (a joint per object): the one with the largest interior
    doors = sorted(
        (c for c, f in found.items() if f[0] == "door"), key=lambda c: -float(np.prod(np.ptp(found[c][1], axis=0)))
    )
    for c in doors[1:]:
        frozen[t.parent[c].name] = (
            f"a second door on the same carcass (one joint per object: joint {t.parent[doors[0]].name} is its door)"
        )
        del found[c]
    for j in candidates:
        if j.name in frozen:
            for n in t.order:  # its body joins the body it hangs from
                if owner[n] == j.child:
                    owner[n] = owner[j.parent]
            of.setdefault(owner[j.parent], []).extend(of.pop(j.child, []))
            kind.pop(j.child, None)

    # -- bodies ----------------------------------------------------------------------------
    used: set[str] = set()

    def new_id(link: str) -> str:
        oid = ID.sub("_", link) or "link"
        if oid == "scene":
            oid = "scene_link"
        k, stem = 1, oid
        while oid in used:
            k += 1
            oid = f"{stem}_{k}"
        used.add(oid)
        return oid

    def top_link(key: str) -> str:
        """The first link of a body that has geometry (its id and class), else its top link."""
        return next((n for n in t.order if owner[n] == key and pieces[n]), key)

    def label(key: str) -> str:
        n = top_link(key)
        if key == t.root and category:
            return class_name(category)
        return class_name(labels.get(n, n))

    bodies: dict[str, Body] = {}
    for key in [k for k in t.order if k in kind]:
        ps = of.get(key, [])
        if key in found and found[key][0] == "door":
            continue  # its pieces are the carcass's part
        if not ps:
            continue
        link = top_link(key)
        if kind[key] == "movable":
            frame = W[key]
        elif key == t.root:
            frame = np.eye(4)
        else:
            frame = tf.translation(W[key][:3, 3])
        b = Body(new_id(link), label(key), link, frame, kind[key] == "movable", list(ps))
        for n in t.order:
            if owner[n] == key:
                _add_mass(b, t.links[n], W[n])
        bodies[key] = b
    carcass = bodies.get(t.root)

    for j in candidates:
        c = j.child
        if c not in found:
            continue
        f = found[c]
        lim = limits(j)
        q0 = closed(j)
        far = lim[1] if abs(lim[1] - q0) >= abs(lim[0] - q0) else lim[0]
        opened = far - q0
        if j.type == "revolute":
            opened = float(np.clip(opened, -math.pi / 2, math.pi / 2))  # a quarter turn opens it; more sweeps wide
        J = W[j.parent] @ origin(j.origin)  # the joint frame, asset frame (closed)
        axis = J[:3, :3] @ unit(j.axis)
        if carcass is None:
            frozen[j.name] = "there is no carcass to open (the root has no geometry)"
            continue
        if f[0] == "door":
            _, inside, n, inward = f
            door = _aabb(of[c])
            carcass.part = list(range(len(carcass.pieces), len(carcass.pieces) + len(of[c])))
            carcass.pieces.extend(of[c])
            carcass.interior = inside
            carcass.joint_name = j.name
            carcass.joint = _door_joint(j.type, axis, J[:3, 3], door, n, inward, opened, carcass.part)
            grip = _handle(of[c], n, -inward)
            if grip is not None:  # the asset's own handle, not a point on the panel
                carcass.joint["handle"] = {"xyz": _vec(grip)}
            report.append(
                {
                    "joint": j.name,
                    "type": j.type,
                    "as": "sliding door" if j.type == "prismatic" else "door",
                    "object": carcass.id,
                    "opened": _num(opened),
                }
            )
        else:
            d = bodies[c]
            _, inside = f
            d.interior = inside
            d.joint_name = j.name
            box = _aabb(d.pieces)
            out_dir_ = np.sign(opened) * axis
            ax = int(np.argmax(np.abs(out_dir_)))
            h = _handle(d.pieces, ax, float(out_dir_[ax]))
            if h is None:  # no handle of its own: a point just in front of the middle of its front
                h = (box[0] + box[1]) / 2.0
                h[ax] = (box[1, ax] if out_dir_[ax] > 0 else box[0, ax]) + np.sign(out_dir_[ax]) * HANDLE_OUT
            d.joint = {
                "type": "prismatic",
                "part": "all",
                "axis": _vec(axis),
                "opened": _num(opened),
                "handle": {"xyz": _vec(tf.apply(tf.inverse(d.frame), h[None])[0])},
            }
            bay = f"{d.id}_bay"
            carcass.bays.append(
                {
                    "name": bay,
                    "type": "support",
                    "z": _num(box[0, 2]),
                    "polygon": [
                        [_num(x), _num(y)]
                        for x, y in (
                            (box[0, 0], box[0, 1]),
                            (box[1, 0], box[0, 1]),
                            (box[1, 0], box[1, 1]),
                            (box[0, 0], box[1, 1]),
                        )
                    ],
                }
            )
            d.parent = (carcass.id, bay)
            report.append({"joint": j.name, "type": j.type, "as": "drawer", "object": d.id, "opened": _num(opened)})
    for j in t.robot.joints:
        if j.name in frozen:
            notes.append(f"joint {j.name} ({j.type}) frozen at {closed(j):g}: {frozen[j.name]}")
            report.append({"joint": j.name, "type": j.type, "as": "frozen", "why": frozen[j.name]})
    return Built(list(bodies.values()), notes, report, concave)


def _sinks(box: np.ndarray, boxes: np.ndarray, depth: float = 0.01) -> bool:
    """Whether ``box`` overlaps one of ``boxes`` by more than ``depth`` along every axis."""
    if not len(boxes):
        return False
    over = np.minimum(box[1], boxes[:, 1]) - np.maximum(box[0], boxes[:, 0])
    return bool(np.any(np.all(over > depth, axis=1)))


def _door_joint(jtype, axis, hinge, door, n, inward, opened, part) -> dict:
    """The ``joint`` of a door (revolute) or sliding door (prismatic, ``part`` its panels): handle near the free edge."""
    centre = (door[0] + door[1]) / 2.0
    h = centre.copy()
    h[n] = (door[0, n] if inward > 0 else door[1, n]) - inward * HANDLE_OUT
    out: dict[str, Any] = {"type": jtype, "part": list(part), "axis": _vec(axis)}
    if jtype == "revolute":
        across = [ax for ax in range(3) if ax != n and abs(axis[ax]) < 0.5]
        if across:
            w = across[0]
            far_edge = door[1, w] if abs(door[1, w] - hinge[w]) > abs(door[0, w] - hinge[w]) else door[0, w]
            h[w] = hinge[w] + 0.8 * (far_edge - hinge[w])
        out["origin"] = _vec(hinge)
    out["opened"] = _num(opened)
    out["handle"] = {"xyz": _vec(h)}
    return out


def _add_mass(b: Body, link, T_link: np.ndarray) -> None:
    inert = link.inertial
    if inert is None or inert.mass is None or not float(inert.mass) > 0:
        return
    m = float(inert.mass)
    c = (T_link @ origin(inert.origin))[:3, 3]
    total = b.mass + m
    b.com = c if b.com is None else (b.com * b.mass + c * m) / total
    b.mass = total


def support_surfaces(b: Body) -> list[dict]:
    """The upward faces (object +z) of a carcass's own pieces (not its door), outside its interior.

    Box and cylinder faces are named as ``auto`` names them (``K:+z``); a mesh
    part's upward hull faces over 1 cm2 ``K:up``, ``K:up1``, ... by area.
    """
    import trimesh

    Finv = tf.inverse(b.frame)
    out = []
    for k, p in enumerate(b.pieces):
        if k in b.part:
            continue
        T = Finv @ p.T
        faces: list[tuple[str, np.ndarray]] = []
        if p.doc["type"] in ("box", "cylinder"):
            q = (
                prim.box(p.doc["size"], T)
                if p.doc["type"] == "box"
                else prim.cylinder(p.doc["radius"], p.doc["height"], T)
            )
            for s in auto_surfaces((q,)):
                F = s.frame
                if F[2, 2] < 1.0 - 1e-9:
                    continue
                poly = np.asarray(s.region.polygon.exterior.coords)[:-1]
                faces.append(
                    (f"{k}:{s.name.split(':', 1)[1]}", tf.apply(F, np.column_stack([poly, np.zeros(len(poly))])))
                )
        elif p.box_like() and np.allclose(b.frame[:3, :3], np.eye(3)):  # a board: its AABB's top is its top
            lo, hi = p.box - b.frame[:3, 3]
            faces.append(
                (
                    f"{k}:up",
                    np.array(
                        [[lo[0], lo[1], hi[2]], [hi[0], lo[1], hi[2]], [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]]
                    ),
                )
            )
        elif p.points is not None and len(p.points) >= 4:
            try:
                hull = trimesh.Trimesh(tf.apply(T, p.points)).convex_hull
            except Exception:  # qhull: flat sets have no hull
                continue
            ups = []
            for idx, normal, area in zip(hull.facets, hull.facets_normal, hull.facets_area):
                if normal[2] > TOL.cos_angle and area > TOL.face_area:
                    ups.append((area, np.unique(hull.faces[idx].ravel())))
            for tri in np.flatnonzero(hull.face_normals[:, 2] > TOL.cos_angle):
                if not any(tri in f for f in hull.facets) and hull.area_faces[tri] > TOL.face_area:
                    ups.append((float(hull.area_faces[tri]), hull.faces[tri]))
            for i, (_, vid) in enumerate(sorted(ups, key=lambda u: -u[0])):
                faces.append((f"{k}:up{i if i else ''}", hull.vertices[vid]))
        for name, pts in faces:
            if b.interior is not None:
                c = tf.apply(b.frame, pts.mean(axis=0)[None])[0]
                if np.all(c > b.interior[0] - 1e-3) and np.all(c < b.interior[1] + 1e-3):
                    continue
            from shapely.geometry import MultiPoint

            ring = MultiPoint([tuple(x) for x in pts[:, :2]]).convex_hull
            if ring.geom_type != "Polygon" or ring.area < 1e-4:
                continue
            out.append(
                {
                    "name": name,
                    "type": "support",
                    "z": _num(pts[:, 2].max()),
                    "polygon": [[_num(x), _num(y)] for x, y in list(ring.exterior.coords)[:-1]],
                }
            )
    return out
