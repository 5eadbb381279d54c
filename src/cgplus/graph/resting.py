"""Resting faces: the ways an object can stand on a plane (paper III-A, ``Mutation``).

A resting face is a direction ``down`` in the object frame. Candidates are the
outward normals of the flat faces of the object's primitives (box faces,
cylinder caps, cone bases, mesh hull facets over 1 cm2) and, for cylinders,
directions perpendicular to the axis (lying on the side). A candidate is a
resting face when the primitive owning it is among the lowest along ``down``
and the object's own centre of mass projects inside the contact footprint
(quasi-static stability, the same test as rule R4).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Point, Polygon

from ..geometry import transforms as tf
from ..geometry.primitives import Primitive
from ..geometry.regions import convex_footprint
from ..tolerances import TOL

_DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True, eq=False)
class RestingFace:
    """One way to rest an object on a plane.

    Parameters
    ----------
    name : str
        ``K:face`` of the primitive that touches (``0:-z``, ``1:side``, ``0:f3``).
    down : (3,) float
        Unit vector in the object frame that points into the supporting plane.
    rest : (4, 4) float
        Object frame -> rest frame, where ``down`` is -z and the lowest point is at z = 0.
    footprint : shapely.Polygon
        Contact footprint in the rest frame's xy (convex, buffered by 1 mm).
    outline : shapely.Polygon
        The object's shadow on the plane: convex hull of all its geometry projected
        onto the rest frame's xy (what it occupies of a surface).
    height : float
        Height of the object above the plane in this orientation.
    """

    name: str
    down: np.ndarray
    rest: np.ndarray
    footprint: Polygon
    outline: Polygon
    height: float

    @property
    def upright(self) -> bool:
        """Whether the object's own +z stays up (its natural orientation)."""
        return bool(self.down[2] < -1.0 + 1e-6)


def rest_transform(primitives: tuple[Primitive, ...], down: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Rotation taking ``down`` to -z, shifted so the lowest point is at z = 0; also (lowest, top)."""
    down = down / np.linalg.norm(down)
    low = max(float(p.support((p.frame[:3, :3].T @ down)[None])[0] + p.frame[:3, 3] @ down) for p in primitives)
    high = max(float(p.support((p.frame[:3, :3].T @ -down)[None])[0] - p.frame[:3, 3] @ down) for p in primitives)
    R = tf.rotation_between(down, _DOWN)
    return tf.make(R, [0.0, 0.0, low]), low, high


def contact_points(
    primitives: tuple[Primitive, ...], T: np.ndarray, plane_z: float = 0.0, tol: float = TOL.contact
) -> np.ndarray:
    """Points ``(n, 3)`` of the geometry (posed by ``T``) within ``tol`` of the plane z = ``plane_z``.

    Includes each primitive's exact lowest point, so curved shapes never miss
    their contact point between samples.
    """
    pts = []
    for p in primitives:
        M = T @ p.frame
        local_down = M[:3, :3].T @ _DOWN
        cand = np.vstack([p.points, p.support_point(local_down)[None]])
        w = tf.apply(M, cand)
        pts.append(w[np.abs(w[:, 2] - plane_z) <= tol])
    return np.vstack(pts) if pts else np.zeros((0, 3))


def _outline(primitives: tuple[Primitive, ...], rest: np.ndarray) -> Polygon:
    pts = np.vstack([tf.apply(rest @ p.frame, p.points) for p in primitives])
    return convex_footprint(pts[:, :2], 0.0)


def _candidates(primitives: tuple[Primitive, ...]) -> list[tuple[str, int, np.ndarray]]:
    out = []
    for k, p in enumerate(primitives):
        R = p.frame[:3, :3]
        for f in p.faces:
            out.append((f"{k}:{f.name}", k, R @ f.normal))
        if p.kind == "cylinder":
            for j, a in enumerate(np.linspace(0, 2 * np.pi, 4, endpoint=False)):
                out.append((f"{k}:side{j}", k, R @ np.array([np.cos(a), np.sin(a), 0.0])))
    return out


def _on_axis(p: Primitive, com: np.ndarray) -> bool:
    """Whether ``com`` (object frame) lies on the axis of the cylinder ``p``."""
    local = p.frame[:3, :3].T @ (np.asarray(com, float) - p.frame[:3, 3])
    return bool(np.hypot(local[0], local[1]) <= 1e-9)


def resting_faces(primitives: tuple[Primitive, ...], com: np.ndarray) -> tuple[RestingFace, ...]:
    """All resting faces of an object, its natural one (down = -z) first if it has one.

    Parameters
    ----------
    primitives : tuple of Primitive
        The object's geometry in its frame.
    com : (3,) float
        The object's centre of mass in its frame.
    """
    faces: list[RestingFace] = []
    seen: list[np.ndarray] = []
    single_cylinder = len(primitives) == 1 and primitives[0].kind == "cylinder"
    # with its centre of mass on the axis, a lone cylinder's sides are one side turned about the axis: the
    # first one tried answers for all (a plate's side, which never stands, used to be tried four times)
    symmetric = single_cylinder and _on_axis(primitives[0], com)
    side_tried = False
    for name, k, down in _candidates(primitives):
        down = down / np.linalg.norm(down)
        if any(tf.angle_between(down, s) < TOL.angle for s in seen):
            continue
        if single_cylinder and "side" in name:
            if (symmetric and side_tried) or any("side" in f.name for f in faces):
                continue  # all sides of a lone cylinder are the same up to yaw
            side_tried = True
        rest, low, high = rest_transform(primitives, down)
        p = primitives[k]
        own_low = float(p.support((p.frame[:3, :3].T @ down)[None])[0] + p.frame[:3, 3] @ down)
        if own_low < low - TOL.contact:
            continue  # this face does not touch the plane
        pts = contact_points(primitives, rest)
        if len(pts) == 0:
            continue
        fp = convex_footprint(pts[:, :2], TOL.footprint_buffer)
        c = tf.apply(rest, com[None])[0]
        inner = fp.buffer(-TOL.footprint_buffer - TOL.com_margin)
        if inner.is_empty or not inner.contains(Point(c[0], c[1])):
            continue  # would tip over by itself
        seen.append(down)
        faces.append(RestingFace(name, down, rest, fp, _outline(primitives, rest), low + high))
    faces.sort(key=lambda f: (not f.upright,))
    return tuple(faces)


MEMO_SIZE = 4096
"""Geometries whose resting faces :func:`resting_faces_of` remembers (least recently used dropped)."""

_MEMO: OrderedDict = OrderedDict()


def geometry_key(primitives: tuple[Primitive, ...], com) -> tuple | None:
    """What the resting faces of analytic geometry depend on, hashable; ``None`` for a mesh (not remembered)."""
    parts = []
    for p in primitives:
        if p.kind == "mesh":
            return None
        size = np.asarray(p.size, float).tobytes()
        parts.append((p.kind, np.asarray(p.frame, float).tobytes(), size, float(p.radius), float(p.height)))
    return tuple(parts), np.asarray(com, float).tobytes()


class RestingFaces(tuple):
    """The resting faces of one geometry, natural orientation first, with what is derived from them.

    ``memo`` holds results that depend on the faces alone (which of them are
    steady under a stability margin): it lives and dies with the faces, which
    are shared by every node of the same geometry.
    """

    def __new__(cls, faces=()):
        out = super().__new__(cls, faces)
        out.memo = {}
        return out


def resting_faces_of(primitives: tuple[Primitive, ...], com) -> RestingFaces:
    """:func:`resting_faces`, remembered for analytic geometry: the same plate in the next scene costs a look-up.

    A scene read again, the observed scene of a re-plan, a batch of problems
    over the same objects: their nodes are new, their shapes are not. The
    faces handed out are shared, so their arrays are read-only.
    """
    key = geometry_key(primitives, com)
    if key is None:
        return RestingFaces(resting_faces(primitives, np.asarray(com, float)))
    hit = _MEMO.get(key)
    if hit is None:
        hit = RestingFaces(resting_faces(primitives, np.asarray(com, float)))
        for f in hit:
            f.down.flags.writeable = False
            f.rest.flags.writeable = False
        _MEMO[key] = hit
        if len(_MEMO) > MEMO_SIZE:
            _MEMO.popitem(last=False)
    else:
        _MEMO.move_to_end(key)
    return hit


def level_pose(
    faces: tuple[RestingFace, ...], com: np.ndarray, T: np.ndarray, max_tilt: float
) -> tuple[np.ndarray, float, int] | None:
    """Rotate a slightly tilted object onto its nearest resting face (perception-grade input).

    Parameters
    ----------
    faces : tuple of RestingFace
        The object's resting faces.
    com : (3,) float
        Its centre of mass, object frame: the pivot of the rotation, so the
        object stays where it was seen.
    T : (4, 4) float
        The object's pose in a frame whose +z is the supporting surface's normal.
    max_tilt : float
        Largest tilt (rad) removed; a face further from the plane is not levelled.

    Returns
    -------
    (T_levelled, tilt, face) or None
        The levelled pose (same frame), the tilt removed (rad) and the index
        of the face it now rests on; ``T`` itself with tilt 0 for an object
        without resting faces (a sphere); ``None`` when every face is tilted
        more than ``max_tilt``.
    """
    if not faces:
        return T, 0.0, -1
    downs = np.stack([f.down for f in faces]) @ T[:3, :3].T  # each face's down in the surface frame
    k = int(np.argmax(downs @ _DOWN))
    tilt = tf.angle_between(downs[k], _DOWN)
    if tilt > max_tilt:
        return None
    R = tf.rotation_between(downs[k], _DOWN)
    c = tf.apply(T, np.asarray(com, float)[None])[0]
    out = np.eye(4)
    out[:3, :3] = R @ T[:3, :3]
    out[:3, 3] = c + R @ (T[:3, 3] - c)
    return out, tilt, k
