"""2D supporting regions with a signed distance field (paper section II-B).

A region :math:`\\Omega` is a shapely polygon in its surface frame; its field
:math:`\\phi(x)` is negative inside, positive outside, and its magnitude is
the Euclidean distance to the boundary :math:`\\partial\\Omega`.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon


class Region2D:
    """A supporting region: ``polygon`` (shapely) or ``None`` for the unbounded ground.

    >>> r = Region2D(Polygon([(0, 0), (1, 0), (1, 1), (0, 1)]))
    >>> [round(float(v), 3) for v in r.sdf(np.array([[0.5, 0.5], [2.0, 0.5]]))]
    [-0.5, 1.0]
    """

    __slots__ = ("_polygon", "_points", "_boundary")

    def __init__(self, polygon: Polygon | None, *, points=None):
        """``polygon``, or the ``points`` of its ring: a file's surfaces become shapely polygons when first used."""
        self._polygon = polygon
        self._points = points if polygon is None else None
        self._boundary = None
        if polygon is not None:
            self._prepare()

    def _prepare(self) -> None:
        self._boundary = self._polygon.exterior
        shapely.prepare(self._polygon)

    @property
    def polygon(self) -> Polygon | None:
        """The shapely polygon (``None`` for the ground), built on first use from ``points``."""
        if self._polygon is None and self._points is not None:
            self._polygon = Polygon(self._points)
            self._points = None
            self._prepare()
        return self._polygon

    @property
    def unbounded(self) -> bool:
        return self._polygon is None and self._points is None

    @property
    def area(self) -> float:
        return float("inf") if self.unbounded else float(self.polygon.area)

    def sdf(self, xy: np.ndarray) -> np.ndarray:
        """Signed distance ``(n,)`` of points ``xy`` (n, 2): negative inside."""
        xy = np.atleast_2d(np.asarray(xy, float))
        if self.unbounded:
            return np.full(len(xy), -np.inf)
        polygon = self.polygon
        pts = shapely.points(xy)
        d = shapely.distance(self._boundary, pts)
        inside = shapely.contains_xy(polygon, xy[:, 0], xy[:, 1])
        return np.where(inside, -d, d)

    def bounds(self) -> tuple[float, float, float, float]:
        if self.unbounded:
            return (-np.inf, -np.inf, np.inf, np.inf)
        if self._polygon is None:
            xs, ys = zip(*self._points)
            return (float(min(xs)), float(min(ys)), float(max(xs)), float(max(ys)))
        return tuple(self._polygon.bounds)


def is_convex_ring(points) -> bool:
    """Whether the ring ``points`` ((x, y) pairs) is a strictly convex simple polygon of area > 1e-12.

    ``False`` means "not proven so" (a concave, degenerate or self-crossing
    ring): the caller then asks shapely. Plain Python, because the rings of
    files are a few corners each and a shapely ring costs more to build than
    this takes (a 10,000-object scene has 10,000 of them).
    """
    pts = [(float(x), float(y)) for x, y in points]
    if len(pts) > 3 and pts[0] == pts[-1]:
        pts.pop()
    n = len(pts)
    if n < 3:
        return False
    turning, area, sign = 0.0, 0.0, 0
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        ax, ay, bx, by = x1 - x0, y1 - y0, x2 - x1, y2 - y1
        cross = ax * by - ay * bx
        if cross == 0.0 or (sign and (cross > 0) != (sign > 0)):
            return False  # a straight, reversed or opposite turn (or a repeated point)
        sign = 1 if cross > 0 else -1
        turning += math.atan2(cross, ax * bx + ay * by)
        area += x0 * y1 - x1 * y0
    # turns of one sign that add up to one full turn: a convex ring that winds once (a pentagram winds twice)
    return abs(abs(turning) - 2 * math.pi) < 1e-6 and abs(area) / 2 > 1e-12


def convex_footprint(xy: np.ndarray, buffer: float) -> Polygon:
    """Convex hull of points ``(n, 2)`` buffered by ``buffer`` (a point or segment becomes a disc or capsule)."""
    hull = shapely.convex_hull(shapely.multipoints(np.asarray(xy, float)))
    return hull.buffer(buffer, quad_segs=4)
