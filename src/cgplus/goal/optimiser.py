"""The pose optimiser of Algorithm 1 (paper section III-B, eqs. 5, 8-9) on one supporting surface.

A :class:`SurfaceProblem` holds the free children of one surface, the
objects already placed around them and the movable supports they load
(:mod:`.loads`). Its :meth:`SurfaceProblem.solve` starts from a greedy
packing of their outlines (:mod:`.packing`), then refines the planar poses
``(x, y, yaw)``: each child moves along the sum of unit vectors away from the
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
from shapely import affinity
from shapely.geometry import Point, Polygon
from shapely.geometry import box as shapely_box

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, aabb
from ..graph import ROOT, ContactGraph
from ..tolerances import TOL
from ..utils import Deadline
from .loads import NO_LOADS, SupportLoads
from .packing import Packing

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
class SurfaceProblem(Packing):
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
            # and the optimiser see is only the obstacles near this window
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
        self.samples = 0  # candidate positions tested by the packing (a work counter)
        self.polygons = 0  # inner-fit and no-fit polygons the packing built (a work counter)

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
        Finv, mass, moment = loads.Finv, loads.mass, loads.moment
        m, mom = 0.0, np.zeros(3)
        for o in self.free:
            mo = self.g.nodes[o].mass
            m += mo
            mom = mom + mo * tf.apply(T[o], np.asarray(self.g.nodes[o].com, float)[None])[0]
        com = (moment + mom) / (mass + m)[:, None]
        local = np.einsum("kij,kj->ki", Finv[:, :3, :3], com) + Finv[:, :3, 3]
        inside = loads.inside(local[:, :2])
        out = []
        for i in np.flatnonzero(~inside):
            c, target = local[i, :2], loads.target(i)
            dist = target.distance(Point(c)) + self.params.com_margin
            q = target.centroid
            d_anc = np.array([q.x - c[0], q.y - c[1], 0.0])
            # that direction in the world, then in this surface's frame
            d_world = np.linalg.inv(Finv[i, :3, :3]) @ d_anc
            d = (self.Finv[:3, :3] @ d_world)[:2]
            n = np.linalg.norm(d)
            out.append((dist, d / n if n > 1e-12 else np.zeros(2)))
        return out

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
        for i, (Finv, mass, moment) in enumerate(zip(loads.Finv, loads.mass, loads.moment)):
            target = loads.target(i)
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
