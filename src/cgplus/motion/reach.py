"""Where the arm can reach: support regions clipped to the robot's workspace (issue 14, item 7).

The narrow hook between motion and the planners: :func:`reachable_scene`
returns a copy of the scene whose fixtures' support surfaces keep only the
part a top-down grasp can reach from some base station. Goal synthesis and
task planning run on it unchanged, so goal poses and swap poses land where a
grasp can reach; the plan is then valid in the real scene too (its regions
are larger).

The workspace at a surface's height is a disc about each station, its radius
found by bisection with inverse kinematics along :data:`RAYS` directions.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from shapely.geometry import MultiPolygon, Point, Polygon
from shapely.ops import unary_union

from ..geometry import transforms as tf
from ..geometry.regions import Region2D
from ..graph import ContactGraph
from ..robot import RobotSpec
from .ik import InverseKinematics

RAYS = 8
R_MIN, R_MAX = 0.25, 1.2
TOOL_ABOVE = 0.1
"""m: the tool origin above a surface when it grasps a small object on it from above."""
MARGIN = 0.03
"""m: the reach kept short of the measured one (the arm also has to get there)."""


def _down(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    """Tool pose pointing straight down at ``(x, y, z)``, fingers along ``yaw``."""
    T = tf.planar(x, y, yaw) @ tf.from_rpy([0, 0, 0], [np.pi, 0.0, 0.0])
    T[2, 3] = z
    return T


def reach_radius(ik: InverseKinematics, base: np.ndarray, z: float, rng: np.random.Generator) -> float:
    """Smallest over :data:`RAYS` directions of the largest horizontal reach (m) of a top-down tool at height ``z``."""
    c = base[:3, 3]
    seeds = [ik.robot.home, ik.random_seed(rng)]
    radii = []
    for k in range(RAYS):
        th = 2 * np.pi * k / RAYS
        u = np.array([np.cos(th), np.sin(th)])

        def ok(r: float, u=u, th=th) -> bool:
            T = _down(c[0] + r * u[0], c[1] + r * u[1], z, th)
            return any(ik.solve(T, base, s) is not None for s in seeds)

        lo, hi = R_MIN, R_MAX
        if not ok(lo):
            radii.append(0.0)
            continue
        for _ in range(5):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        radii.append(lo)
    return max(0.0, float(np.median(radii)) - MARGIN)


def _largest(shape) -> Polygon | None:
    if shape.is_empty:
        return None
    parts = list(shape.geoms) if isinstance(shape, MultiPolygon) else [shape]
    parts = [p for p in parts if isinstance(p, Polygon) and p.area > 1e-6]
    if not parts:
        return None
    return Polygon(max(parts, key=lambda p: p.area).exterior)


def reachable_scene(g: ContactGraph, robot: RobotSpec, seed: int = 0) -> ContactGraph:
    """A copy of ``g`` whose fixtures' support surfaces are clipped to the arm's reach (see the module docstring)."""
    ik = InverseKinematics(robot)
    rng = np.random.default_rng(seed)
    nodes = dict(g.nodes)
    cache: dict[tuple[int, float], float] = {}
    for o, node in g.nodes.items():
        if node.movable or not node.surfaces:
            continue
        changed = []
        for s in node.surfaces:
            if s.is_contain or s.region.unbounded:
                changed.append(s)
                continue
            T = g.pose[o] @ s.frame
            if abs(T[2, 2] - 1.0) > 1e-6:  # not horizontal
                changed.append(s)
                continue
            z = T[2, 3] + TOOL_ABOVE
            discs = []
            for k, base in enumerate(robot.bases):
                key = (k, round(z, 3))
                if key not in cache:
                    cache[key] = reach_radius(ik, base, z, rng)
                r = cache[key]
                if r <= 0:
                    continue
                # the disc in the surface frame's xy plane
                c = (tf.inverse(T) @ np.append(base[:3, 3], 1.0))[:2]
                discs.append(Point(c).buffer(r, 48).difference(Point(c).buffer(R_MIN, 24)))
            clipped = _largest(s.region.polygon.intersection(unary_union(discs))) if discs else None
            changed.append(s if clipped is None else replace(s, region=Region2D(clipped)))
        nodes[o] = replace(node, surfaces=tuple(changed))
    out = g.copy()
    out.nodes = nodes
    out._table = None
    out._aabbs = None
    return out
