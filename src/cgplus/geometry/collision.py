"""Signed distance between convex primitives (coal), and a broad phase on AABBs.

Signed distance is negative when the shapes penetrate (its magnitude is the
penetration depth, found by coal's EPA), as in paper eq. (1).
"""

from __future__ import annotations

import coal
import numpy as np

from .primitives import Primitive

_AXES = np.vstack([np.eye(3), -np.eye(3)])


def _coal_transform(T: np.ndarray) -> "coal.Transform3s":
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


class DistanceQuery:
    """Reusable coal request/result (cheap to call many times; not thread-safe, make one per thread)."""

    def __init__(self):
        self.request = coal.DistanceRequest()
        self.request.enable_signed_distance = True
        self.result = coal.DistanceResult()

    def __call__(self, a: Primitive, Ta: np.ndarray, b: Primitive, Tb: np.ndarray) -> float:
        """Signed distance between primitive ``a`` at world pose ``Ta`` and ``b`` at ``Tb``."""
        self.result.clear()
        return float(
            coal.distance(a.collision_geometry, _coal_transform(Ta), b.collision_geometry, _coal_transform(Tb),
                          self.request, self.result)
        )


def aabb(prim: Primitive, T_world_prim: np.ndarray) -> np.ndarray:
    """World axis-aligned box ``(2, 3)`` [min; max] of a primitive at ``T_world_prim`` (exact)."""
    R = T_world_prim[:3, :3]
    s = prim.support(_AXES @ R)  # support along world axes expressed in the primitive frame
    t = T_world_prim[:3, 3]
    return np.vstack([t - s[3:], t + s[:3]])


def aabbs_overlap(boxes: np.ndarray, box: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Mask ``(n,)`` of the boxes ``(n, 2, 3)`` that overlap ``box`` (2, 3) grown by ``margin``."""
    return np.all((boxes[:, 0] <= box[1] + margin) & (boxes[:, 1] >= box[0] - margin), axis=1)
