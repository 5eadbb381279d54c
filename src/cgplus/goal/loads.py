"""The loads of pose synthesis: the movable supports under a surface and what they carry (paper eq. 2).

A child placed on a movable object loads every movable support under it:
each must keep the centre of mass of all it carries over its support polygon,
some margin inside it. :class:`Loads` keeps, per structure, one row per
movable object (its support polygon and frame, its own and carried mass and
moment) and hands each surface's :class:`SupportLoads`, the rows of its chain
of supports. The shrunk polygons (the targets) are made only for a support
whose centre of mass comes near its edge: a point well inside is told by one
vectorised distance (a negative buffer of a 129-vertex contact costs half a
millisecond, and most supports never need it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..rules.physics import support_region
from .structure import Genome


@dataclass
class SupportLoads:
    """The movable objects below a surface whose stability the new children affect, one row each (eq. 2).

    Each loaded centre of mass must stay in its support shrunk by ``margin``
    (the support itself if that empties it): :meth:`target`, made on first use.
    """

    ids: list[str]
    Finv: np.ndarray  # (k, 4, 4): world to each support's surface frame
    mass: np.ndarray  # (k,): placed mass each carries, its own included, without the free children
    moment: np.ndarray  # (k, 3): sum of m * com (world) over the same
    supports: np.ndarray  # (k,) of Polygon (prepared): the support polygons, surface frames
    margin: float = 0.0
    _targets: dict = field(default_factory=dict, repr=False)  # id -> shrunk support, shared by a structure's rows

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def of(cls, supports: list[tuple[str, np.ndarray, Polygon, float, np.ndarray]], margin: float) -> SupportLoads:
        """From ``(id, Finv, support polygon, mass, moment)`` per support, targets shrunk by ``margin``."""
        if not supports:
            return NO_LOADS
        ids, F, polys, mass, moment = zip(*supports)
        for p in polys:
            shapely.prepare(p)
        return cls(
            list(ids), np.stack(F), np.array(mass, float), np.stack(moment), np.array(polys, dtype=object), margin
        )

    def target(self, i: int) -> Polygon:
        """Where row ``i``'s centre of mass must be (prepared)."""
        key = self.ids[i]
        hit = self._targets.get(key)
        if hit is None:
            hit = self._targets[key] = load_target(self.supports[i], self.margin)
        return hit

    def inside(self, xy: np.ndarray) -> np.ndarray:
        """Whether each row's centre of mass ``xy`` (k, 2), in its surface frame, lies in its target."""
        pts = shapely.points(xy)
        # at least margin deep in the support: inside the shrunk one (no polygon made)
        deep = shapely.contains_xy(self.supports, xy[:, 0], xy[:, 1])
        if self.margin > 0 and deep.any():
            rows = np.flatnonzero(deep)
            depth = shapely.distance(shapely.get_exterior_ring(self.supports[rows]), pts[rows])
            deep[rows[depth < self.margin]] = False
        for i in np.flatnonzero(~deep):  # near an edge or outside: the target itself decides
            deep[i] = shapely.contains_xy(self.target(i), xy[i, 0], xy[i, 1])
        return deep


def load_target(support: Polygon, margin: float) -> Polygon:
    """Where a loaded centre of mass must be: ``support`` shrunk by ``margin`` (itself if that empties it), prepared."""
    if margin <= 0:
        return support
    inner = support.buffer(-margin)
    target = inner if not inner.is_empty else support
    shapely.prepare(target)
    return target


NO_LOADS = SupportLoads([], np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 3)), np.zeros(0, dtype=object))


class Loads:
    """Support polygons and placed mass of movable ancestors, kept as arrays: placed objects never move again.

    Each movable object has a row: its support polygon and frame once asked
    for, its own ``m`` and ``m * com`` once placed, and the sum over the
    placed objects it supports, added to the rows of its supports as each
    object is placed (one vectorised update). A surface's chain of supports
    is its parent's chain with one row more, kept as row numbers.
    """

    def __init__(self, gg: ContactGraph, genome: Genome):
        self.gg, self.genome = gg, genome
        self.ids = list(genome)
        self.row = {o: k for k, o in enumerate(self.ids)}
        n = len(self.ids)
        self.moment: dict[str, tuple[float, np.ndarray]] = {}
        self.carried = np.zeros((n, 4))  # (mass, moment) placed above each support, itself excluded
        self.own = np.full((n, 4), np.nan)  # each placed support's own (mass, moment)
        self.Finv = np.zeros((n, 4, 4))
        self.supports = np.empty(n, dtype=object)  # None: not asked yet; False: on no support polygon
        self.targets: dict[str, Polygon] = {}
        self.margin: float | None = None
        self.chains: dict[tuple[str, bool], np.ndarray] = {}  # (object, with polygons only) -> rows, nearest first

    def _own(self, x: str) -> tuple[float, np.ndarray]:
        if x not in self.moment:
            m = self.gg.nodes[x].mass
            c = tf.apply(self.gg.pose[x], np.asarray(self.gg.nodes[x].com, float)[None])[0]
            self.moment[x] = (m, m * c)
        return self.moment[x]

    def placed(self, x: str) -> None:
        """``x`` is at its goal pose for good: its weight joins every movable support under it."""
        p = self.genome[x][0]
        if p in self.genome:
            m, mc = self._own(x)
            self.carried[self._chain(p, False)] += np.array([m, *mc])

    def _has_support(self, a: str) -> bool:
        """Whether ``a`` rests on a support polygon; its frame and polygon (prepared) stored on first use."""
        k = self.row[a]
        if self.supports[k] is None:
            why, Finv, support = support_region(self.gg, a)
            if why or support is None:
                self.supports[k] = False
            else:
                shapely.prepare(support)
                self.supports[k], self.Finv[k] = support, Finv
        return self.supports[k] is not False

    def _chain(self, a: str, supported: bool) -> np.ndarray:
        """Rows of ``a`` and its movable supports, nearest first (with ``supported``: those on a support polygon)."""
        path = []  # up to the nearest chain already known (placed objects keep theirs)
        x = a
        while x in self.genome and (x, supported) not in self.chains:
            path.append(x)
            x = self.genome[x][0]
        rows = self.chains.get((x, supported), np.zeros(0, np.intp))
        for y in reversed(path):
            if not supported or self._has_support(y):
                rows = np.concatenate([[self.row[y]], rows]).astype(np.intp)
            self.chains[y, supported] = rows
        return rows

    def support_loads(self, support: str | None, fixed: list[str], margin: float) -> SupportLoads:
        """The loads of ``support`` and every movable one under it, with the kept children ``fixed`` on it."""
        if support is None:
            return NO_LOADS
        if self.margin is None:
            self.margin = margin
        rows = self._chain(support, True)
        if not len(rows):
            return NO_LOADS
        extra = np.zeros(4)
        for x in fixed:
            m, mc = self._own(x)
            extra += [m, *mc]
        own = self.own[rows]
        for k in np.flatnonzero(np.isnan(own[:, 0])):  # placed supports never move again: their own sums once
            m, mc = self._own(self.ids[rows[k]])
            own[k] = self.own[rows[k]] = [m, *mc]
        tot = own + self.carried[rows] + extra
        ids = [self.ids[r] for r in rows]
        return SupportLoads(ids, self.Finv[rows], tot[:, 0], tot[:, 1:], self.supports[rows], self.margin, self.targets)
