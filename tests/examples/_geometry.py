"""Independent geometry of scene documents, for checking the built-in examples.

Deliberately written with numpy and shapely only, straight from formats.md,
so that the examples are checked without trusting cgplus's own loader or
geometry code. Supports the primitives the examples use: box, cylinder, cone.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import MultiPoint, Polygon
from shapely.ops import polylabel

CIRCLE_POINTS = 128


def quat_matrix(q) -> np.ndarray:
    """(3, 3) rotation of the unit quaternion ``q = [qx, qy, qz, qw]``."""
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def pose_matrix(pose: dict | None) -> np.ndarray:
    """(4, 4) transform of a pose document (identity when absent)."""
    T = np.eye(4)
    if pose:
        T[:3, 3] = pose.get("xyz", [0.0, 0.0, 0.0])
        if "quat" in pose:
            T[:3, :3] = quat_matrix(pose["quat"])
        assert "rpy" not in pose, "the examples write quaternions only"
    return T


class SceneGeometry:
    """World transforms, primitives and tree of a ``cgplus-scene/1`` document."""

    def __init__(self, doc: dict):
        self.doc = doc
        self.objects = {o["id"]: o for o in doc["objects"]}
        self.T = {k: pose_matrix(o.get("pose")) for k, o in self.objects.items()}

    def parent(self, obj_id: str) -> str:
        return self.objects[obj_id]["parent"]

    def ancestors(self, obj_id: str) -> list[str]:
        out, p = [], self.parent(obj_id)
        while p != "scene":
            out.append(p)
            p = self.parent(p)
        return out

    def descendants(self, obj_id: str) -> list[str]:
        return [k for k in self.objects if obj_id in self.ancestors(k)]

    def children(self, obj_id: str) -> list[str]:
        return [k for k in self.objects if self.parent(k) == obj_id]

    def primitives(self, obj_id: str) -> list[tuple[dict, np.ndarray]]:
        """``(primitive, T_world_primitive)`` for each primitive of the object."""
        T = self.T[obj_id]
        return [(p, T @ pose_matrix(p.get("pose"))) for p in self.objects[obj_id]["geometry"]]

    def surface(self, obj_id: str, name: str) -> dict:
        surfaces = self.objects[obj_id]["surfaces"]
        assert isinstance(surfaces, list), f"{obj_id} has no explicit surfaces"
        (s,) = [s for s in surfaces if s["name"] == name]
        return s

    def support_plane(self, obj_id: str, name: str) -> tuple[float, Polygon]:
        """World height and world polygon of a surface (a contain floor counts)."""
        s = self.surface(obj_id, name)
        if s["type"] == "contain":
            lo, hi = s["box"]["min"], s["box"]["max"]
            z = lo[2]
            pts = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
        else:
            z, pts = s["z"], s["polygon"]
        T = self.T[obj_id]
        assert abs(T[2, 2] - 1.0) < 1e-9, "parents of the examples are upright"
        world = [(T @ [x, y, z, 1.0])[:3] for x, y in pts]
        return float(world[0][2]), Polygon([(p[0], p[1]) for p in world])

    def mass_and_com(self, obj_id: str) -> tuple[float, np.ndarray]:
        """Default mass (density 500 kg/m3) and world centre of mass of one object."""
        masses, centres = [], []
        for prim, T in self.primitives(obj_id):
            v, c = volume_and_centroid(prim)
            masses.append(500.0 * v)
            centres.append((T @ np.append(c, 1.0))[:3])
        m = float(sum(masses))
        return m, np.average(centres, axis=0, weights=masses)

    def subtree_com(self, obj_id: str) -> np.ndarray:
        """World centre of mass of the object with all its descendants."""
        parts = [self.mass_and_com(k) for k in [obj_id, *self.descendants(obj_id)]]
        return np.average([c for _, c in parts], axis=0, weights=[m for m, _ in parts])


def volume_and_centroid(prim: dict) -> tuple[float, np.ndarray]:
    """Volume and centroid (primitive frame) of a primitive."""
    kind = prim["type"]
    if kind == "box":
        return float(np.prod(prim["size"])), np.zeros(3)
    r, h = prim["radius"], prim["height"]
    if kind == "cylinder":
        return math.pi * r * r * h, np.zeros(3)
    if kind == "cone":  # centroid a quarter of the height above the base
        return math.pi * r * r * h / 3.0, np.array([0.0, 0.0, -h / 4.0])
    raise AssertionError(f"unexpected primitive {kind}")


def aabb(prim: dict, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact axis-aligned bounds of a primitive under transform ``T``."""
    R, c = T[:3, :3], T[:3, 3]
    kind = prim["type"]
    if kind == "box":
        half = 0.5 * np.abs(R) @ np.asarray(prim["size"], float)
        return c - half, c + half
    r, h = prim["radius"], prim["height"]
    axis = R[:, 2]
    disc = r * np.sqrt(np.clip(1.0 - axis**2, 0.0, None))  # half-extent of a cap circle
    if kind == "cylinder":
        half = np.abs(axis) * h / 2.0 + disc
        return c - half, c + half
    if kind == "cone":
        base, apex = c - axis * h / 2.0, c + axis * h / 2.0
        return np.minimum(base - disc, apex), np.maximum(base + disc, apex)
    raise AssertionError(f"unexpected primitive {kind}")


def lowest_z(prim: dict, T: np.ndarray) -> float:
    """Lowest world height of a primitive."""
    return float(aabb(prim, T)[0][2])


def _circle(n: int = CIRCLE_POINTS) -> np.ndarray:
    """Unit circle polygon *circumscribing* the circle: shadows never shrink."""
    t = 2 * np.pi * np.arange(n) / n
    return np.stack([np.cos(t), np.sin(t)], axis=1) / math.cos(math.pi / n)


def hull_points(prim: dict, T: np.ndarray) -> np.ndarray:
    """(k, 3) world points whose convex hull contains the primitive."""
    kind = prim["type"]
    if kind == "box":
        s = np.asarray(prim["size"], float) / 2.0
        local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
    else:
        r, h = prim["radius"], prim["height"]
        ring = np.column_stack([r * _circle(), np.zeros(CIRCLE_POINTS)])
        bottom = ring + [0.0, 0.0, -h / 2.0]
        top = ring + [0.0, 0.0, h / 2.0] if kind == "cylinder" else np.array([[0.0, 0.0, h / 2.0]])
        local = np.vstack([bottom, top])
    return local @ T[:3, :3].T + T[:3, 3]


def shadow(prim: dict, T: np.ndarray) -> Polygon:
    """Vertical projection of a primitive onto the xy plane (a convex polygon)."""
    return MultiPoint(hull_points(prim, T)[:, :2]).convex_hull


def gaps(a: tuple[dict, np.ndarray], b: tuple[dict, np.ndarray]) -> tuple[float, float]:
    """Height gap and shadow gap of two primitives ``(primitive, T_world)``.

    The height gap is negative when the height ranges overlap; the shadow gap
    is the distance between the vertical projections, or minus the radius of
    (nearly) the largest disc in their overlap when they overlap. Two convex
    primitives can only meet where both overlap, so ``max(height gap, shadow
    gap) >= 0`` proves that they do not penetrate.
    """
    (lo_a, hi_a), (lo_b, hi_b) = aabb(*a), aabb(*b)
    z_gap = float(max(lo_b[2] - hi_a[2], lo_a[2] - hi_b[2]))
    box_gap = float(np.max(np.maximum(lo_b - hi_a, lo_a - hi_b)[:2]))
    if box_gap > 0.05:  # far apart sideways: the bounds settle it
        return z_gap, box_gap
    sa, sb = shadow(*a), shadow(*b)
    xy = float(sa.distance(sb))
    if xy == 0.0:
        overlap = sa.intersection(sb)
        xy = 0.0 if overlap.area < 1e-12 else -inradius(overlap)
    return z_gap, xy


def inradius(region) -> float:
    """Radius of (nearly) the largest disc inside a region; 0 when it has no area."""
    if region.is_empty or region.area < 1e-12:
        return 0.0
    if hasattr(region, "geoms"):
        return max(inradius(part) for part in region.geoms)
    centre = polylabel(region, tolerance=1e-5)
    return float(region.boundary.distance(centre))


def to_frame(T_frame: np.ndarray, T: np.ndarray) -> np.ndarray:
    """``T`` expressed in the frame ``T_frame``."""
    return np.linalg.inv(T_frame) @ T
