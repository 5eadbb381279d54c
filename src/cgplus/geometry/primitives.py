"""Geometry primitives of formats.md: box, cylinder, sphere, cone, mesh.

Each primitive is convex for collision purposes (a mesh collides as its convex
hull) and is described in its own frame, centred on it. The analytic support
function :meth:`Primitive.support` gives exact extents along any direction, so
lowest points, bounding boxes and containment are exact for the analytic
shapes; :meth:`Primitive.points` samples the boundary (circles with
``CIRCLE_SEGMENTS`` points) for contact footprints.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..tolerances import TOL
from . import transforms as tf

CIRCLE_SEGMENTS = 64


def _circle(radius: float, z: float, n: int = CIRCLE_SEGMENTS) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


@dataclass(frozen=True, eq=False)
class Face:
    """A flat face of a primitive: outward ``normal`` (3,) in the primitive frame, ``area`` m2."""

    normal: np.ndarray
    area: float
    name: str


@dataclass(frozen=True, eq=False)
class Primitive:
    """One convex piece of an object's geometry.

    Parameters
    ----------
    kind : str
        One of ``box, cylinder, sphere, cone, mesh``.
    frame : (4, 4) float
        Pose of the primitive in its object's frame.
    size : (3,) float
        Box full extents; ignored for other kinds.
    radius, height : float
        Cylinder, cone (axis z, from -height/2 to +height/2) and sphere.
    mesh : trimesh.Trimesh, optional
        The (scaled) mesh of a ``mesh`` primitive, in the primitive frame.
    source : dict
        What the file said (``path``, ``scale``), written back on save.
    """

    kind: str
    frame: np.ndarray = field(default_factory=lambda: np.eye(4))
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    height: float = 0.0
    mesh: object = None
    source: dict = field(default_factory=dict)

    # -- shape -------------------------------------------------------------------
    @cached_property
    def hull(self):
        """Convex hull of a mesh primitive (trimesh), else ``None``."""
        if self.kind != "mesh":
            return None
        return self.mesh.convex_hull

    @cached_property
    def points(self) -> np.ndarray:
        """Boundary samples ``(n, 3)`` in the primitive frame (hull vertices for convex shapes)."""
        if self.kind == "box":
            h = np.asarray(self.size) / 2.0
            signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
            return signs * h
        if self.kind == "cylinder":
            return np.vstack([_circle(self.radius, -self.height / 2), _circle(self.radius, self.height / 2)])
        if self.kind == "cone":
            return np.vstack([_circle(self.radius, -self.height / 2), [[0.0, 0.0, self.height / 2]]])
        if self.kind == "sphere":
            import trimesh

            return trimesh.creation.icosphere(subdivisions=2, radius=self.radius).vertices.copy()
        return np.asarray(self.hull.vertices, float)

    def support(self, directions: np.ndarray) -> np.ndarray:
        """Support function: ``max_x d . x`` over the primitive for each row of ``directions`` (m, 3).

        Exact for the analytic shapes; hull vertices for meshes.
        """
        d = np.atleast_2d(np.asarray(directions, float))
        if self.kind == "box":
            return np.abs(d) @ (np.asarray(self.size) / 2.0)
        if self.kind == "sphere":
            return self.radius * np.linalg.norm(d, axis=1)
        if self.kind == "cylinder":
            return self.height / 2 * np.abs(d[:, 2]) + self.radius * np.hypot(d[:, 0], d[:, 1])
        if self.kind == "cone":
            apex = self.height / 2 * d[:, 2]
            base = -self.height / 2 * d[:, 2] + self.radius * np.hypot(d[:, 0], d[:, 1])
            return np.maximum(apex, base)
        return (d @ self.points.T).max(axis=1)

    def support_point(self, direction: np.ndarray) -> np.ndarray:
        """A point of the primitive attaining the support along ``direction`` (3,)."""
        d = np.asarray(direction, float)
        if self.kind == "sphere":
            return self.radius * d / np.linalg.norm(d)
        if self.kind == "cylinder" or self.kind == "cone":
            rho = np.hypot(d[0], d[1])
            rim = np.zeros(3) if rho < 1e-12 else np.array([d[0], d[1], 0.0]) / rho * self.radius
            if self.kind == "cylinder":
                return rim + [0.0, 0.0, np.copysign(self.height / 2, d[2]) if abs(d[2]) > 1e-12 else 0.0]
            apex = np.array([0.0, 0.0, self.height / 2])
            base = rim + [0.0, 0.0, -self.height / 2]
            return apex if d @ apex >= d @ base else base
        return self.points[int(np.argmax(self.points @ d))]

    # -- mass --------------------------------------------------------------------
    @cached_property
    def volume(self) -> float:
        """Volume in m3 (a mesh's own if watertight, else its hull's)."""
        if self.kind == "box":
            return float(np.prod(self.size))
        if self.kind == "cylinder":
            return float(np.pi * self.radius**2 * self.height)
        if self.kind == "cone":
            return float(np.pi * self.radius**2 * self.height / 3.0)
        if self.kind == "sphere":
            return float(4.0 / 3.0 * np.pi * self.radius**3)
        m = self.mesh if self.mesh.is_watertight else self.hull
        return float(abs(m.volume))

    @cached_property
    def centroid(self) -> np.ndarray:
        """Volume centroid (3,) in the primitive frame."""
        if self.kind == "cone":
            return np.array([0.0, 0.0, -self.height / 4.0])
        if self.kind == "mesh":
            m = self.mesh if self.mesh.is_watertight else self.hull
            return np.asarray(m.center_mass, float)
        return np.zeros(3)

    # -- faces -------------------------------------------------------------------
    @cached_property
    def faces(self) -> tuple[Face, ...]:
        """Flat faces a body can rest on or support others with (primitive frame).

        Box: six faces ``+x .. -z``; cylinder: the caps ``+z, -z``; cone: its base
        ``-z``; mesh: its convex hull's facets over 1 cm2, ``f0, f1, ...`` by
        decreasing area; sphere: none.
        """
        if self.kind == "box":
            sx, sy, sz = self.size
            areas = {"x": sy * sz, "y": sx * sz, "z": sx * sy}
            out = []
            for axis, i in (("x", 0), ("y", 1), ("z", 2)):
                for sign in ("+", "-"):
                    n = np.zeros(3)
                    n[i] = 1.0 if sign == "+" else -1.0
                    out.append(Face(n, float(areas[axis]), f"{sign}{axis}"))
            return tuple(out)
        if self.kind == "cylinder":
            a = float(np.pi * self.radius**2)
            return (Face(np.array([0, 0, 1.0]), a, "+z"), Face(np.array([0, 0, -1.0]), a, "-z"))
        if self.kind == "cone":
            return (Face(np.array([0, 0, -1.0]), float(np.pi * self.radius**2), "-z"),)
        if self.kind == "sphere":
            return ()
        return tuple(Face(n, a, f"f{i}") for i, (n, a) in enumerate(hull_facets(self.hull)))

    @cached_property
    def collision_geometry(self):
        """The coal shape of this primitive (convex hull for meshes)."""
        import coal

        if self.kind == "box":
            return coal.Box(*map(float, self.size))
        if self.kind == "cylinder":
            return coal.Cylinder(self.radius, self.height)
        if self.kind == "cone":
            return coal.Cone(self.radius, self.height)
        if self.kind == "sphere":
            return coal.Sphere(self.radius)
        verts = coal.StdVec_Vec3s()
        for p in np.asarray(self.hull.vertices, float):
            verts.append(p)
        return coal.Convex.convexHull(verts, False, None)


def hull_facets(hull) -> list[tuple[np.ndarray, float]]:
    """Flat faces of a convex hull mesh: (outward normal, area), area > 1 cm2, largest first.

    Coplanar adjacent triangles are merged (trimesh's ``facets``); single
    triangles not in any facet count on their own.
    """
    normals = np.asarray(hull.face_normals)
    areas = np.asarray(hull.area_faces)
    out = []
    in_facet = np.zeros(len(areas), bool)
    for idx, n, a in zip(hull.facets, hull.facets_normal, hull.facets_area):
        in_facet[idx] = True
        out.append((np.asarray(n, float), float(a), int(np.min(idx))))
    for i in np.flatnonzero(~in_facet):
        out.append((normals[i].astype(float), float(areas[i]), int(i)))
    out = [o for o in out if o[1] > TOL.face_area]
    out.sort(key=lambda o: (-round(o[1], 12), o[2]))
    return [(n, a) for n, a, _ in out]


def box(size, frame=None) -> Primitive:
    """A box of full extents ``size`` (3,)."""
    return Primitive("box", tf.IDENTITY.copy() if frame is None else frame, size=np.asarray(size, float))


def cylinder(radius: float, height: float, frame=None) -> Primitive:
    """A cylinder along z."""
    return Primitive(
        "cylinder", tf.IDENTITY.copy() if frame is None else frame, radius=float(radius), height=float(height)
    )


def cone(radius: float, height: float, frame=None) -> Primitive:
    """A cone along z, base at -height/2."""
    return Primitive("cone", tf.IDENTITY.copy() if frame is None else frame, radius=float(radius), height=float(height))


def sphere(radius: float, frame=None) -> Primitive:
    """A sphere."""
    return Primitive("sphere", tf.IDENTITY.copy() if frame is None else frame, radius=float(radius))


def mesh(trimesh_mesh, frame=None, source: dict | None = None) -> Primitive:
    """A mesh primitive (collides as its convex hull)."""
    return Primitive(
        "mesh", tf.IDENTITY.copy() if frame is None else frame, mesh=trimesh_mesh, source=dict(source or {})
    )
