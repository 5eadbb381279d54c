"""Object pose synthesis (paper section III-B, Algorithm 1).

:func:`synthesize_poses` is Algorithm 1: the children of each supporting
surface of a structure are placed layer by layer, breadth first, each surface
by a :class:`.optimiser.SurfaceProblem` (a greedy packing of their outlines,
:mod:`.packing`, refined by the update of eqs. 8-9), with the movable supports
under it and what they carry kept as arrays (:mod:`.loads`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import Point, Polygon
from shapely.geometry import box as shapely_box

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, aabb
from ..graph import ROOT, ContactGraph
from ..graph.proximal import near_surface
from ..rules import check_changes
from ..tolerances import TOL
from ..utils import Deadline
from .keep_out import final_parts, keep_out, keep_out_for, swept_by_goal
from .loads import Loads, SupportLoads
from .optimiser import LIFT, PoseParams, SurfaceProblem
from .problem import SynthesisProblem
from .structure import Genome, initial_genome

__all__ = ["LIFT", "PoseOutcome", "PoseParams", "SupportLoads", "SurfaceProblem", "synthesize_poses"]

WINDOW_ABOVE = 150
"""Objects near a support surface above which its children are packed in a window around them first."""
CROWD_LIMIT = 2000
"""Objects near a placement above which it is not tried at all (one packing would take minutes, uninterruptibly)."""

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
    samples: int = 0
    """Candidate positions the packings tested (a work counter)."""
    polygons: int = 0
    """Inner-fit and no-fit polygons the packings built (a work counter)."""


def synthesize_poses(
    sp: SynthesisProblem,
    genome: Genome,
    rng: np.random.Generator,
    deadline: Deadline,
    params: PoseParams = PoseParams(),
    query: DistanceQuery | None = None,
    regions: dict | None = None,
    whole_swings: bool = False,
) -> PoseOutcome:
    """Algorithm 1: find poses for the structure ``genome``, breadth first, layer by layer.

    Children whose placement is unchanged keep their pose relative to their
    parent unless they are in the way (of what is placed around them, or of
    a door or drawer where it ends), in which case they are moved as little
    as the optimiser needs. ``regions`` maps an object to the
    ``(centre, radius)`` of each :class:`cgplus.constraints.ExcludedRegion` its frame's origin must stay out of.
    With ``whole_swings`` goal poses also keep out of the whole sweep of every door and drawer the plan may
    open or close (the cautious poses, tried when the task planner could not order the first ones).
    """
    return _Layers(sp, genome, rng, deadline, params, query or DistanceQuery(), regions, whole_swings).run()


class _Layers:
    """The state of Algorithm 1 on one structure: the goal scene so far and what is placed in it."""

    def __init__(self, sp, genome, rng, deadline, params, query, regions=None, whole_swings=False):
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
        self.loads = Loads(self.gg, genome)
        self.iterations = 0
        self.samples = 0
        self.polygons = 0
        # where a door or drawer ends is no place for goal objects; its swing is one only for a while, which the
        # task planner orders around (a place after the open or the close, motion.md)
        self.zones = final_parts(g0, sp.goal) if any(n.joint is not None for n in g0.nodes.values()) else {}
        if whole_swings and self.zones is not None:  # the cautious second try: clear of every swing the plan may use
            for c, zs in keep_out(g0, swept_by_goal(g0, sp.goal)).items():
                self.zones[c] = [*self.zones.get(c, []), *zs]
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
                    return PoseOutcome(None, why, (p, s, list(kids)), self.iterations, self.samples, self.polygons)
                for k in kids:
                    gg.move_subtree(k, p, s, solution[k])
                    self.loads.moment.pop(k, None)
                    self.loads.placed(k)
                self.placed.extend(kids)
                self.placed_movable.extend(kids)
            layer = [c for o in layer for c in children.get(o, [])]
        bad = check_changes(self.sp.g0, gg)  # the initial scene is valid: only what moved can break a rule
        if bad:
            return PoseOutcome(None, str(bad[0]), None, self.iterations, self.samples, self.polygons)
        for o, balls in self.regions.items():
            for c, r in balls:
                if o in genome and np.linalg.norm(gg.pose[o][:3, 3] - c) < r:
                    why = f"{o} ends within {r:g} m of {np.round(c, 3).tolist()}, where the arm cannot take it"
                    p, s, _ = genome[o]
                    return PoseOutcome(None, why, (p, s, [o]), self.iterations, self.samples, self.polygons)
        return PoseOutcome(gg, None, None, self.iterations, self.samples, self.polygons)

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
                    self.samples += prob.samples
                    self.polygons += prob.polygons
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
        """Whether ``k`` (or what rides on it) stands, in the initial scene, where a door ends or the arm cannot go."""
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
