"""Supporting attributes (paper section II-B): surfaces an object offers others.

A :class:`Surface` is a planar region ``(phi, t)`` with type ``t`` in
``support`` / ``contain``; type ``none`` is simply an object without surfaces.
Its ``frame`` (object frame) has its origin on the plane and +z along the
outward normal; its ``region`` is a 2D polygon in that frame's xy plane.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box
from shapely.ops import unary_union

from ..geometry import transforms as tf
from ..geometry.primitives import CIRCLE_SEGMENTS, Primitive
from ..geometry.regions import Region2D
from ..tolerances import TOL


@dataclass(frozen=True, eq=False)
class Surface:
    """A supporting surface of an object.

    Parameters
    ----------
    name : str
        Unique among the object's surfaces (``top``, ``inside``, ``0:+z``, ...).
    type : str
        ``support`` or ``contain``.
    frame : (4, 4) float
        Surface frame in the object frame (origin on the plane, +z outward normal).
    region : Region2D
        Where children may rest, in the surface frame.
    box : (2, 3) float or None
        For ``contain``: the interior volume [min; max] in the object frame.
    spec : dict
        The document form, written back on save.
    """

    name: str
    type: str
    frame: np.ndarray
    region: Region2D
    box: np.ndarray | None = None
    spec: dict = field(default_factory=dict)

    @property
    def is_contain(self) -> bool:
        return self.type == "contain"


ROOT = "scene"
"""The root node of every contact graph: the scene itself, whose one surface is :data:`GROUND`."""

GROUND = Surface("ground", "support", np.eye(4), Region2D(None), spec={"name": "ground"})


def support_surface(name: str, z: float, polygon) -> Surface:
    """A user-given horizontal support surface at height ``z`` (object frame)."""
    points = [[float(x), float(y)] for x, y in polygon]
    return Surface(
        name,
        "support",
        tf.translation([0.0, 0.0, z]),
        Region2D(None, points=points),  # the shapely polygon is made if the surface is used
        spec={"name": name, "type": "support", "z": float(z), "polygon": points},
    )


def contain_surface(name: str, lo, hi) -> Surface:
    """An interior volume ``[lo, hi]`` (object frame) whose floor is at ``lo[2]``."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    poly = shapely_box(lo[0], lo[1], hi[0], hi[1])
    return Surface(
        name,
        "contain",
        tf.translation([0.0, 0.0, lo[2]]),
        Region2D(poly),
        box=np.vstack([lo, hi]),
        spec={"name": name, "type": "contain", "box": {"min": lo.tolist(), "max": hi.tolist()}},
    )


def _frame_for_normal(normal: np.ndarray, origin: np.ndarray) -> np.ndarray:
    return tf.make(tf.rotation_between(np.array([0.0, 0.0, 1.0]), normal), origin)


def auto_surfaces(primitives: tuple[Primitive, ...]) -> list[Surface]:
    """The ``"auto"`` surfaces of formats.md: every planar face of boxes, cylinders and meshes.

    Box faces ``K:+x .. K:-z``; cylinder caps ``K:+z``, ``K:-z``; a mesh's flat
    regions (trimesh facets and single triangles) over 1 cm2, ``K:f0, ...`` by
    decreasing area. Spheres and cones support nothing.
    """
    out: list[Surface] = []
    for k, prim in enumerate(primitives):
        if prim.kind == "box":
            h = np.asarray(prim.size) / 2.0
            for i, axis in enumerate("xyz"):
                for sign in (1.0, -1.0):
                    n = np.zeros(3)
                    n[i] = sign
                    F = prim.frame @ _frame_for_normal(n, n * h[i])
                    # the face rectangle, expressed in the face frame
                    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
                    corners = corners[np.isclose(corners[:, i], sign * h[i])]
                    local = tf.apply(tf.inverse(F), tf.apply(prim.frame, corners))[:, :2]
                    poly = Polygon(local).convex_hull
                    name = f"{k}:{'+' if sign > 0 else '-'}{axis}"
                    out.append(Surface(name, "support", F, Region2D(poly), spec={"name": name}))
        elif prim.kind == "cylinder":
            a = np.linspace(0, 2 * np.pi, CIRCLE_SEGMENTS, endpoint=False)
            disc = Polygon(np.column_stack([prim.radius * np.cos(a), prim.radius * np.sin(a)]))
            for sign in (1.0, -1.0):
                n = np.array([0.0, 0.0, sign])
                F = prim.frame @ _frame_for_normal(n, n * prim.height / 2)
                # the cap seen from its own frame: a disc (mirrored for -z, still a disc)
                name = f"{k}:{'+' if sign > 0 else '-'}z"
                out.append(Surface(name, "support", F, Region2D(disc), spec={"name": name}))
        elif prim.kind == "mesh":
            out.extend(_mesh_surfaces(k, prim))
    return out


def _mesh_surfaces(k: int, prim: Primitive) -> list[Surface]:
    m = prim.mesh
    groups = []
    in_facet = np.zeros(len(m.faces), bool)
    for idx, n, a in zip(m.facets, m.facets_normal, m.facets_area):
        in_facet[idx] = True
        groups.append((np.asarray(idx), np.asarray(n, float), float(a)))
    areas = m.area_faces
    for i in np.flatnonzero(~in_facet):
        groups.append((np.array([i]), np.asarray(m.face_normals[i], float), float(areas[i])))
    groups = [g for g in groups if g[2] > TOL.face_area]
    groups.sort(key=lambda g: (-round(g[2], 12), int(g[0].min())))
    out = []
    for j, (idx, n, _) in enumerate(groups):
        tris = m.vertices[m.faces[idx]]  # (t, 3, 3)
        origin = tris.reshape(-1, 3).mean(axis=0)
        F_local = _frame_for_normal(n, origin)
        inv = tf.inverse(F_local)
        polys = [Polygon(tf.apply(inv, t)[:, :2]) for t in tris]
        poly = unary_union([p for p in polys if p.area > 0])
        if poly.geom_type != "Polygon":
            poly = poly.convex_hull
        name = f"{k}:f{j}"
        out.append(Surface(name, "support", prim.frame @ F_local, Region2D(poly), spec={"name": name}))
    return out
