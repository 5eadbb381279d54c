"""Object pose synthesis (paper section III-B, Algorithm 1).

:func:`synthesize_poses` is Algorithm 1: the children of each supporting
surface of a structure are placed layer by layer, breadth first, each surface
by a :class:`SurfaceProblem`. On one surface the free children's planar poses ``(x, y, yaw)`` start from a
greedy packing of their outlines, then are refined by the update of
eqs. (8)-(9): each child moves along the sum of unit vectors away from the
objects it is too close to, weighted by the hinge loss of eq. (5) on their
signed distance, plus a pull back into its supporting region (the signed
distance field of section II-B) and toward the support of every ancestor
whose stability (eq. 2) the new load would break, plus Gaussian noise whose
scale decays at rate ``gamma``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops
from shapely import affinity
from shapely.geometry import Point, Polygon
from shapely.geometry import box as shapely_box

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, aabb
from ..graph import ROOT, ContactGraph
from ..graph.proximal import near_surface
from ..rules import check_changes
from ..rules.physics import support_region
from ..tolerances import TOL
from ..utils import Deadline
from .fit import ccw, fitting_yaws, minkowski_sum
from .keep_out import final_parts, keep_out_for
from .problem import SynthesisProblem
from .structure import Genome, initial_genome

WINDOW_ABOVE = 150
"""Objects near a support surface above which its children are packed in a window around them first."""
CROWD_LIMIT = 2000
"""Objects near a placement above which it is not tried at all (one packing would take minutes, uninterruptibly)."""

LIFT = 2.5e-3
"""Children are tested lifted this far off their surface, so resting contact is not a collision."""


@dataclass(frozen=True)
class PoseParams:
    """Parameters of the pose optimiser."""

    d_safe: float = 0.01
    """Safety distance of the hinge loss, eq. (5)."""
    clearance: float = 0.5e-3
    """Converged when every pair is at least this far apart (with the lift)."""
    step: float = 0.01
    """Step size delta."""
    sigma: float = 0.5
    """Initial noise scale sigma, relative to the step."""
    gamma: float = 0.97
    """Noise decay rate per iteration."""
    iterations: int = 60
    restarts: int = 4
    margin: float = 1e-3
    """Footprints stay this far inside their regions."""
    com_margin: float = 1e-3
    """Centres of mass (of an overhanging child, of a loaded ancestor's subtree) stay this far inside their support."""
    grid: float = 0.01
    """Spacing of the candidate positions of the greedy packing (on the unbounded ground)."""
    failed_pack_iterations: int = 10
    """Push-apart iterations after a packing that left an outline without a clear place on a support surface.

    In a container box none: the no-fit-polygon packing finds a clear place
    for each outline whenever one exists given those placed before it (and a
    centre-out packing that blocks is redone bottom-left, :meth:`SurfaceProblem.pack`),
    and walls leave no overhang to push into; the next restart's order does better.
    """


@dataclass
class SupportLoads:
    """The movable objects below a surface whose stability the new children affect, one row each (eq. 2).

    ``targets`` are where each loaded centre of mass must stay: the support
    shrunk by the centre-of-mass margin (itself if that empties it), prepared.
    """

    ids: list[str]
    Finv: np.ndarray  # (k, 4, 4): world to each support's surface frame
    mass: np.ndarray  # (k,): placed mass each carries, its own included, without the free children
    moment: np.ndarray  # (k, 3): sum of m * com (world) over the same
    targets: np.ndarray  # (k,) of Polygon

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def of(cls, supports: list[tuple[str, np.ndarray, Polygon, float, np.ndarray]], margin: float) -> SupportLoads:
        """From ``(id, Finv, support polygon, mass, moment)`` per support, targets shrunk by ``margin``."""
        if not supports:
            return NO_LOADS
        ids, F, polys, mass, moment = zip(*supports)
        targets = np.array([load_target(p, margin) for p in polys], dtype=object)
        return cls(list(ids), np.stack(F), np.array(mass, float), np.stack(moment), targets)


def load_target(support: Polygon, margin: float) -> Polygon:
    """Where a loaded centre of mass must be: ``support`` shrunk by ``margin`` (itself if that empties it), prepared."""
    inner = support.buffer(-margin)
    target = inner if not inner.is_empty else support
    shapely.prepare(target)
    return target


NO_LOADS = SupportLoads([], np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 3)), np.zeros(0, dtype=object))


class SurfaceProblem:
    """Free children on one surface, the objects already placed around them, and their losses."""

    def __init__(
        self,
        g: ContactGraph,
        parent: str,
        surface: str,
        free: list[str],
        fixed: list[str],
        obstacles: list[str],
        faces: dict,
        params: PoseParams,
        query: DistanceQuery,
        support_loads: SupportLoads = NO_LOADS,
        keep_out: list = (),
        window: Polygon | None = None,
        excluded: dict | None = None,
    ):
        self.g, self.parent, self.surface = g, parent, surface
        self.excluded = excluded or {}
        """object -> [(centre xyz, radius)]: where its frame's origin may not be (ExcludedRegion, the arm's)"""
        self.free, self.fixed, self.faces, self.params, self.query = free, fixed, faces, params, query
        self.support_loads = support_loads
        self.F = g.surface_frame(parent, surface)
        self.Finv = tf.inverse(self.F)
        self.surf = g.node_surface(parent, surface)
        self.lift = tf.translation(self.F[:3, 2] * LIFT)
        prims = []
        for o in [*self._nearby(obstacles, [*free, *fixed]), *fixed]:
            T = g.pose[o]
            for p in g.nodes[o].primitives:
                M = (self.lift @ T if o in fixed else T) @ p.frame
                prims.append((o, p, M))
        prims.extend(keep_out)  # (owner, primitive, world frame): a door's sweep, from .keep_out
        self.static = prims
        self.static_boxes = np.stack([aabb(p, M) for _, p, M in prims]) if prims else np.zeros((0, 2, 3))
        self.region = self.surf.region
        self.contain_box = self.surf.box
        self.parent_inv = None if parent == ROOT else tf.inverse(g.pose[parent])
        # where a child's outline (or, when it overhangs, its centre of mass) may go, in the surface frame
        if self.contain_box is not None:
            lo, hi = self.contain_box
            self.allowed = shapely_box(lo[0], lo[1], hi[0], hi[1])
        else:
            self.allowed = self.region.polygon
        if window is not None and self.allowed is not None and self.contain_box is None:
            # confined to part of a large surface (a table with thousands of objects): what the packing
            # and the optimiser see is only the obstacles near this window (issue 13)
            self.allowed = self.allowed.intersection(window)
        if self.allowed is not None:
            c = self.allowed.centroid
            if not c.within(self.allowed):
                c = self.allowed.representative_point()
            self.centre = np.array([c.x, c.y])
            self.allowed_inner = self.allowed.buffer(-(params.margin + TOL.footprint_buffer))
            shapely.prepare(self.allowed_inner)
        else:
            self.centre = np.zeros(2)
            self.allowed_inner = None
        self.overhang = {o: self._overhangs(o) for o in free}
        self._yaws: dict[str, list[float]] = {}
        self._static_free: dict[tuple[str, float, bool], object] = {}
        self._taken: dict[float, list] = {}
        self._n_static = 0

    def _nearby(self, obstacles: list[str], kids: list[str]) -> list[str]:
        """The ``obstacles`` that children of this surface can come near, by the scene's broad phase.

        A child stays where its surface allows it (its outline, or its centre of
        mass when it overhangs, inside the region or the box), so no point of it
        gets farther from that area than its own size; objects whose boxes miss
        the area grown by that much, and by the safety distance, can never be
        proximal. On an unbounded surface (the ground) every obstacle counts.
        """
        surf = self.surf
        if surf.box is not None:
            lo, hi = np.asarray(surf.box, float)
        elif surf.region.unbounded or surf.region.polygon is None:
            return list(obstacles)
        else:
            b = surf.region.polygon.bounds
            lo, hi = np.array([b[0], b[1], 0.0]), np.array([b[2], b[3], 0.0])
        sizes = [np.linalg.norm(np.diff(self.g.nodes[k].local_aabb(), axis=0)) for k in kids]
        gap = self.params.d_safe + LIFT + 0.01
        reach = (max(sizes) if sizes else 0.0) + gap
        # sideways a child reaches its size past the area, upwards its size, downwards nothing but the lift
        lo, hi = lo - [reach, reach, gap], hi + reach
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        world = tf.apply(self.F, corners)
        box = np.stack([world.min(axis=0), world.max(axis=0)])
        near = set(self.g.spatial_index().objects_near(box))
        return [o for o in obstacles if o in near]

    # -- geometry of one child -------------------------------------------------
    def world(self, o: str, x: np.ndarray) -> np.ndarray:
        return self.F @ tf.planar(x[0], x[1], x[2]) @ self.faces[o].rest

    def outline_at(self, o: str, x) -> Polygon:
        """The outline of ``o`` at planar pose ``x`` in the surface frame."""
        P = affinity.rotate(self.faces[o].outline, x[2], origin=(0, 0), use_radians=True)
        return affinity.translate(P, x[0], x[1])

    def _overhangs(self, o: str) -> bool:
        """Whether ``o`` is too big for its support region, so only its centre of mass must be inside.

        It fits when its outline, centred on the region, lies inside it for some
        yaw; bounding boxes alone would call a plate fitting on a polygonal
        plate that is only slightly larger.
        """
        if self.allowed is None or self.contain_box is not None:
            return False
        inner = self.allowed_inner
        if inner.is_empty:
            return True
        ob = self.faces[o].outline.bounds
        ib = inner.bounds
        w, h = ob[2] - ob[0], ob[3] - ob[1]
        if min(w, h) > min(ib[2] - ib[0], ib[3] - ib[1]) or max(w, h) > max(ib[2] - ib[0], ib[3] - ib[1]):
            return True
        centre = self.faces[o].outline.centroid
        for yaw in np.linspace(0.0, np.pi, 8, endpoint=False):
            P = affinity.rotate(self.faces[o].outline, yaw, origin=centre, use_radians=True)
            P = affinity.translate(P, self.centre[0] - centre.x, self.centre[1] - centre.y)
            if inner.contains(P):
                return False
        return True

    def _com_rest(self, o: str) -> np.ndarray:
        return tf.apply(self.faces[o].rest, np.asarray(self.g.nodes[o].com, float)[None])[0]

    def region_violation(self, o: str, x: np.ndarray, T: np.ndarray) -> tuple[float, np.ndarray]:
        """How far (m) ``o`` leaves where it may be, and the direction back in (2,) in the surface frame."""
        P = self.params
        if self.allowed is None:
            if not self.excluded.get(o):
                return 0.0, np.zeros(2)
            worst, here = 0.0, self.centre
        elif self.overhang[o]:
            c = tf.apply(tf.planar(*x), self._com_rest(o)[None])[0, :2]
            worst = float(self.region.sdf(c[None])[0]) + P.com_margin
            here = c
        else:
            fp = np.asarray(self.outline_at(o, x).exterior.coords)[:-1]
            if self.contain_box is not None:
                lo, hi = self.contain_box
                b = self.g.nodes[o].world_aabb(self.parent_inv @ T)
                worst = max(float(np.max(lo[:2] - b[0, :2])), float(np.max(b[1, :2] - hi[:2]))) + P.margin
            else:
                worst = float((self.region.sdf(fp) + P.margin + TOL.footprint_buffer).max())
            here = fp.mean(axis=0)
        d = self.centre - here
        n = np.linalg.norm(d)
        inward = d / n if n > 1e-12 else np.zeros(2)
        for c, r in self.excluded.get(o, ()):
            # the arm cannot reach there (cgplus.constraints.ExcludedRegion): out of the ball, radially
            rel = tf.apply(self.Finv, np.array([T[:3, 3], c]))
            away = rel[0] - rel[1]
            gap = r + P.margin - float(np.linalg.norm(away))
            if gap > worst:
                n = float(np.linalg.norm(away[:2]))
                worst, inward = gap, (away[:2] / n if n > 1e-12 else np.array([1.0, 0.0]))
        return worst, inward

    def pair_distances(self, o: str, T: np.ndarray, others: dict[str, np.ndarray]) -> list[tuple[float, np.ndarray]]:
        """Signed distances of ``o`` at ``T`` to the static geometry and the other free children.

        Returns ``(sd, p_other_xy)`` per nearby object (its closest primitive's centre, surface frame).
        """
        prims = [(p, self.lift @ T @ p.frame) for p in self.g.nodes[o].primitives]
        boxes = np.stack([aabb(p, M) for p, M in prims])
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        margin = self.params.d_safe
        best: dict[str, tuple[float, np.ndarray]] = {}
        if len(self.static_boxes):
            hit = np.all((self.static_boxes[:, 0] <= hi + margin) & (self.static_boxes[:, 1] >= lo - margin), axis=1)
            for j in np.flatnonzero(hit):
                who, q, M = self.static[j]
                for p, Pm in prims:
                    sd = self.query(p, Pm, q, M)
                    if who not in best or sd < best[who][0]:
                        best[who] = (sd, M[:3, 3])
        for other, To in others.items():
            if other == o:
                continue
            for q in self.g.nodes[other].primitives:
                M = self.lift @ To @ q.frame
                bq = aabb(q, M)
                if np.any(bq[0] > hi + margin) or np.any(bq[1] < lo - margin):
                    continue
                for p, Pm in prims:
                    sd = self.query(p, Pm, q, M)
                    if other not in best or sd < best[other][0]:
                        best[other] = (sd, M[:3, 3])
        out = []
        for who, (sd, c) in best.items():
            if who == self.parent and sd >= self.params.clearance:
                continue  # resting on its support is not a proximal conflict; only its walls are
            out.append((sd, tf.apply(self.Finv, c[None])[0, :2]))
        return out

    def support_violations(self, T: dict[str, np.ndarray]) -> list[tuple[float, np.ndarray]]:
        """For each movable support the new load tips: (distance outside its support, direction back, surface frame).

        Every support under a stack carries the new children: their centres of
        mass are tested at once (one vectorised point-in-polygon test), and only
        those that tip are measured.
        """
        loads = self.support_loads
        if not len(loads):
            return []
        Finv, mass, moment, targets = loads.Finv, loads.mass, loads.moment, loads.targets
        m, mom = 0.0, np.zeros(3)
        for o in self.free:
            mo = self.g.nodes[o].mass
            m += mo
            mom = mom + mo * tf.apply(T[o], np.asarray(self.g.nodes[o].com, float)[None])[0]
        com = (moment + mom) / (mass + m)[:, None]
        local = np.einsum("kij,kj->ki", Finv[:, :3, :3], com) + Finv[:, :3, 3]
        inside = shapely.contains_xy(targets, local[:, 0], local[:, 1])
        out = []
        for i in np.flatnonzero(~inside):
            c, target = local[i, :2], targets[i]
            dist = target.distance(Point(c)) + self.params.com_margin
            q = target.centroid
            d_anc = np.array([q.x - c[0], q.y - c[1], 0.0])
            # that direction in the world, then in this surface's frame
            d_world = np.linalg.inv(Finv[i, :3, :3]) @ d_anc
            d = (self.Finv[:3, :3] @ d_world)[:2]
            n = np.linalg.norm(d)
            out.append((dist, d / n if n > 1e-12 else np.zeros(2)))
        return out

    # -- initial poses: greedy packing of outlines --------------------------------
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
            out = shapely.intersection(out, affinity.translate(inner, -v[0], -v[1]))
            if out.is_empty:
                return None
        return out

    @staticmethod
    def _minus_no_fit(free, V: np.ndarray, taken: list):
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

    def _loads_out_of_reach(self) -> bool:
        """Proof that no poses of the free children keep every loaded support below standing (eq. 2).

        Wherever :meth:`solve` may put a free child, its centre of mass lies in ``allowed``,
        and some way inside: in its outline (a resting face keeps it over its contact), which
        lies there with a margin, or there itself with ``com_margin`` when the child
        overhangs. The children's joint centre of mass then ranges over (the hull of)
        ``allowed`` shrunk by the least of those depths, and a support's loaded centre of
        mass over that polygon drawn toward the support's own by its share of the mass. When this misses where the
        support needs its centre of mass, no restart and no iteration can help: a structure
        that tips a loaded support (four-objects: a cone on the box on the disk) fails after
        its first try instead of after every restart's iterations.
        """
        loads = self.support_loads
        if self.allowed is None or not len(loads) or not self.free:
            return False
        masses = np.array([self.g.nodes[o].mass for o in self.free], float)
        m = float(masses.sum())
        if m <= 0.0:
            return False
        h = float(masses @ np.array([self._com_rest(o)[2] for o in self.free])) / m
        # how deep in ``allowed`` a free child's centre of mass stays (region_violation): as deep as it lies in its
        # outline plus the outline's margin (in a box, its box's), or com_margin when it overhangs a support
        # surface (which solve relaxes to)
        P = self.params
        deep = []
        for o in self.free:
            c = Point(*self._com_rest(o)[:2])
            outline = self.faces[o].outline
            rho = float(outline.exterior.distance(c)) if outline.contains(c) else 0.0
            if self.contain_box is not None:
                deep.append(P.margin + rho)
            else:
                deep.append(min(P.margin + TOL.footprint_buffer + rho, P.com_margin))
        hull = self.allowed.convex_hull
        inner = hull.buffer(-min(deep)) if min(deep) > 0 else hull
        A = shapely.get_coordinates(inner if not inner.is_empty else hull)
        W = tf.apply(self.F, np.column_stack([A, np.full(len(A), h)]))  # the joint centre's reach, world
        for Finv, mass, moment, target in zip(loads.Finv, loads.mass, loads.moment, loads.targets):
            c = tf.apply(Finv, (moment + m * W) / (mass + m))[:, :2]
            if not shapely.convex_hull(shapely.multipoints(c)).intersects(target):
                return True
        return False

    # -- the optimiser -------------------------------------------------------------
    def solve(
        self, rng: np.random.Generator, keep: dict[str, np.ndarray], deadline: Deadline
    ) -> tuple[dict | None, int]:
        """Run the stochastic optimiser; returns ``({obj: T_world}, iterations)`` or ``(None, iterations)``.

        ``keep`` maps children that should stay near where they are to their current planar pose.
        """
        P = self.params
        total_iter = 0
        by_area = sorted(self.free, key=lambda o: -self.faces[o].outline.area)
        for restart in range(P.restarts):
            deadline.check()
            if restart == 1 and self._loads_out_of_reach():
                break  # asked only once the first try failed: most surfaces succeed in it
            order = by_area if restart == 0 else list(rng.permutation(by_area))
            if restart == P.restarts // 2 and self.allowed is not None and self.contain_box is None:
                # relax: children may overhang the surface as long as it carries their centre of mass
                self.overhang = {o: True for o in self.free}
            x = self.pack(rng, order, keep if restart == 0 else {}, random_yaw=restart >= 2)
            sigma = P.sigma
            # when even the outlines do not pack, pushing apart rarely helps: try it briefly
            budget = P.iterations
            if self.pack_failed:
                budget = 0 if self.contain_box is not None else P.failed_pack_iterations
            for _it in range(budget):
                total_iter += 1
                if total_iter % 10 == 0:
                    deadline.check()
                T = {o: self.world(o, x[o]) for o in self.free}
                moves, ok = {}, True
                for o in self.free:
                    pairs = self.pair_distances(o, T[o], T)
                    losses = [max(0.0, 1.0 - sd / P.d_safe) for sd, _ in pairs]
                    bad = any(sd < P.clearance for sd, _ in pairs)
                    viol, inward = self.region_violation(o, x[o], T[o])
                    total = sum(losses) + 1e-12
                    mu = np.zeros(2)
                    for (_sd, c), L in zip(pairs, losses):
                        if L > 0:
                            d = x[o][:2] - c
                            n = np.linalg.norm(d)
                            mu += L / total * (d / n if n > 1e-9 else rng.normal(size=2))
                    if viol > 0:
                        mu += inward * min(1.0, viol / P.step + 0.5)
                    moves[o] = [mu, bad or viol > 0]
                    ok = ok and not moves[o][1]
                for dist, d in self.support_violations(T):
                    ok = False
                    for o in self.free:
                        moves[o][0] = moves[o][0] + d * min(1.0, dist / P.step + 0.5)
                        moves[o][1] = True
                if ok:
                    return T, total_iter
                for o, (mu, unhappy) in moves.items():
                    if not unhappy:
                        continue
                    x[o][:2] += P.step * (mu + rng.normal(size=2) * sigma)
                    if rng.random() < 0.1:
                        x[o][2] += rng.normal() * sigma * 0.3
                sigma *= P.gamma
        return None, total_iter


# -- Algorithm 1: a whole structure, layer by layer ---------------------------------


@dataclass
class PoseOutcome:
    """Result of Algorithm 1 for one structure.

    ``scene`` is the complete goal scene, or ``None`` with a ``reason``; when
    one surface could not hold its children, ``failed`` names it
    ``(parent, surface, children)`` so that the structure search can learn
    from it (:class:`.nogoods.Nogoods`).
    """

    scene: ContactGraph | None
    reason: str | None = None
    failed: tuple[str, str, list[str]] | None = None
    iterations: int = 0


def synthesize_poses(
    sp: SynthesisProblem,
    genome: Genome,
    rng: np.random.Generator,
    deadline: Deadline,
    params: PoseParams = PoseParams(),
    query: DistanceQuery | None = None,
    regions: dict | None = None,
) -> PoseOutcome:
    """Algorithm 1: find poses for the structure ``genome``, breadth first, layer by layer.

    Children whose placement is unchanged keep their pose relative to their
    parent unless they are in the way (of what is placed around them, or of
    a door or drawer where it ends), in which case they are moved as little
    as the optimiser needs. ``regions`` maps an object to the
    :class:`cgplus.constraints.ExcludedRegion` its frame's origin must stay out of.
    """
    return _Layers(sp, genome, rng, deadline, params, query or DistanceQuery(), regions).run()


class _Layers:
    """The state of Algorithm 1 on one structure: the goal scene so far and what is placed in it."""

    def __init__(self, sp, genome, rng, deadline, params, query, regions=None):
        self.sp, self.genome, self.rng, self.deadline, self.params, self.query = (
            sp,
            genome,
            rng,
            deadline,
            params,
            query,
        )
        g0 = sp.g0
        self.gg = g0.copy()
        self.faces = {o: g0.nodes[o].resting_faces[f] for o, (_, _, f) in genome.items()}
        self.initial = initial_genome(sp)
        # what the search does not move stands where it is: fixtures and, in a large scene, most movables
        self.placed = [o for o in g0.nodes if not sp.is_free(o)]
        self.placed_movable: list[str] = []
        self.loads = _Loads(self.gg, genome)
        self.iterations = 0
        # where a door or drawer ends is no place for goal objects; its swing is one only for a while, which the
        # task planner orders around (a place after the open or the close, motion.md)
        self.zones = final_parts(g0, sp.goal) if any(n.joint is not None for n in g0.nodes.values()) else {}
        self.regions = {
            o: [(np.asarray(r.center, float), float(r.radius)) for r in rs] for o, rs in (regions or {}).items() if rs
        }

    def run(self) -> PoseOutcome:
        genome, gg = self.genome, self.gg
        children = genome.children()
        layer = [o for o in genome if genome[o][0] not in genome]
        while layer:
            groups: dict[tuple[str, str], list[str]] = {}
            for o in layer:
                groups.setdefault(genome[o][:2], []).append(o)
            for (p, s), kids in sorted(groups.items()):
                solution = self.place_surface(p, s, kids)
                if solution is None:
                    why = f"no collision-free, stable poses for {', '.join(sorted(kids))} on {p}:{s}"
                    return PoseOutcome(None, why, (p, s, list(kids)), self.iterations)
                for k in kids:
                    gg.move_subtree(k, p, s, solution[k])
                    self.loads.moment.pop(k, None)
                    self.loads.placed(k)
                self.placed.extend(kids)
                self.placed_movable.extend(kids)
            layer = [c for o in layer for c in children.get(o, [])]
        bad = check_changes(self.sp.g0, gg)  # the initial scene is valid: only what moved can break a rule
        if bad:
            return PoseOutcome(None, str(bad[0]), None, self.iterations)
        for o, balls in self.regions.items():
            for c, r in balls:
                if o in genome and np.linalg.norm(gg.pose[o][:3, 3] - c) < r:
                    why = f"{o} ends within {r:g} m of {np.round(c, 3).tolist()}, where the arm cannot take it"
                    p, s, _ = genome[o]
                    return PoseOutcome(None, why, (p, s, [o]), self.iterations)
        return PoseOutcome(gg, None, None, self.iterations)

    def place_surface(self, p: str, s: str, kids: list[str]) -> dict | None:
        """Poses ``{child: T_world}`` for the children ``kids`` of surface ``p:s``, or ``None``.

        Children whose placement the structure did not change first keep their
        pose relative to the parent while the others are placed around them; if
        that fails, all are placed afresh.
        """
        g0, gg, genome, faces = self.sp.g0, self.gg, self.genome, self.faces
        params, query = self.params, self.query
        unchanged = [k for k in kids if genome[k] == self.initial[k] and not self._in_zone(k)]
        T_keep = {}
        for k in unchanged:
            base = np.eye(4) if p == ROOT else gg.pose[p] @ tf.inverse(g0.pose[p])
            T_keep[k] = base @ g0.pose[k]
            gg.pose[k] = T_keep[k]
        Finv = tf.inverse(gg.surface_frame(p, s))
        keep = {k: np.array(tf.planar_of(Finv @ T_keep[k] @ tf.inverse(faces[k].rest))) for k in unchanged}
        support = p if p in genome else None  # a movable parent: it and the movable supports under it carry the load
        attempts = [([k for k in kids if k not in keep], unchanged), (list(kids), [])]
        if not unchanged:
            attempts = attempts[1:]
        for free, fixed in attempts:
            for k in fixed:
                self.loads.moment.pop(k, None)  # kept children sit at their kept pose now
            loads_below = self.loads.support_loads(support, fixed, params.com_margin)
            solution = None
            for window in self._windows(p, s, free, fixed):
                self.deadline.check()
                obstacles = self._obstacles_near(p, s, free, fixed, window)
                if obstacles is None:
                    break  # the whole surface is too crowded to pack at once: no proof of anything, a nogood
                prob = SurfaceProblem(
                    gg, p, s, free, fixed, obstacles, faces, params, query, loads_below,
                    keep_out_for(gg, p, self.zones), window=window,
                    excluded={k: self.regions[k] for k in free if k in self.regions},
                )  # fmt: skip
                if not free:
                    solution = None if any(prob.support_violations({})) else {}
                else:
                    solution, n = prob.solve(self.rng, keep, self.deadline)
                    self.iterations += n
                if solution is not None:
                    break
            if solution is not None and fixed:
                # kept children must not be in the way of what was placed around them
                check = SurfaceProblem(gg, p, s, fixed, [], self._obstacles_near(p, s, [], fixed), faces, params, query)
                if any(sd < 0 for k in fixed for sd, _ in check.pair_distances(k, T_keep[k], solution)):
                    solution = None
            if solution is not None:
                for k in fixed:
                    solution[k] = T_keep[k]
                return solution
        return None

    def _in_zone(self, k: str) -> bool:
        """Whether ``k`` (and what rides on it), where it stands in the initial scene, is in the way of a door's end."""
        if not self.zones and k not in self.regions:
            return False
        g0 = self.sp.g0
        if any(np.linalg.norm(g0.pose[k][:3, 3] - c) < r for c, r in self.regions.get(k, ())):
            return True
        zones = keep_out_for(g0, g0.parent[k], self.zones)
        if not zones:
            return False
        for x in g0.subtree(k):
            lo, hi = g0.world_aabb(x)
            for q in g0.nodes[x].primitives:
                M = g0.pose[x] @ q.frame
                for _c, z, Z in zones:
                    b = aabb(z, Z)
                    if np.any(b[0] > hi) or np.any(b[1] < lo):
                        continue
                    if self.query(q, M, z, Z) < -TOL.penetration:
                        return True
        return False

    def _reach(self, free: list[str]) -> float:
        """How far from its reference point the outline of any of ``free`` reaches (m)."""
        return max(float(np.abs(np.asarray(self.faces[k].outline.exterior.coords)).max()) for k in free)

    def _windows(self, p: str, s: str, free: list[str], fixed: list[str]) -> list:
        """Where on ``p:s`` to try to place ``free``: the whole surface, or first growing squares around them.

        A support surface with more than :data:`WINDOW_ABOVE` objects near it
        (a table holding thousands) is packed in a square around where the
        children are now, the square doubled until it holds the whole region:
        a packing costs what is near the window, not what the table holds.
        """
        surf = self.gg.node_surface(p, s)
        if not free or surf.is_contain or surf.region.unbounded:
            return [None]
        near = self._obstacles_near(p, s, free, fixed, None)
        if near is not None and len(near) <= WINDOW_ABOVE:
            return [None]
        poly = surf.region.polygon
        Finv = tf.inverse(self.gg.surface_frame(p, s))
        here = np.mean([(Finv @ self.gg.pose[k])[:2, 3] for k in free], axis=0)
        c = Point(here)
        if not poly.contains(c):
            c = shapely.ops.nearest_points(poly, c)[0]
        side = max(0.5, 8.0 * self._reach(free))
        out = []
        while True:
            w = shapely_box(c.x - side / 2, c.y - side / 2, c.x + side / 2, c.y + side / 2)
            if w.contains(poly):
                return [*out, None]
            if isinstance(poly.intersection(w), Polygon):
                out.append(w)
            side *= 2.0

    def _obstacles_near(self, p: str, s: str, free: list[str], fixed: list[str], window=None) -> list[str] | None:
        """The placed objects that children of ``p:s`` could touch, in placing order (the broad phase).

        Free children may go anywhere on the surface (or in ``window``); kept
        ones (``fixed``) stay where they are, so only what is near them counts
        when no child is free. ``None`` when more than :data:`CROWD_LIMIT` are near.
        """
        faces, margin = self.faces, self.params.d_safe + 0.05
        if free:
            height = max(faces[k].height for k in [*free, *fixed])
            # an overhanging child's outline may stick out of the region by its whole size; d_safe beyond that,
            # and in a window, as far as the optimiser's steps may take it
            reach = 2 * self._reach(free) + margin
            if window is not None:
                reach += self.params.iterations * self.params.step
            near = near_surface(self.gg, p, s, reach, height + margin, None if window is None else window.bounds)
        elif fixed:
            idx = self.gg.spatial_index()
            near = {o for k in fixed for o in idx.objects_near(idx.object_box(k), margin)}
        else:
            near = set()
        out = self.placed if near is None else [o for o in self.placed if o in near]
        return None if free and len(out) > CROWD_LIMIT else out


class _Loads:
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
        self.targets = np.empty(n, dtype=object)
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
        """Whether ``a`` rests on a support polygon; its frame and target (shrunk by the margin) stored on first use."""
        k = self.row[a]
        if self.targets[k] is None:
            why, Finv, support = support_region(self.gg, a)
            if why or support is None:
                self.targets[k] = False
            else:
                self.targets[k], self.Finv[k] = load_target(support, self.margin), Finv
        return self.targets[k] is not False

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
        return SupportLoads([self.ids[r] for r in rows], self.Finv[rows], tot[:, 0], tot[:, 1:], self.targets[rows])
