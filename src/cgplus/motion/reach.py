"""Where the arm can reach: support regions clipped to the robot's workspace.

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
import shapely
from shapely.geometry import MultiPoint, Point, Polygon
from shapely.ops import unary_union

from ..geometry import transforms as tf
from ..geometry.regions import Region2D
from ..graph import ContactGraph
from ..robot import RobotSpec
from ..utils import rng as make_rng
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
    parts = list(shape.geoms) if hasattr(shape, "geoms") else [shape]
    parts = [p for p in parts if isinstance(p, Polygon) and p.area > 1e-6]
    if not parts:
        return None
    return Polygon(max(parts, key=lambda p: p.area).exterior)


KEEP = 0.01
"""m: the footprint of an object already on a surface is kept this much wider in the reachable copy."""


def _footprint(g: ContactGraph, obj: str, T_surface: np.ndarray) -> Polygon:
    """The xy hull of ``obj``'s subtree in the surface frame ``T_surface`` (world), widened by :data:`KEEP`."""
    Ti = tf.inverse(T_surface)
    pts = []
    for d in g.subtree(obj):
        for p in g.nodes[d].primitives:
            pts.append(tf.apply(Ti @ g.pose[d] @ p.frame, p.points)[:, :2])
    return MultiPoint(np.vstack(pts)).convex_hull.buffer(KEEP, 8)


def _keep(clipped: Polygon, footprints: list[Polygon]) -> Polygon:
    """``clipped`` with each footprint joined to it by a strip (one polygon: a region is connected)."""
    shapes = [clipped]
    for fp in footprints:
        if fp.within(clipped):
            continue
        shapes.append(fp)
        line = shapely.shortest_line(clipped, fp)
        if line is not None and line.length > 0:
            shapes.append(line.buffer(KEEP, 4))
    return unary_union(shapes)


def _cut(region: Polygon, disc: Polygon, keep: list[Polygon]) -> Polygon | None:
    """``region`` less ``disc`` (opened to the outside by a strip, so that no hole is left); None if it cannot be."""
    if not region.intersects(disc) or any(fp.intersects(disc) for fp in keep):
        return None
    cut = region.difference(disc)
    if isinstance(cut, Polygon) and cut.interiors:
        line = shapely.shortest_line(disc.exterior, region.exterior)
        cut = region.difference(unary_union([disc, line.buffer(0.005, 4)]))
    out = _largest(cut)
    return out if out is not None and not out.interiors else None


def reachable_scene(
    g: ContactGraph, robot: RobotSpec, seed: int = 0, excluded: tuple = (), cache: dict | None = None
) -> ContactGraph:
    """A copy of ``g`` whose fixtures' support surfaces are clipped to the arm's reach (see the module docstring).

    The footprint of every object already standing on a clipped surface is
    kept (joined to the reachable part by a strip), so the copy's initial
    scene is valid exactly when ``g`` is: reach guides where things are put,
    it never refuses a scene. ``excluded``: :class:`cgplus.constraints.ExcludedRegion`
    discs cut out of the surfaces they lie on (support or contain), where no
    object of the initial scene stands. ``cache``: reach radii to reuse between calls.
    """
    ik = None
    rng = make_rng(seed)
    nodes = dict(g.nodes)
    cache = {} if cache is None else cache
    for o, node in g.nodes.items():
        if node.movable or not node.surfaces:
            continue
        changed = []
        for s in node.surfaces:
            T = g.pose[o] @ s.frame
            region = s.region
            if region.unbounded or abs(T[2, 2] - 1.0) > 1e-6:  # the ground, or not horizontal
                changed.append(s)
                continue
            keep = [_footprint(g, c, T) for c in g.children_on(o, s.name)]
            poly = region.polygon
            if not s.is_contain:
                z = T[2, 3] + TOOL_ABOVE
                discs = []
                for k, base in enumerate(robot.bases):
                    key = (k, round(z, 3))
                    if key not in cache:
                        ik = ik or InverseKinematics(robot)
                        cache[key] = reach_radius(ik, base, z, rng)
                    r = cache[key]
                    if r <= 0:
                        continue
                    # the disc in the surface frame's xy plane
                    c = (tf.inverse(T) @ np.append(base[:3, 3], 1.0))[:2]
                    discs.append(Point(c).buffer(r, 48).difference(Point(c).buffer(R_MIN, 24)))
                clipped = _largest(poly.intersection(unary_union(discs))) if discs else None
                if clipped is not None:  # else nothing is reachable: the real region stays, the executor tells
                    joined = _largest(poly.intersection(_keep(clipped, keep)))
                    poly = joined if joined is not None else poly
            for ex in excluded:
                x = tf.apply(tf.inverse(T), np.asarray(ex.center, float)[None])[0]
                if abs(x[2]) > 0.25 or not poly.contains(Point(x[:2])):
                    continue
                cut = _cut(poly, Point(x[:2]).buffer(ex.radius, 24), keep)
                poly = cut if cut is not None else poly
            changed.append(s if poly is region.polygon else replace(s, region=Region2D(poly)))
        nodes[o] = replace(node, surfaces=tuple(changed))
    out = g.copy()
    out.nodes = nodes
    return out
