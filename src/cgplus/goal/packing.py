"""Initial poses of pose synthesis: greedy packing of the children's outlines on one surface (Alg. 1's start).

:class:`Packing` is the part of :class:`.optimiser.SurfaceProblem` that puts
the free children down before the optimiser refines them: bottom-left for a
dense group, centre-out (or next to where each child was) otherwise. On a
bounded surface the places clear of what is taken come from no-fit
polygons, so a place is found whenever one exists for convex outlines;
the place a child is drawn to is tried first, and when it is clear no
polygon is made at all. On the unbounded ground a grid of candidates is
tested in one vectorised query.

The mixin reads the problem's ``faces``, ``params``, ``allowed`` (and its
``allowed_inner``), ``contain_box``, ``overhang``, ``centre``, ``static``,
``parent``, ``fixed``, ``F``/``Finv`` and ``g``, and keeps its own caches
(``_yaws``, ``_static_free``, ``_taken``, ``_n_static``) and counts the positions it
tests in ``samples`` and the inner-fit and no-fit polygons it builds in ``polygons`` (work counters).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon
from shapely.geometry import box as shapely_box

from ..geometry import transforms as tf
from .fit import ccw, fitting_yaws, minkowski_sum


class Packing:
    """Greedy packing of outlines (mixed into :class:`.optimiser.SurfaceProblem`)."""

    def _obstacle_outlines(self, height: float) -> list[Polygon]:
        out = []
        for who, p, M in self.static:
            if who == self.parent and self.contain_box is None:
                continue
            pts = tf.apply(self.Finv @ M, p.points)
            if pts[:, 2].max() <= 1e-3 or pts[:, 2].min() >= height:
                continue
            out.append(shapely.convex_hull(shapely.multipoints(pts[:, :2])))
        return out

    def pack(
        self, rng: np.random.Generator, order: list[str], keep: dict[str, np.ndarray], random_yaw: bool
    ) -> dict[str, np.ndarray]:
        """Bottom-left (dense groups) or centre-out greedy placement of outlines; kept children first.

        Centre-out puts the first outline in the middle of a bounded region,
        which can leave no room beside it for the next one (two cans in a
        drawer that hold them side by side), so when it fails to place them
        all the region is packed again bottom-left; ``pack_failed`` tells
        whether that failed too.
        """
        area = sum(self.faces[o].outline.area for o in order)
        dense = self.allowed is not None and len(order) > 1 and area > 0.4 * self.allowed.area
        x0 = self._pack_with(rng, order, keep, random_yaw, dense)
        if self.pack_failed and not dense and self.allowed is not None and len(order) > 1:
            x0 = self._pack_with(rng, order, keep, random_yaw, True)
        return x0

    def _pack_with(
        self, rng: np.random.Generator, order: list[str], keep: dict[str, np.ndarray], random_yaw: bool, dense: bool
    ) -> dict[str, np.ndarray]:
        """One greedy placement of ``order``: bottom-left when ``dense``, else centre-out; sets ``pack_failed``."""
        P = self.params
        hmax = max(self.faces[o].height for o in order) if order else 0.0
        taken = list(self._static_taken(hmax))
        x0: dict[str, np.ndarray] = {}
        self.pack_failed = False
        if self.allowed is None:
            bounds = None
        else:
            bounds = self.allowed_inner.bounds if not self.allowed_inner.is_empty else self.allowed.bounds
        self._n_static = len(taken)  # fixed geometry and kept children: the same in every restart
        for o in order:
            start = keep.get(o)
            yaws = [*self._aligned_yaws(o)]
            if start is not None:
                yaws = [start[2], *yaws]
            if random_yaw:
                yaws = [float(rng.uniform(-np.pi, np.pi)) for _ in range(2)] + yaws
            placed = None
            # what is taken, for "does this outline touch any of it" (the same answer as the union's, no union)
            obstacles = shapely.STRtree(taken) if taken else None
            for yaw in yaws:
                if self.allowed is not None:
                    xy = self._no_fit_place(o, yaw, taken, start, dense and not self.overhang[o], obstacles)
                    if xy is not None:
                        placed = np.array([xy[0], xy[1], yaw])
                        break
                    continue
                cands = self._candidates(o, yaw, bounds, start, dense and not self.overhang[o], rng, taken)
                i = self._first_admissible(o, yaw, cands, obstacles)
                if i is not None:
                    placed = np.array([cands[i][0], cands[i][1], yaw])
                    break
            if placed is None:
                self.pack_failed = True
                placed = np.array([*(self.centre + rng.normal(0, 0.02, 2)), yaws[0]])
            x0[o] = placed
            taken.append(self.outline_at(o, placed).buffer(2 * P.margin, quad_segs=2))
        return x0

    def _static_taken(self, hmax: float) -> list:
        """Outlines (grown by twice the margin) of the fixed geometry up to ``hmax`` and of the kept children.

        The same in every restart's packing: computed once per height.
        """
        hit = self._taken.get(hmax)
        if hit is None:
            P = self.params
            hit = [g.buffer(2 * P.margin, quad_segs=2) for g in self._obstacle_outlines(hmax)]
            for o in self.fixed:
                T = self.g.pose[o]
                xs = np.array(tf.planar_of(self.Finv @ T @ tf.inverse(self.faces[o].rest))) if o in self.faces else None
                if xs is not None:
                    hit.append(self.outline_at(o, xs).buffer(2 * P.margin, quad_segs=2))
            self._taken[hmax] = hit
        return hit

    def _inner_fit(self, o: str, yaw: float, V: np.ndarray):
        """Where the reference point of ``o`` at ``yaw`` may go so that it stays where it is allowed.

        The outline must lie in ``allowed_inner`` (for an overhanging child only
        its centre of mass): the intersection of the region moved back by each
        outline vertex, exact for a convex region and a rectangle's own formula
        for a box.
        """
        inner = self.allowed_inner
        if self.overhang[o]:
            c, s_ = np.cos(yaw), np.sin(yaw)
            com = self._com_rest(o)[:2] @ np.array([[c, s_], [-s_, c]])
            return affinity.translate(inner, -com[0], -com[1])
        lo, hi = V.min(axis=0), V.max(axis=0)
        b = inner.bounds
        if self.contain_box is not None:
            if b[2] - hi[0] < b[0] - lo[0] or b[3] - hi[1] < b[1] - lo[1]:
                return None
            return shapely_box(b[0] - lo[0], b[1] - lo[1], b[2] - hi[0], b[3] - hi[1])
        if b[2] - b[0] < hi[0] - lo[0] or b[3] - b[1] < hi[1] - lo[1]:
            return None
        out = inner
        hull = np.asarray(shapely.convex_hull(shapely.multipoints(V)).exterior.coords)[:-1]
        for v in hull:
            self.polygons += 1
            out = shapely.intersection(out, affinity.translate(inner, -v[0], -v[1]))
            if out.is_empty:
                return None
        return out

    def _minus_no_fit(self, free, V: np.ndarray, taken: list):
        """``free`` without the no-fit polygons of the outline ``V`` against each of ``taken``."""
        nfps = []
        fb = free.bounds
        negV = ccw(-V)
        vlo, vhi = V.min(axis=0), V.max(axis=0)
        for t in taken:
            if t.is_empty:
                continue
            tb = t.bounds
            if tb[2] - vlo[0] < fb[0] or tb[0] - vhi[0] > fb[2] or tb[3] - vlo[1] < fb[1] or tb[1] - vhi[1] > fb[3]:
                continue  # its no-fit polygon misses the region where o may go
            T = ccw(np.asarray(shapely.convex_hull(t).exterior.coords)[:-1])
            nfps.append(Polygon(minkowski_sum(T, negV)))
        self.polygons += len(nfps)
        return shapely.difference(free, shapely.union_all(nfps)) if nfps else free

    def _no_fit_place(self, o: str, yaw: float, taken: list, start, dense: bool, obstacles) -> np.ndarray | None:
        """A position of ``o`` at ``yaw`` clear of ``taken``: bottom-left, nearest its old place, or centre-out.

        The positions where the outline would overlap a taken (convex) outline
        form its no-fit polygon, the Minkowski sum of that outline and the
        reflected one; what is left of the inner-fit region after removing them
        all is where ``o`` can go, so a placement is found whenever one exists
        for convex outlines, without sampling a grid.
        """
        V = np.asarray(affinity.rotate(self.faces[o].outline, yaw, origin=(0, 0), use_radians=True).exterior.coords)
        V = V[:-1]
        if start is not None or not dense:
            # the place it would be drawn to (its old one, or the centre) is usually clear: one test, no polygons
            target = np.asarray(start[:2] if start is not None else self.centre, float)
            if self._first_admissible(o, yaw, target[None], obstacles) is not None:
                return target
        key = (o, float(yaw), self.overhang[o])
        if key not in self._static_free:
            # what the fixed geometry leaves free is the same in every restart: once per outline and yaw
            free = self._inner_fit(o, yaw, V)
            if free is not None and not free.is_empty:
                free = self._minus_no_fit(free, V, taken[: self._n_static])
            self._static_free[key] = free
        free = self._static_free[key]
        if free is None or free.is_empty:
            return None
        free = self._minus_no_fit(free, V, taken[self._n_static :])
        if free.is_empty:
            return None
        core = free.buffer(-1e-6)
        free = core if not core.is_empty else free
        if start is not None or not dense:
            target = start[:2] if start is not None else self.centre
            q = Point(target)
            if free.contains(q):
                xy = np.asarray(target, float)
            else:
                xy = np.asarray(shapely.shortest_line(free, q).coords[0])
        else:
            parts = getattr(free, "geoms", [free])
            pts = np.vstack([np.asarray(g.exterior.coords) for g in parts if hasattr(g, "exterior")])
            lo = pts.min(axis=0)
            key = (pts[:, 1] - lo[1]) + (pts[:, 0] - lo[0]) * 1e-3
            xy = pts[int(np.argmin(key))]
        # the outline there must really be allowed and clear (a non-convex region can fool the formula)
        i = self._first_admissible(o, yaw, xy[None], obstacles)
        return xy if i is not None else None

    def _aligned_yaws(self, o: str) -> list[float]:
        """Yaws worth trying first: the outline's own rectangle square with the surface, then turned a quarter.

        In a container box, when neither fits, the yaw that fits with the most
        room (a stick lying diagonally in a tray).
        """
        if o in self._yaws:
            return self._yaws[o]
        outline = self.faces[o].outline
        r = np.asarray(shapely.minimum_rotated_rectangle(outline).exterior.coords)
        e = r[1] - r[0]
        a = -float(np.arctan2(e[1], e[0])) % (np.pi / 2)
        out = [0.0, np.pi / 2]
        if min(a, np.pi / 2 - a) > 1e-6:
            out += [a, a + np.pi / 2]
        if self.contain_box is not None and not self.allowed_inner.is_empty:
            b = self.allowed_inner.bounds
            pts = np.asarray(outline.exterior.coords)
            yaws = fitting_yaws(pts, b[2] - b[0], b[3] - b[1])
            square = [y for y in out if np.any(np.abs(((yaws - y + np.pi / 2) % np.pi) - np.pi / 2) < 1e-3)]
            out = square + [y for y in out if y not in square]
            if len(yaws) and not square:
                out = [float(yaws[0]), *out]
        self._yaws[o] = out
        return out

    def _candidates(self, o, yaw, bounds, start, dense, rng, taken=()) -> np.ndarray:
        """Candidate positions of ``o`` at ``yaw``, best first: near its old place, bottom-left, or centre-out.

        The grid is laid from the edges of the outline so that flush placements
        against the region's sides and corners are among the candidates.
        """
        P = self.params
        if bounds is None:  # the unbounded ground: around where it is
            c = start[:2] if start is not None else self.centre
            r = np.arange(-1.0, 1.0 + 1e-9, 0.05)
            xx, yy = np.meshgrid(r + c[0], r + c[1])
            pts = np.column_stack([xx.ravel(), yy.ravel()])
            return pts[np.argsort(np.linalg.norm(pts - c, axis=1), kind="stable")]
        minx, miny, maxx, maxy = bounds
        eps = 1e-7
        if self.overhang[o]:
            lo, hi = np.array([minx, miny]), np.array([maxx, maxy])
            ob = (0.0, 0.0, 0.0, 0.0)
        else:
            ob = affinity.rotate(self.faces[o].outline, yaw, origin=(0, 0), use_radians=True).bounds
            lo = np.array([minx - ob[0], miny - ob[1]]) + eps
            hi = np.array([maxx - ob[2], maxy - ob[3]]) - eps
            if np.any(hi < lo):
                return np.zeros((0, 2))
        # flush against the sides of what is already there (bottom-left fill)
        flush = [[], []]
        for t in taken:
            tb = t.bounds
            flush[0] += [tb[2] - ob[0] + eps, tb[0] - ob[2] - eps]
            flush[1] += [tb[3] - ob[1] + eps, tb[1] - ob[3] - eps]
        axes = []
        for i, (a, b) in enumerate(zip(lo, hi)):
            step = min(P.grid, max((b - a) / 8, 1e-4))
            n = max(1, int(np.floor((b - a) / step)))
            extra = [v for v in [*flush[i], self.centre[i]] if a <= v <= b]
            axes.append(np.unique(np.concatenate([np.linspace(a, a + n * step, n + 1), [b], extra])))
        xx, yy = np.meshgrid(*axes)
        pts = np.column_stack([xx.ravel(), yy.ravel()])
        if start is not None:
            key = np.linalg.norm(pts - start[:2], axis=1)
        elif dense:
            key = (pts[:, 1] - lo[1]) + (pts[:, 0] - lo[0]) * 1e-3
        else:
            key = np.linalg.norm(pts - self.centre, axis=1) + rng.uniform(0, 1e-6, len(pts))
        return pts[np.argsort(key, kind="stable")]

    def _first_admissible(self, o: str, yaw: float, cands: np.ndarray, obstacles, batch: int = 512) -> int | None:
        """Index of the first candidate position where the outline is allowed and clear (vectorised)."""
        if len(cands) == 0:
            return None
        V = np.asarray(affinity.rotate(self.faces[o].outline, yaw, origin=(0, 0), use_radians=True).exterior.coords)
        c, s_ = np.cos(yaw), np.sin(yaw)
        com = self._com_rest(o)[:2] @ np.array([[c, s_], [-s_, c]])
        for start in range(0, len(cands), batch):
            C = cands[start : start + batch]
            self.samples += len(C)
            polys = shapely.polygons(C[:, None, :] + V[None, :, :])
            ok = np.ones(len(C), bool)
            if self.allowed is not None:
                if self.overhang[o]:
                    pts = C + com
                    ok &= shapely.contains_xy(self.allowed_inner, pts[:, 0], pts[:, 1])
                else:
                    ok &= shapely.contains(self.allowed_inner, polys)
            if obstacles is not None and ok.any():
                rows = np.flatnonzero(ok)
                hits = obstacles.query(polys[rows], predicate="intersects")[0]
                ok[rows[hits]] = False
            hit = np.flatnonzero(ok)
            if len(hit):
                return start + int(hit[0])
        return None
