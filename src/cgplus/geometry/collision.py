"""Signed distance between convex primitives (coal), and exact AABBs of primitives.

Signed distance is negative when the shapes penetrate (its magnitude is the
penetration depth, found by coal's EPA), as in paper eq. (1).
"""

from __future__ import annotations

import numpy as np

from .primitives import Primitive

_AXES = np.vstack([np.eye(3), -np.eye(3)])


class DistanceQuery:
    """Reusable coal request/result (cheap to call many times; not thread-safe, make one per thread).

    coal is imported on the first query, not before: a plan whose boxes never
    overlap (a stack of plates) never pays for loading it.
    """

    def __init__(self):
        self._coal = None
        self.calls = 0
        """Queries answered so far (a work counter: deterministic for a seed, unlike a time)."""

    def _setup(self):
        import coal

        self._coal = coal
        self.request = coal.DistanceRequest()
        self.request.enable_signed_distance = True
        self.result = coal.DistanceResult()

    def __call__(self, a: Primitive, Ta: np.ndarray, b: Primitive, Tb: np.ndarray) -> float:
        """Signed distance between primitive ``a`` at world pose ``Ta`` and ``b`` at ``Tb``."""
        self.calls += 1
        d = None
        if a.kind == "cylinder" and b.kind == "cylinder":
            d = _parallel_cylinders(a, Ta, b, Tb)
        elif a.kind == "cylinder" and b.kind == "box":
            d = _cylinder_box(a, Ta, b, Tb)
        elif a.kind == "box" and b.kind == "cylinder":
            d = _cylinder_box(b, Tb, a, Ta)
        if d is not None:
            return d
        if self._coal is None:
            self._setup()
        coal = self._coal
        self.result.clear()
        return float(
            coal.distance(
                a.collision_geometry,
                coal.Transform3s(np.ascontiguousarray(Ta[:3, :3]), np.ascontiguousarray(Ta[:3, 3])),
                b.collision_geometry,
                coal.Transform3s(np.ascontiguousarray(Tb[:3, :3]), np.ascontiguousarray(Tb[:3, 3])),
                self.request,
                self.result,
            )
        )


_PARALLEL = 1.0 - 1e-12


def _parallel_cylinders(a: Primitive, Ta: np.ndarray, b: Primitive, Tb: np.ndarray) -> float | None:
    """Exact signed distance of two cylinders with parallel axes, else ``None`` (then coal decides).

    Their Minkowski difference is a cylinder of radius ``ra + rb`` and height
    ``ha + hb`` about the same axis, centred at ``ca - cb``: the distance is
    that of the origin to it, negative inside (the penetration depth, as
    coal's EPA gives it). Stacked and neighbouring plates, the common case,
    never load coal.
    """
    u, v = Ta[:3, 2], Tb[:3, 2]
    if abs(float(u @ v)) < _PARALLEL:
        return None
    d = Tb[:3, 3] - Ta[:3, 3]
    z = abs(float(d @ u))
    rho = float(np.linalg.norm(d - (d @ u) * u))
    R, H = a.radius + b.radius, (a.height + b.height) / 2.0
    dr, dz = rho - R, z - H
    if dr <= 0.0 and dz <= 0.0:
        return max(dr, dz)
    return float(np.hypot(max(dr, 0.0), max(dz, 0.0)))


def _cylinder_box(c: Primitive, Tc: np.ndarray, b: Primitive, Tb: np.ndarray) -> float | None:
    """Exact signed distance of a cylinder and a box with a face normal along its axis, else ``None``.

    In the box frame their Minkowski difference is a prism: the box's
    rectangle rounded by the cylinder's radius, of height ``hz + h / 2``
    either side; the distance of the origin to it is that of the rounded
    rectangle in the plane combined with the gap along the axis.
    """
    u = Tc[:3, 2]
    R = Tb[:3, :3]
    if abs(float(u @ R[:, 2])) < _PARALLEL:
        return None
    p = R.T @ (Tc[:3, 3] - Tb[:3, 3])
    hx, hy, hz = np.asarray(b.size, float) / 2.0
    qx, qy = abs(p[0]) - hx, abs(p[1]) - hy
    d2 = float(np.hypot(max(qx, 0.0), max(qy, 0.0))) + min(max(qx, qy), 0.0) - c.radius
    dz = abs(float(p[2])) - (hz + c.height / 2.0)
    if d2 <= 0.0 and dz <= 0.0:
        return max(d2, dz)
    return float(np.hypot(max(d2, 0.0), max(dz, 0.0)))


def aabb(prim: Primitive, T_world_prim: np.ndarray) -> np.ndarray:
    """World axis-aligned box ``(2, 3)`` [min; max] of a primitive at ``T_world_prim`` (exact)."""
    R = T_world_prim[:3, :3]
    s = prim.support(_AXES @ R)  # support along world axes expressed in the primitive frame
    t = T_world_prim[:3, 3]
    return np.vstack([t - s[3:], t + s[:3]])


def aabbs_overlap(boxes: np.ndarray, box: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Mask ``(n,)`` of the boxes ``(n, 2, 3)`` that overlap ``box`` (2, 3) grown by ``margin``."""
    return np.all((boxes[:, 0] <= box[1] + margin) & (boxes[:, 1] >= box[0] - margin), axis=1)


class PrimitiveBatch:
    """Many primitives' shape parameters as arrays, for vectorised AABBs (:meth:`aabbs`).

    Parameters
    ----------
    prims : sequence of Primitive
    """

    def __init__(self, prims):
        self.prims = list(prims)
        n = len(self.prims)
        self.kind = np.array([p.kind for p in self.prims])
        self.half = np.zeros((n, 3))
        self.radius = np.zeros(n)
        self.height = np.zeros(n)
        for i, p in enumerate(self.prims):
            if p.kind == "box":
                self.half[i] = np.asarray(p.size) / 2.0
            else:
                self.radius[i], self.height[i] = p.radius, p.height

    def aabbs(self, M: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """World boxes ``(k, 2, 3)`` of primitives ``rows`` (default all) at world poses ``M`` (k, 4, 4); exact."""
        if rows is None:
            rows = np.arange(len(self.prims))
        kind, half, radius, height = self.kind[rows], self.half[rows], self.radius[rows], self.height[rows]
        R = M[:, :3, :3]
        c = M[:, :3, 3]
        ext = np.einsum("nij,nj->ni", np.abs(R), half)  # boxes (zero for the others)
        a = R[:, :, 2]  # each primitive's z axis in the world
        rad = radius[:, None] * np.sqrt(np.clip(1.0 - a * a, 0.0, 1.0))
        cyl = kind == "cylinder"
        ext[cyl] = (height[cyl, None] / 2.0) * np.abs(a[cyl]) + rad[cyl]
        sph = kind == "sphere"
        ext[sph] = radius[sph, None]
        lo, hi = c - ext, c + ext
        cone = np.flatnonzero(kind == "cone")
        if len(cone):
            hh = height[cone, None] / 2.0
            apex = c[cone] + hh * a[cone]
            base = c[cone] - hh * a[cone]
            lo[cone] = np.minimum(apex, base - rad[cone])
            hi[cone] = np.maximum(apex, base + rad[cone])
        for k in np.flatnonzero(kind == "mesh"):
            lo[k], hi[k] = aabb(self.prims[rows[k]], M[k])
        return np.stack([lo, hi], axis=1)
