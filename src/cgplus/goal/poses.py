"""Object pose synthesis (paper section III-B, Algorithm 1).

Children of each supporting surface are placed layer by layer, breadth first.
On one surface the free children's planar poses ``(x, y, yaw)`` are pushed
apart by the update of eqs. (8)-(9): each child moves along the sum of unit
vectors away from the objects it is too close to, weighted by the hinge loss
of eq. (5) on their signed distance, plus a pull back into the supporting
region (the signed distance field of section II-B), plus Gaussian noise whose
scale decays at rate ``gamma``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, aabb
from ..graph import ROOT, ContactGraph
from ..tolerances import TOL
from ..utils import Deadline

LIFT = 2.5e-3
"""Children are tested lifted this far off their surface, so resting contact is not a collision."""


@dataclass(frozen=True)
class PoseParams:
    """Parameters of the pose optimiser."""

    d_safe: float = 0.01
    """Safety distance of the hinge loss, eq. (5)."""
    clearance: float = 0.5e-3
    """Converged when every pair is at least this far apart (with the lift)."""
    step: float = 0.02
    """Step size delta."""
    sigma: float = 0.5
    """Initial noise scale sigma, relative to the step."""
    gamma: float = 0.97
    """Noise decay rate per iteration."""
    iterations: int = 100
    restarts: int = 4
    margin: float = 1e-3
    """Footprints stay this far inside their region."""


class SurfaceProblem:
    """Free children on one surface, the objects already placed around them, and their losses."""

    def __init__(self, g: ContactGraph, parent: str, surface: str, free: list[str], fixed: list[str],
                 obstacles: list[str], faces: dict, params: PoseParams, query: DistanceQuery):
        self.g, self.parent, self.surface = g, parent, surface
        self.free, self.fixed, self.faces, self.params, self.query = free, fixed, faces, params, query
        self.F = g.surface_frame(parent, surface)
        self.Finv = tf.inverse(self.F)
        self.surf = g.node_surface(parent, surface)
        self.lift = tf.translation(self.F[:3, 2] * LIFT)
        # static geometry: world primitives of obstacles and fixed children, with their AABBs
        prims = []
        for o in [*obstacles, *fixed]:
            T = g.pose[o]
            for p in g.nodes[o].primitives:
                M = (self.lift @ T if o in fixed else T) @ p.frame
                prims.append((o, p, M))
        self.static = prims
        self.static_boxes = np.stack([aabb(p, M) for _, p, M in prims]) if prims else np.zeros((0, 2, 3))
        region = self.surf.region
        self.region = region
        if region.unbounded:
            self.centre = np.zeros(2)
        else:
            c = region.polygon.representative_point() if not region.polygon.centroid.within(region.polygon) \
                else region.polygon.centroid
            self.centre = np.array([c.x, c.y])
        self.contain_box = self.surf.box
        self.parent_inv = None if parent == ROOT else tf.inverse(g.pose[parent])

    def world(self, o: str, x: np.ndarray) -> np.ndarray:
        return self.F @ tf.planar(x[0], x[1], x[2]) @ self.faces[o].rest

    def region_violation(self, o: str, T: np.ndarray) -> tuple[float, np.ndarray]:
        """How far (m) the footprint of ``o`` at ``T`` leaves its region, and the direction back in (2,)."""
        fp = np.asarray(self.faces[o].footprint.exterior.coords)[:-1]
        rest_inv = tf.inverse(self.faces[o].rest)
        pts = tf.apply(self.Finv @ T @ rest_inv, np.column_stack([fp, np.zeros(len(fp))]))[:, :2]
        worst = 0.0
        if not self.region.unbounded:
            sd = self.region.sdf(pts) + self.params.margin + TOL.footprint_buffer
            worst = max(worst, float(sd.max()))
        if self.contain_box is not None:
            lo, hi = self.contain_box
            b = self.g.nodes[o].world_aabb(self.parent_inv @ T)
            over = max(float(np.max(lo[:2] - b[0, :2])), float(np.max(b[1, :2] - hi[:2])))
            worst = max(worst, over + self.params.margin)
        centre = pts.mean(axis=0)
        d = self.centre - centre
        n = np.linalg.norm(d)
        return worst, (d / n if n > 1e-12 else np.zeros(2))

    def pair_distances(self, o: str, T: np.ndarray, others: dict[str, np.ndarray]) -> list[tuple[float, np.ndarray]]:
        """Signed distances of ``o`` at ``T`` to the static geometry and the other free children.

        Returns ``(sd, p_other_xy)`` per nearby object (the closest pair of primitives).
        """
        out = []
        prims = [(p, self.lift @ T @ p.frame) for p in self.g.nodes[o].primitives]
        boxes = np.stack([aabb(p, M) for p, M in prims])
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        margin = self.params.d_safe
        best: dict[str, tuple[float, np.ndarray]] = {}
        if len(self.static_boxes):
            hit = np.all((self.static_boxes[:, 0] <= hi + margin) & (self.static_boxes[:, 1] >= lo - margin), axis=1)
            for j in np.flatnonzero(hit):
                who, q, M = self.static[j]
                for p, P in prims:
                    sd = self.query(p, P, q, M)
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
                for p, P in prims:
                    sd = self.query(p, P, q, M)
                    if other not in best or sd < best[other][0]:
                        best[other] = (sd, M[:3, 3])
        for who, (sd, c) in best.items():
            if who == self.parent and sd >= self.params.clearance:
                continue  # resting on its support is not a proximal conflict; only its walls are
            out.append((sd, tf.apply(self.Finv, c[None])[0, :2]))
        return out

    def initial(self, o: str, rng: np.random.Generator, keep: bool) -> np.ndarray:
        if keep:
            T = self.g.pose[o]
            x, y, yaw = tf.planar_of(self.Finv @ T @ tf.inverse(self.faces[o].rest))
            return np.array([x, y, yaw])
        if self.region.unbounded:
            return np.array([*(rng.normal(0, 0.3, 2)), rng.uniform(-np.pi, np.pi)])
        minx, miny, maxx, maxy = self.region.bounds()
        xy = self.centre + rng.uniform(-0.5, 0.5, 2) * [maxx - minx, maxy - miny] * 0.6
        yaw = float(rng.choice([0.0, np.pi / 2])) if rng.random() < 0.7 else float(rng.uniform(-np.pi, np.pi))
        return np.array([xy[0], xy[1], yaw])

    def solve(self, rng: np.random.Generator, keep: set[str], deadline: Deadline) -> tuple[dict | None, int]:
        """Run the stochastic optimiser; returns ``({obj: T_world}, iterations)`` or ``(None, iterations)``."""
        P = self.params
        total_iter = 0
        for restart in range(P.restarts):
            x = {o: self.initial(o, rng, o in keep and restart == 0) for o in self.free}
            sigma = P.sigma
            for it in range(P.iterations):
                total_iter += 1
                if total_iter % 20 == 0:
                    deadline.check()
                T = {o: self.world(o, x[o]) for o in self.free}
                moves, ok = {}, True
                for o in self.free:
                    pairs = self.pair_distances(o, T[o], T)
                    losses = [max(0.0, 1.0 - sd / P.d_safe) for sd, _ in pairs]
                    bad = any(sd < P.clearance for sd, _ in pairs)
                    viol, inward = self.region_violation(o, T[o])
                    total = sum(losses) + 1e-12
                    mu = np.zeros(2)
                    for (sd, c), L in zip(pairs, losses):
                        if L > 0:
                            d = x[o][:2] - c
                            n = np.linalg.norm(d)
                            mu += L / total * (d / n if n > 1e-9 else rng.normal(size=2))
                    if viol > 0:
                        ok = False
                        mu += inward * min(1.0, viol / P.step + 0.5)
                    if bad:
                        ok = False
                    moves[o] = (mu, bad or viol > 0)
                if ok:
                    return T, total_iter
                for o, (mu, unhappy) in moves.items():
                    if not unhappy:
                        continue
                    noise = rng.normal(size=2) * sigma
                    x[o][:2] += P.step * (mu + noise)
                    if rng.random() < 0.2:
                        x[o][2] += rng.normal() * sigma * 0.5
                sigma *= P.gamma
        return None, total_iter
