"""Intermediate poses in free space (paper IV-C, "unspecified intermediate goals").

The paper re-runs the pose synthesis of III-B for these. This module finds
them in two ways, the first systematic, the second a fallback:

1. *Free space.* For a few yaws, the placements ``(x, y)`` of the object's
   rest frame that keep its outline (with its subtree's) inside the surface
   polygon and off the outlines already standing there are a polygon: the
   surface polygon eroded by the outline, minus every occupied outline grown
   by it (a Minkowski sum of convex hulls, with a small clearance). Its
   vertices (the object touching a neighbour or an edge, the tightest
   packing) and the centres of its largest inscribed circles are tried in
   turn; a narrow pocket that random samples rarely hit is found this way.
2. *Samples.* ``tries`` uniform samples ``(x, y, yaw)`` in the polygon.

Either way the object keeps its current resting face, and a candidate is
accepted only when it passes the rules (:class:`.feasibility.PlacementChecker`).
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.ops
from shapely.affinity import affine_transform, rotate, translate
from shapely.geometry import Polygon

from ..errors import InfeasibleGoal
from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph, RestingFace
from ..tolerances import TOL
from ..utils import rng as make_rng
from .feasibility import PlacementChecker

_UNBOUNDED_HALF = 1.0  # half-size (m) of the square searched around the object on an unbounded surface
CLEARANCE = 0.002
"""Gap (m) kept between a free-space candidate's outline and its neighbours' (R6 allows touching)."""
_BAND = 5e-4  # an obstacle must reach this far (m) above the surface plane to count on it
_MAX_CANDIDATES = 48  # free-space candidates per yaw
_FEW_SAMPLES = 16  # random samples after the free-space candidates when the outline fits the surface


class NoFreePose(InfeasibleGoal):
    """No collision-free stable pose was found on the surface (a search failure, not a proof)."""


def current_face(g: ContactGraph, obj: str) -> RestingFace:
    """The resting face of ``obj`` whose ``down`` points to world -z at its current pose.

    Falls back to the natural face when the object rests on none (it is tilted).
    """
    faces = g.nodes[obj].resting_faces
    if not faces:
        raise NoFreePose(f"{obj} has no resting face")
    return faces[g.current_face(obj)]


def _fully_supported(g: ContactGraph, obj: str, parent: str, surface: str, box: np.ndarray) -> bool:
    """Whether the bottom of ``obj``'s world AABB ``box`` ``(2, 3)`` lies inside the surface polygon."""
    region = g.node_surface(parent, surface).region
    if region.unbounded:
        return True
    corners = np.array([[x, y, box[0, 2]] for x in box[:, 0] for y in box[:, 1]])
    local = tf.apply(tf.inverse(g.surface_frame(parent, surface)), corners)
    return bool(np.all(shapely.contains_xy(region.polygon, local[:, 0], local[:, 1])))


# -- free space ------------------------------------------------------------------


def _affine(M: np.ndarray) -> list[float]:
    """Shapely's 2D affine parameters of the xy part of a ``(4, 4)`` transform."""
    return [M[0, 0], M[0, 1], M[1, 0], M[1, 1], M[0, 3], M[1, 3]]


def shadow(g: ContactGraph, obj: str, frame: np.ndarray, checker: PlacementChecker | None = None) -> Polygon:
    """The outline ``obj`` occupies, in the xy plane of ``frame`` (world ``(4, 4)``, +z up).

    Its resting face's outline at its pose when it rests upright on a level
    surface; otherwise the rectangle of its world AABB (conservative).
    """
    inv = tf.inverse(frame)
    faces = g.nodes[obj].resting_faces
    if faces:
        face = faces[g.current_face(obj)]
        rest_world = g.pose[obj] @ tf.inverse(face.rest)
        if rest_world[2, 2] > 1.0 - 1e-6:
            return affine_transform(face.outline, _affine(inv @ rest_world))
    b = checker.box(g, obj) if checker is not None else g.world_aabb(obj)
    corners = np.array([[x, y, b[0, 2]] for x in b[:, 0] for y in b[:, 1]])
    return shapely.convex_hull(shapely.multipoints(tf.apply(inv, corners)[:, :2]))


def _minkowski(a: Polygon, b: Polygon) -> Polygon:
    """``a (+) b`` of the convex hulls of two polygons."""
    pa = shapely.get_coordinates(a.convex_hull)[:-1]
    pb = shapely.get_coordinates(b.convex_hull)[:-1]
    # the vectorised constructor: MultiPoint() of a few dozen points costs more than the hull
    return shapely.convex_hull(shapely.multipoints((pa[:, None, :] + pb[None, :, :]).reshape(-1, 2)))


_FREE_SIZE = 256
"""Free regions each scene remembers (its :attr:`~cgplus.graph.ContactGraph.memo`), the oldest forgotten first."""


def free_region(
    g: ContactGraph,
    obj: str,
    parent: str,
    surface: str,
    yaw: float,
    *,
    checker: PlacementChecker | None = None,
    clearance: float = CLEARANCE,
    obstacles: bool = True,
    window: tuple[float, float, float, float] | None = None,
) -> Polygon:
    """The placements ``(x, y)`` at ``yaw`` (surface frame) where ``obj``'s subtree fits free on the surface.

    ``(x, y, yaw)`` is the pose of ``obj``'s rest frame on its current face
    (as in :meth:`ContactGraph.placement`). The subtree's outline must lie in
    the surface polygon and keep ``clearance`` from the outline of every
    object (not in the subtree, nor the surface's owner and what is below it)
    that reaches into the height the subtree will take above the plane
    (with ``obstacles=False``, only the surface polygon counts). With
    ``window`` ``(x0, y0, x1, y1)`` (surface frame) only placements in that
    rectangle are looked for, against the objects near it (the broad phase).

    Returns
    -------
    shapely.Polygon or MultiPolygon
        Possibly empty. Exact for convex outlines and a convex surface polygon;
        otherwise the candidates it gives are still checked by the rules.

    Notes
    -----
    Remembered per configuration: the sort's repair loop (paper IV-C) sorts
    again from the start and asks for the same aside in the same scene. The
    scene remembers it (:attr:`ContactGraph.memo`, shared by its copies),
    keyed by what the region depends on: the (never mutated,
    :func:`cgplus.graph.contact_graph.frozen_pose`) pose arrays by identity,
    the parents, the joint values and the arguments; the entry keeps those
    arrays alive so that no identity is reused while it is remembered.
    """
    memo = g.memo.setdefault("free_region", {})
    poses = tuple(g.pose.values())
    opts = (float(clearance), bool(obstacles), checker is None, window)  # a checker's boxes are the broad phase's
    key = (obj, parent, surface, float(yaw), opts, tuple(g.pose), tuple(map(id, poses)))
    key += (tuple(g.parent.items()), tuple(g.q.items()))
    hit = memo.get(key)
    if hit is not None:
        return hit[1]
    out = _free_region(
        g, obj, parent, surface, yaw, checker=checker, clearance=clearance, obstacles=obstacles, window=window
    )
    if len(memo) >= _FREE_SIZE:
        del memo[next(iter(memo))]  # the oldest
    memo[key] = (poses, out)
    return out


def _free_region(
    g: ContactGraph,
    obj: str,
    parent: str,
    surface: str,
    yaw: float,
    *,
    checker: PlacementChecker | None = None,
    clearance: float = CLEARANCE,
    obstacles: bool = True,
    window: tuple[float, float, float, float] | None = None,
) -> Polygon:
    """:func:`free_region`, computed."""
    S = g.surface_frame(parent, surface)
    if S[2, 2] < TOL.cos_angle:  # a side face (an "auto" table's): nothing stands on it
        return Polygon()
    face = current_face(g, obj)
    sub = g.subtree(obj)
    subset = set(sub)
    rest_world = g.pose[obj] @ tf.inverse(face.rest)
    mine = shapely.union_all([shadow(g, o, rest_world, checker) for o in sub]).convex_hull
    F = rotate(mine, yaw, origin=(0.0, 0.0), use_radians=True)
    region = g.node_surface(parent, surface).region
    fv = np.asarray(F.exterior.coords)[:-1]
    if region.unbounded:
        c = (tf.inverse(S) @ g.pose[obj][:, 3])[:2]
        lo, hi = c - _UNBOUNDED_HALF, c + _UNBOUNDED_HALF
        inner = shapely.box(lo[0], lo[1], hi[0], hi[1])
    else:
        inner = shapely.intersection_all([translate(region.polygon, -x, -y) for x, y in fv])
    if window is not None:
        inner = inner.intersection(shapely.box(*window))
    if inner.is_empty or not obstacles:
        return inner
    # height the subtree takes above its base, from its boxes (orientation is kept)
    boxes = np.stack([checker.box(g, o) if checker else g.world_aabb(o) for o in sub])
    height = float(boxes[:, 1, 2].max() - boxes[:, 0, 2].min())
    z0 = float(S[2, 3])
    below = {parent, *g.ancestors(parent)} if parent != ROOT else set()
    neg = Polygon(-fv)
    grown = []
    ibox = inner.bounds
    Sinv = tf.inverse(S)
    flo, fhi = fv.min(axis=0), fv.max(axis=0)
    if window is None:
        pool = g.nodes
    else:  # what can reach into the window: its placements' outlines, in the world, from the spatial index
        corners = np.array([[x, y, z] for x in ibox[::2] for y in ibox[1::2] for z in (0.0, height)])
        w = corners @ S[:3, :3].T + S[:3, 3]
        reach = float(np.abs(fv).max()) + clearance + 0.01
        pool = g.spatial_index().objects_near(np.stack([w.min(axis=0), w.max(axis=0)]), reach)
    for o in pool:
        if o in subset or o in below or g.parent.get(o) is None:
            continue
        b = checker.box(g, o) if checker else g.world_aabb(o)
        if b[1, 2] <= z0 + _BAND or b[0, 2] >= z0 + height:
            continue
        # the shadow lies in the box's, so its grown outline in the box's grown alike: far ones need no shadow
        # (a fixture's shadow asks for its resting faces, which nothing else needs)
        corners = tf.apply(Sinv, np.array([[x, y, z] for x in b[:, 0] for y in b[:, 1] for z in b[:, 2]]))[:, :2]
        lo, hi = corners.min(axis=0) - fhi - clearance, corners.max(axis=0) - flo + clearance
        if lo[0] > ibox[2] or hi[0] < ibox[0] or lo[1] > ibox[3] or hi[1] < ibox[1]:
            continue
        sh = shadow(g, o, S, checker)
        C = _minkowski(sh, neg).buffer(clearance, quad_segs=2)
        cb = C.bounds
        if cb[0] > ibox[2] or cb[2] < ibox[0] or cb[1] > ibox[3] or cb[3] < ibox[1]:
            continue
        grown.append(C)
    free = inner.difference(shapely.union_all(grown)) if grown else inner
    return free


WINDOW_ABOVE = 150
"""Objects on a surface above which free space is looked for in squares around the object first."""
CROWD_LIMIT = 2000
"""Objects on a surface above which its whole free space is not computed (the samples remain)."""


def _windows(g: ContactGraph, obj: str, parent: str, surface: str) -> list:
    """Where :func:`free_region` looks on ``parent:surface``: all of it, or growing squares around ``obj`` first.

    On a surface holding more than :data:`WINDOW_ABOVE` objects (a table of
    thousands) the free space of the whole polygon is a union of thousands
    of outlines, seconds of geometry that cannot be interrupted; a square
    around where the object is (projected onto the surface), doubled until
    it holds the polygon, costs what is near it. The whole polygon is left
    out above :data:`CROWD_LIMIT` objects (nothing is proven by a free pose
    not found: the samples are still tried).
    """
    region = g.node_surface(parent, surface).region
    if region.unbounded:
        return [None]
    S = g.surface_frame(parent, surface)
    poly = region.polygon
    x0, y0, x1, y1 = poly.bounds
    corners = np.array([[x, y, 0.0] for x in (x0, x1) for y in (y0, y1)])
    w = corners @ S[:3, :3].T + S[:3, 3]
    box = np.stack([w.min(axis=0), w.max(axis=0)])
    box[1, 2] += 1.0  # what stands on it
    crowd = len(g.spatial_index().objects_near(box, 0.01))
    if crowd <= WINDOW_ABOVE:
        return [None]
    here = (tf.inverse(S) @ g.pose[obj][:, 3])[:2]
    c = shapely.Point(here)
    if not poly.contains(c):
        c = shapely.ops.nearest_points(poly, c)[0]
    lo, hi = g.world_aabb(obj)
    side = max(0.5, 6.0 * float(np.linalg.norm(hi[:2] - lo[:2])))
    out = []
    while side < max(x1 - x0, y1 - y0):
        out.append((c.x - side / 2, c.y - side / 2, c.x + side / 2, c.y + side / 2))
        side *= 2.0
    return out if crowd > CROWD_LIMIT else [*out, None]


def free_candidates(free, limit: int = _MAX_CANDIDATES) -> np.ndarray:
    """Points ``(k, 2)`` to try in a free region: every component's vertices, then its inscribed centre.

    Vertices come first (the object against a neighbour or an edge packs
    the surface tightly, leaving the most room for later), bottom-left
    first; a long list is thinned evenly to ``limit``.
    """
    if free.is_empty:
        return np.empty((0, 2))
    parts = [p for p in getattr(free, "geoms", [free]) if isinstance(p, Polygon) and not p.is_empty]
    verts, centres = [], []
    for p in sorted(parts, key=lambda p: -p.area):
        ring = np.asarray(p.exterior.coords)[:-1]
        verts.extend(ring[np.lexsort((ring[:, 0], ring[:, 1]))])
        if p.area > 0:
            line = shapely.maximum_inscribed_circle(p, tolerance=1e-4)
            centres.append(np.asarray(line.coords[0]))
        else:
            centres.append(np.asarray(p.representative_point().coords[0]))
    pts = np.asarray(verts) if verts else np.empty((0, 2))
    if len(pts) > limit:
        pts = pts[np.linspace(0, len(pts) - 1, limit).round().astype(int)]
    return np.vstack([pts, np.asarray(centres)]) if centres else pts


def _yaws(g: ContactGraph, obj: str, S: np.ndarray, face: RestingFace) -> list[float]:
    """The current yaw of ``obj`` in the surface frame first, then the surface's axes and diagonal."""
    rel = tf.inverse(S) @ g.pose[obj] @ tf.inverse(face.rest)
    cur = float(np.arctan2(rel[1, 0], rel[0, 0]))
    out: list[float] = []
    for y in (cur, 0.0, np.pi / 2, np.pi / 4):
        if all(abs(np.angle(np.exp(1j * (y - u)))) > 1e-6 for u in out):
            out.append(y)
    return out


def temporary_tops(g: ContactGraph, exclude: set, later: list[set]) -> list[tuple[str, str]]:
    """Upward support surfaces ``(object, surface)`` that may hold something for a while.

    Every level, non-contain surface with nothing on it (a clear top, as in
    blocksworld) of a movable object that stands (not held, nor on
    something held) and is not in ``exclude``; fixtures hold things for a
    while only when the scene names them ``swap``. Ranked: objects in
    none of the sets ``later`` first, then those in ``later[0]``, then
    ``later[1]`` ...; each rank by name.
    """
    held = g.in_hand()
    out = []
    for o in sorted(g.nodes):
        if o in exclude or o in held or not g.nodes[o].movable:
            continue
        for s in g.nodes[o].surfaces:
            if s.is_contain or s.region.unbounded:
                continue
            if g.surface_frame(o, s.name)[2, 2] < TOL.cos_angle or g.children_on(o, s.name):
                continue
            out.append((o, s.name))
    rank = lambda o: next((k + 1 for k, s in enumerate(later) if o in s), 0)  # noqa: E731
    return sorted(out, key=lambda t: rank(t[0]))


# -- the search ------------------------------------------------------------------


def find_free_pose(
    g: ContactGraph,
    obj: str,
    parent: str,
    surface: str,
    rng=None,
    tries: int = 200,
    *,
    avoid: np.ndarray | None = None,
    checker: PlacementChecker | None = None,
    full_support: bool = False,
    free_space: bool = True,
    cache: dict | None = None,
    deadline=None,
    reject=None,
) -> np.ndarray:
    """A world pose ``(4, 4)`` for ``obj`` (with its subtree) on ``parent:surface`` that passes R4-R6.

    Parameters
    ----------
    g : ContactGraph
        The current scene; ``obj`` may be held. Not modified.
    obj, parent, surface : str
        What to put down, and where.
    rng : int or numpy.random.Generator, optional
        Source of the samples (``cgplus.utils.rng``).
    tries : int
        Number of random samples after the free-space candidates (at most
        16 when the outline fits the surface at some yaw tried).
    avoid : (k, 2, 3) float, optional
        World AABBs the subtree should not overlap (future goal placements).
    checker : PlacementChecker, optional
        Shared AABB cache and coal query.
    full_support : bool
        Accept only poses where ``obj``'s base lies wholly on the surface (its
        AABB within the polygon), so lifting things off its subtree later
        cannot tip it.
    free_space : bool
        Try the candidates of the free region (:func:`free_region`) before
        the samples.
    cache : dict, optional
        Free regions already computed for this scene and object (keyed by
        surface and yaw), shared by calls that differ only in ``avoid`` or
        ``full_support``.
    deadline : cgplus.utils.Deadline, optional
        Checked between samples: raises :class:`cgplus.errors.PlanningTimeout` once spent.
    reject : callable, optional
        ``reject(T)`` true for a world pose ``T`` of ``obj`` that may not be taken (an excluded region).

    Raises
    ------
    NoFreePose
        When no candidate and no sample passes (nothing is proven by that).
    """
    gen = make_rng(rng)
    checker = checker or PlacementChecker()
    face = current_face(g, obj)
    region = g.node_surface(parent, surface).region

    sub = g.subtree(obj)
    inv_o = tf.inverse(g.pose[obj])

    def accept(x: float, y: float, yaw: float) -> np.ndarray | None:
        T = g.placement(parent, surface, face, float(x), float(y), float(yaw))
        if reject is not None and reject(T):
            return None
        if avoid is not None and len(avoid):
            # the subtree's boxes at the candidate, before any copy: most candidates stop here
            M = T @ inv_o
            boxes = np.stack([g.nodes[o].world_aabb(M @ g.pose[o]) for o in sub])
            blo, bhi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
            if np.any(np.all((avoid[:, 0] < bhi) & (avoid[:, 1] > blo), axis=1)):
                return None
        trial = g.copy()
        trial.move_subtree(obj, parent, surface, T)
        if full_support and not _fully_supported(trial, obj, parent, surface, checker.box(trial, obj)):
            return None
        return T if checker.after_place(trial, obj).ok else None

    fits = False  # whether some yaw keeps the whole outline on the surface: then free space is (nearly) exhaustive
    if free_space:
        S = g.surface_frame(parent, surface)
        windows = _windows(g, obj, parent, surface)
        for yaw in _yaws(g, obj, S, face):
            key = (obj, parent, surface, yaw)
            if cache is None or key not in cache:
                free = Polygon()
                for window in windows:  # the first one with room: near the object, then wider
                    if deadline is not None:
                        deadline.check()
                    free = free_region(g, obj, parent, surface, yaw, checker=checker, window=window)
                    if not free.is_empty:
                        break
                room = not free.is_empty or not free_region(g, obj, parent, surface, yaw, obstacles=False).is_empty
                pts = free_candidates(free)
                if not len(pts) and not region.unbounded:
                    # no placement keeps the whole outline on the surface (a block on a block of its size): centred
                    c = region.polygon.centroid
                    pts = np.array([[c.x, c.y]])
                if cache is not None:
                    cache[key] = (room, pts)
            else:
                room, pts = cache[key]
            fits = fits or room
            for x, y in pts:
                T = accept(x, y, yaw)
                if T is not None:
                    return T
    if region.unbounded:
        F = g.surface_frame(parent, surface)
        c = np.linalg.solve(F, np.append(g.pose[obj][:3, 3], 1.0))[:2]
        lo, hi = c - _UNBOUNDED_HALF, c + _UNBOUNDED_HALF
    else:
        b = region.bounds()
        lo, hi = np.array(b[:2]), np.array(b[2:])
    # samples still find what free space leaves out (other yaws, overhanging poses), but where the outline fits
    # the surface they rarely find what the free region has not: a few only
    samples = min(tries, _FEW_SAMPLES) if fits else tries
    for k in range(samples):
        if deadline is not None and k % 16 == 0:
            deadline.check()
        x, y = gen.uniform(lo, hi)
        yaw = float(gen.uniform(-np.pi, np.pi))
        if not region.unbounded and not shapely.contains_xy(region.polygon, x, y):
            continue
        T = accept(x, y, yaw)
        if T is not None:
            return T
    what = "free-space candidates and " if free_space else ""
    raise NoFreePose(f"no free pose for {obj} on {parent}:{surface} after {what}{samples} samples")
