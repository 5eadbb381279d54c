"""2D supporting regions with a signed distance field (paper section II-B).

A region :math:`\\Omega` is a shapely polygon in its surface frame; its field
:math:`\\phi(x)` is negative inside, positive outside, and its magnitude is
the Euclidean distance to the boundary :math:`\\partial\\Omega`.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon


class Region2D:
    """A supporting region: ``polygon`` (shapely) or ``None`` for the unbounded ground.

    >>> r = Region2D(Polygon([(0, 0), (1, 0), (1, 1), (0, 1)]))
    >>> [round(float(v), 3) for v in r.sdf(np.array([[0.5, 0.5], [2.0, 0.5]]))]
    [-0.5, 1.0]
    """

    __slots__ = ("polygon", "_boundary")

    def __init__(self, polygon: Polygon | None):
        self.polygon = polygon
        self._boundary = None if polygon is None else polygon.exterior
        if polygon is not None:
            shapely.prepare(polygon)

    @property
    def unbounded(self) -> bool:
        return self.polygon is None

    @property
    def area(self) -> float:
        return float("inf") if self.polygon is None else float(self.polygon.area)

    def sdf(self, xy: np.ndarray) -> np.ndarray:
        """Signed distance ``(n,)`` of points ``xy`` (n, 2): negative inside."""
        xy = np.atleast_2d(np.asarray(xy, float))
        if self.polygon is None:
            return np.full(len(xy), -np.inf)
        pts = shapely.points(xy)
        d = shapely.distance(self._boundary, pts)
        inside = shapely.contains_xy(self.polygon, xy[:, 0], xy[:, 1])
        return np.where(inside, -d, d)

    def bounds(self) -> tuple[float, float, float, float]:
        if self.polygon is None:
            return (-np.inf, -np.inf, np.inf, np.inf)
        return tuple(self.polygon.bounds)


def convex_footprint(xy: np.ndarray, buffer: float) -> Polygon:
    """Convex hull of points ``(n, 2)`` buffered by ``buffer`` (a point or segment becomes a disc or capsule)."""
    hull = shapely.convex_hull(shapely.multipoints(np.asarray(xy, float)))
    return hull.buffer(buffer, quad_segs=4)
