"""Physical rules R4 (stable), R5 (contain), R6 (collision) of formats.md.

R4 is paper eq. (2): the centre of mass of a child with all its descendants,
projected along gravity, lies in the convex hull of the overlap of the
parent's region and the child's contact footprint. R5 is eq. (3), with the
container's interior box as ``B_p``. R6 is eq. (1) with the 1 mm tolerance.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, PrimitiveBatch, aabb
from ..geometry.primitives import CIRCLE_SEGMENTS
from ..graph import ContactGraph, articulation
from ..graph.proximal import penetrating_pairs, penetrating_primitives
from ..tolerances import TOL

_UP = np.array([0.0, 0.0, 1.0])
_SIN_ANGLE = np.sin(TOL.angle)


def _posed_primitives(g: ContactGraph, obj: str, frame_inv: np.ndarray):
    T = frame_inv @ g.pose[obj]
    return [(p, T @ p.frame) for p in g.nodes[obj].primitives]


def _contact(g: ContactGraph, obj: str):
    """``(why_not, Finv, hull, region)``: the unbuffered contact hull of ``obj`` in its surface frame."""
    parent, sname = g.parent[obj], g.surface[obj]
    try:
        surf = g.node_surface(parent, sname)
    except KeyError:
        return f"{parent} has no surface {sname!r}", np.eye(4), None, None
    F = g.surface_frame(parent, sname)
    normal = F[:3, 2]
    if normal @ _UP < TOL.cos_angle:
        return (
            f"surface {parent}:{sname} is tilted {np.degrees(tf.angle_between(normal, _UP)):.1f} deg from up",
            np.eye(4),
            None,
            None,
        )
    Finv = tf.inverse(F)
    posed = _posed_primitives(g, obj, Finv)
    down = np.array([[0.0, 0.0, -1.0]])
    lows = np.array([-p.support(down @ M[:3, :3])[0] + M[2, 3] for p, M in posed])
    low = float(lows.min())
    if abs(low) > TOL.contact:
        return f"lowest point is {low * 1000:+.1f} mm from the plane of {parent}:{sname} (limit 2 mm)", Finv, None, None
    touching = [(p, M) for (p, M), lz in zip(posed, lows) if lz <= TOL.contact]
    if not any(_rests_on_face(p, M) for p, M in touching):
        return f"rests on an edge or a point, not on a face, on {parent}:{sname}", Finv, None, None
    pts = []
    for p, M in touching:
        local_down = M[:3, :3].T @ down[0]
        cand = np.vstack([p.points, p.support_point(local_down)[None]])
        w = tf.apply(M, cand)
        pts.append(w[np.abs(w[:, 2]) <= TOL.contact][:, :2])
    hull = shapely.convex_hull(shapely.multipoints(np.vstack(pts)))
    return None, Finv, hull, surf.region.polygon


class ContactCache:
    """The contact of each object on its parent's surface, reused while neither pose changes.

    The contact (the footprint hull in the surface frame, R4) depends only on
    the object's pose, its parent's pose and the surface: loading an object
    changes the centre of mass it carries, not its contact. Poses are
    replaced, never mutated (:func:`cgplus.graph.contact_graph.frozen_pose`),
    so an entry holds the arrays it was computed from and is stale when
    either is another array (or either object another node). One entry per
    object: memory stays linear.
    """

    def __init__(self):
        self._hits: dict[str, tuple] = {}

    def get(self, g: ContactGraph, obj: str) -> _Contact:
        parent, sname = g.parent[obj], g.surface[obj]
        To, Tp, node, pnode = g.pose[obj], g.pose.get(parent), g.nodes[obj], g.nodes.get(parent)
        hit = self._hits.get(obj)
        if (
            hit is not None
            and hit[0] is To
            and hit[1] is Tp
            and hit[2] is node
            and hit[3] is pnode
            and hit[4] == (parent, sname)
        ):
            return hit[5]
        out = _Contact(*_contact(g, obj))
        self._hits[obj] = (To, Tp, node, pnode, (parent, sname), out)
        return out


class _Contact:
    """``_contact``'s answer with the polygons R4 and the stability margin derive from it, computed once."""

    __slots__ = ("why", "Finv", "hull", "region", "_r4", "_real", "_inner")

    def __init__(self, why, Finv, hull, region):
        self.why, self.Finv, self.hull, self.region = why, Finv, hull, region
        self._r4 = self._real = None
        self._inner: dict[float, object] = {}

    def r4_support(self) -> tuple[object, float, bool]:
        """``(polygon, slack, empty)``: R4's support (prepared), what to subtract from distances, whether it is empty.

        Empty when the footprint misses the region.
        """
        if self._r4 is None:
            hull, region = self.hull, self.region
            if region is None or region.contains(hull):
                # the footprint lies on the surface: its buffer is the support, no polygon operations needed
                poly, slack = hull, TOL.footprint_buffer
            else:
                buffered = hull.buffer(TOL.footprint_buffer, quad_segs=4)
                poly, slack = shapely.convex_hull(shapely.intersection(region, buffered)), 0.0
            shapely.prepare(poly)
            self._r4 = (poly, slack, bool(poly.is_empty))
        return self._r4

    def real_support(self):
        """The real contact: the unbuffered hull on the surface region (:func:`contact_stability`)."""
        if self._real is None:
            hull, region = self.hull, self.region
            self._real = hull if region is None else shapely.convex_hull(shapely.intersection(region, hull))
        return self._real

    def real_inner(self, margin: float):
        """The points at least ``margin`` inside the real contact (prepared; empty if there are none)."""
        inner = self._inner.get(margin)
        if inner is None:
            # a convex polygon shrunk by margin: exactly the points whose depth is at least margin
            inner = self._inner[margin] = self.real_support().buffer(-margin)
            shapely.prepare(inner)
        return inner


def _contact_of(g: ContactGraph, obj: str, contacts: ContactCache | None) -> _Contact:
    return contacts.get(g, obj) if contacts is not None else _Contact(*_contact(g, obj))


def support_region(g: ContactGraph, obj: str) -> tuple[str | None, np.ndarray, object]:
    """The support of ``obj``: ``(why_not, Finv, polygon)``.

    ``polygon`` is the convex hull of the overlap of the parent's surface region
    and the contact footprint of ``obj`` (paper eq. 2's ``phi_{p cap c}``), in the
    surface frame whose inverse is ``Finv``. ``why_not`` explains, when it is not
    ``None``, why ``obj`` does not rest on the surface at all (tilted surface,
    not touching, resting on an edge).
    """
    why, Finv, hull, region = _contact(g, obj)
    if why:
        return why, Finv, None
    footprint = hull.buffer(TOL.footprint_buffer, quad_segs=4)
    support = footprint if region is None else shapely.convex_hull(shapely.intersection(region, footprint))
    if support.is_empty:
        return f"contact footprint does not overlap surface {g.parent[obj]}:{g.surface[obj]}", Finv, None
    return None, Finv, support


def _drawer_out(g: ContactGraph, obj: str) -> bool:
    """Whether ``obj`` is a drawer (``part: "all"``) out of its closed configuration: its joint holds it."""
    j = g.nodes[obj].joint
    return j is not None and j.moves_all and articulation.joint_value(g, obj) != 0.0


def stability_violation(
    g: ContactGraph, obj: str, *, com: np.ndarray | None = None, contacts: ContactCache | None = None
) -> str | None:
    """Why ``obj`` does not rest stably on its parent's surface (R4), or ``None`` if it does.

    An opened drawer hangs on its joint, not on its support: it is not judged.
    ``com`` is the world centre of mass of ``obj`` with its descendants when
    the caller has it (:meth:`ContactGraph.subtree_coms`); ``contacts`` reuses
    contacts that have not changed since they were last computed.
    """
    if com is None:
        com, _ = g.subtree_com(obj)
    return stability_violations(g, [obj], {obj: (com, 0.0)}, contacts).get(obj)


def stability_violations(
    g: ContactGraph, objs: list[str], coms: dict, contacts: ContactCache | None = None, deadline=None
) -> dict[str, str]:
    """R4 for each of ``objs`` at once: ``{obj: why}`` for those that do not rest stably.

    ``coms`` maps each object to ``(world centre of mass of its subtree, mass)``
    (:meth:`ContactGraph.subtree_coms`). The supports under a stack all carry
    the new load: their centres of mass are measured against their supports in
    one vectorised distance query. ``deadline`` (:class:`cgplus.utils.Deadline`) is checked as contacts are made.
    """
    out: dict[str, str] = {}
    names, polys, slack, frames, points = [], [], [], [], []
    for k, o in enumerate(objs):
        if deadline is not None and k % 64 == 0:
            deadline.check()
        if _drawer_out(g, o):
            continue
        c = _contact_of(g, o, contacts)
        if c.why:
            out[o] = c.why
            continue
        support, s, empty = c.r4_support()
        if empty:
            out[o] = f"contact footprint does not overlap surface {g.parent[o]}:{g.surface[o]}"
            continue
        names.append(o)
        polys.append(support)
        slack.append(s)
        frames.append(c.Finv)
        points.append(coms[o][0])
    if names:
        x = _in_own_frames(frames, points)
        P = np.array(polys, dtype=object)
        dist = np.zeros(len(names))
        out_ = np.flatnonzero(~shapely.contains_xy(P, x[:, 0], x[:, 1]))  # inside the support: distance 0
        if len(out_):
            dist[out_] = np.maximum(0.0, shapely.distance(P[out_], shapely.points(x[out_, :2])) - np.take(slack, out_))
        for k in np.flatnonzero(dist > TOL.com_margin):
            o = names[k]
            out[o] = (
                f"centre of mass is {dist[k] * 1000:.1f} mm outside its support on "
                f"{g.parent[o]}:{g.surface[o]} (limit 1 mm)"
            )
    return out


def _in_own_frames(frames: list[np.ndarray], points: list) -> np.ndarray:
    """Each world point ``points[k]`` in its own frame ``frames[k]`` (a surface frame's inverse): ``(k, 3)``."""
    F = np.stack(frames)
    return np.einsum("kij,kj->ki", F[:, :3, :3], np.asarray(points, float)) + F[:, :3, 3]


def _rests_on_face(p, M: np.ndarray) -> bool:
    R = M[:3, :3]
    for f in p.faces:
        if (R @ f.normal)[2] <= -TOL.cos_angle:
            return True
    return bool(p.kind == "cylinder" and abs(R[2, 2]) <= _SIN_ANGLE)


def containment_violation(g: ContactGraph, obj: str) -> str | None:
    """Why ``obj`` (on a contain surface) or a descendant sticks out of the container box (R5)."""
    parent = g.parent[obj]
    surf = g.parent_surface(obj)
    if not surf.is_contain or _drawer_out(g, obj):
        return None
    lo, hi = surf.box
    inv = tf.inverse(g.pose[parent])
    worst, who = 0.0, None
    for d in g.subtree(obj):
        # in the current configuration: a door where it is now
        for p, M in zip(g.nodes[d].primitives, articulation.primitive_frames(g, d)):
            b = aabb(p, inv @ M)
            out = max(float(np.max(lo - b[0])), float(np.max(b[1] - hi)))
            if out > worst:
                worst, who = out, d
    if worst > TOL.contain:
        return f"{who} sticks out of {parent}:{surf.name} by {worst * 1000:.1f} mm (limit 1 mm)"
    return None


def below_ground(g: ContactGraph, objects) -> list[tuple[str, float]]:
    """Objects that reach more than 1 mm below z = 0, the solid ground (R6), with how deep (m, > 0).

    The depth is that of the lowest point of the object's geometry in its
    current configuration (a door where it is now), from its world AABB,
    exact for boxes, cylinders, spheres and meshes (the lowest hull vertex).
    """
    out = []
    for o in objects:
        if o not in g.nodes:
            continue
        depth = -float(g.world_aabb(o)[0, 2])
        if depth > TOL.penetration:
            out.append((o, depth))
    return out


def penetrations(
    g: ContactGraph,
    objects: list[str],
    others: list[str] | None = None,
    query: DistanceQuery | None = None,
    tol: float = TOL.penetration,
    *,
    exclude=(),
    deadline=None,
) -> list[tuple[str, str, float]]:
    """Pairs ``(a, b, sd)`` whose primitives penetrate by more than ``tol`` (R6).

    Checks each of ``objects`` against ``others`` (default: every object in
    the graph but ``exclude``), and pairs within ``objects``; the graph's
    broad phase (:class:`cgplus.graph.proximal.SpatialIndex`) skips pairs
    that cannot touch. See :func:`cgplus.graph.proximal.penetrating_pairs`.
    """
    return penetrating_pairs(g, objects, others, query, tol, exclude=exclude, deadline=deadline)


def _penetrating_pairs(g: ContactGraph, focus, pool, query: DistanceQuery, tol: float):
    """Penetrating object pairs between the primitives of mask ``focus`` and those of mask ``pool``."""
    return penetrating_primitives(g, np.asarray(focus, bool), np.asarray(pool, bool), query, tol)


def contact_stability(
    g: ContactGraph, obj: str, *, com: np.ndarray | None = None, contacts: ContactCache | None = None
) -> tuple[float, float]:
    """How robustly ``obj`` (with its subtree) stands: ``(depth, area)`` of its real contact.

    ``depth`` (m) is how far the centre of mass, projected along gravity, lies
    inside the support polygon of the real contact (the unbuffered contact
    hull on the surface region; negative outside), ``area`` (m2) that
    polygon's area. R4 only asks for ``depth >= -1 mm`` with a 1 mm buffer;
    the planner's stability margin asks more, so that plans stand
    in simulation as well. ``(-inf, 0)`` when ``obj`` does not rest on a face.
    ``com`` and ``contacts`` as for :func:`stability_violation`.
    """
    if com is None:
        com, _ = g.subtree_com(obj)
    depth, area = contact_depths(g, [obj], {obj: (com, 0.0)}, contacts)
    return float(depth[0]), float(area[0])


def contact_depths(
    g: ContactGraph, objs: list[str], coms: dict, contacts: ContactCache | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`contact_stability` of each of ``objs`` at once: arrays of depths and areas (``coms`` as above)."""
    depth = np.full(len(objs), -np.inf)
    area = np.zeros(len(objs))
    rows, polys, frames, points = [], [], [], []
    for k, o in enumerate(objs):
        c = _contact_of(g, o, contacts)
        if c.why:
            continue
        support = c.real_support()
        if support.is_empty:
            continue
        rows.append(k)
        polys.append(support)
        frames.append(c.Finv)
        points.append(coms[o][0])
    if rows:
        x = _in_own_frames(frames, points)
        P = np.array(polys, dtype=object)
        pts = shapely.points(x[:, :2])
        a = shapely.area(P)
        d = -shapely.distance(P, pts)
        inside = (a > 0) & shapely.contains(P, pts)
        if inside.any():
            d[inside] = shapely.distance(shapely.get_exterior_ring(P[inside]), pts[inside])
        depth[rows], area[rows] = d, a
    return depth, area


def shallow_supports(
    g: ContactGraph, objs: list[str], coms: dict, margin: float, contacts: ContactCache | None = None
) -> list[tuple[str, float]]:
    """Those of ``objs`` whose centre of mass lies less than ``margin`` deep in their real contact, with the depth.

    In ``objs``' order; ``coms`` as for :func:`stability_violations`. A centre
    inside the contact shrunk by ``margin`` is deep enough without measuring
    (one vectorised point-in-polygon test for a whole stack); the others get
    :func:`contact_stability`'s depth.
    """
    inner, frames, points, rows = [], [], [], []
    out: dict[int, float] = {}
    for k, o in enumerate(objs):
        c = _contact_of(g, o, contacts)
        if c.why or c.real_support().is_empty:
            out[k] = -np.inf
            continue
        rows.append(k)
        inner.append(c.real_inner(margin))
        frames.append(c.Finv)
        points.append(coms[o][0])
    if rows:
        x = _in_own_frames(frames, points)
        deep = shapely.contains_xy(np.array(inner, dtype=object), x[:, 0], x[:, 1])
        for i in np.flatnonzero(~deep):
            depth = polygon_depth(_contact_of(g, objs[rows[i]], contacts).real_support(), x[i, :2])
            if depth < margin:
                out[rows[i]] = depth
    return [(objs[k], out[k]) for k in sorted(out)]


def polygon_depth(poly, xy) -> float:
    """Signed distance of point ``xy`` inside ``poly`` (positive inside; a segment or point has depth <= 0)."""
    p = Point(float(xy[0]), float(xy[1]))
    if poly.area <= 0 or not poly.contains(p):
        return -float(poly.distance(p))
    return float(poly.exterior.distance(p))


def sweep_penetrations(
    g: ContactGraph,
    obj: str,
    kind: str,
    query: DistanceQuery | None = None,
    tol: float = TOL.penetration,
    against: list[str] | None = None,
) -> list[tuple[str, float, float]]:
    """What the door or drawer ``obj`` passes through during an ``open`` / ``close`` (R6 over the sweep).

    ``g`` is the scene *before* the action. The moving primitives (for a
    drawer, its whole subtree) are checked at the 9 intermediate
    configurations and at the end one, against every object that does not
    ride on the joint and is not held (motion.md), or only those of ``against``.

    Returns
    -------
    list of (other, fraction, sd)
        One entry per object hit: where in the sweep it is first hit (0 to 1,
        1 is the end configuration) and the deepest signed distance (< 0).
    """
    query = query or DistanceQuery()
    j = g.nodes[obj].joint
    if j is None:
        return []
    ride = set(articulation.riding(g, obj))
    idx = g.spatial_index()
    owners, slices = idx.owners, idx.slices

    def rows(objs) -> np.ndarray:  # primitive mask of a set of objects, through integer rows, not names
        m = np.zeros(len(idx.ids), bool)
        m[[idx.row[o] for o in objs]] = True
        return m[idx.owner]

    focus = np.zeros(len(owners), bool)
    if j.moves_all:
        focus = rows(ride)
    else:
        focus[[slices[obj].start + k for k in j.part]] = True
    held = {d for h in g.held() for d in g.subtree(h)}
    pool = ~rows(ride | held)
    if against is not None:
        pool &= rows(against)
    if not pool.any():
        return []
    fractions = [*(articulation.sweep_fraction(k) for k in range(articulation.SWEEP_STEPS)), 1.0]
    _, _, boxes, M = g.primitive_aabbs()
    batch = g.primitive_table()[2]
    mov = np.flatnonzero(focus)
    mov_batch = PrimitiveBatch([batch.prims[i] for i in mov])
    pool_idx = np.flatnonzero(pool)
    pool_boxes = boxes[pool_idx]
    # the moving primitives at a joint value: displaced from where they are now, no graph copied
    T0 = articulation.closed_pose(g, obj)
    now = articulation.joint_transform(j, articulation.joint_value(g, obj))
    now_inv = tf.inverse(T0 @ now)
    local = M[mov] if j.moves_all else np.array([p.frame for p in (batch.prims[i] for i in mov)])
    # every configuration's frames and boxes at once: (F, K) moving primitives
    Js = _sweep_transforms(j, kind, fractions)
    Mq = ((T0 @ Js @ now_inv) if j.moves_all else (g.pose[obj] @ Js))[:, None] @ local[None]  # (F, K, 4, 4)
    F, K = Mq.shape[:2]
    mb = mov_batch.aabbs(Mq.reshape(-1, 4, 4), np.tile(np.arange(K), F)).reshape(F, K, 2, 3)
    # broad phase over the whole sweep first: only what the swept boxes of a primitive reach is tested per configuration
    lo, hi = mb[:, :, 0].min(axis=0), mb[:, :, 1].max(axis=0)  # (K, 3)
    reach = np.all(
        (pool_boxes[None, :, 0] <= hi[:, None] - tol) & (pool_boxes[None, :, 1] >= lo[:, None] + tol), axis=2
    )
    cand = np.flatnonzero(reach.any(axis=0))
    hits: dict[str, tuple[float, float]] = {}
    if not len(cand):
        return []
    cb = pool_boxes[cand]  # (P', 2, 3)
    near = np.all(
        (cb[None, None, :, 0] <= mb[:, :, None, 1] - tol) & (cb[None, None, :, 1] >= mb[:, :, None, 0] + tol), axis=3
    )  # (F, K, P')
    for fi, k, c in np.argwhere(near):  # in the order of the sweep: the first hit is where it starts
        i = pool_idx[cand[c]]
        sd = query(batch.prims[mov[k]], Mq[fi, k], batch.prims[i], M[i])
        if sd < -tol:
            other = owners[i]
            first, deepest = hits.get(other, (fractions[fi], 0.0))
            hits[other] = (first, min(deepest, sd))
    return [(o, f, sd) for o, (f, sd) in sorted(hits.items(), key=lambda kv: (kv[1][0], kv[0]))]


_SWEEPS: dict[tuple, np.ndarray] = {}


def _sweep_transforms(j, kind: str, fractions: list[float]) -> np.ndarray:
    """The joint's displacements ``(F, 4, 4)`` at ``fractions`` of an ``open`` / ``close``, once per joint.

    The planner asks about the same doors and drawers hundreds of times per plan. Keyed on the
    (frozen) joint itself, which the entry keeps alive.
    """
    key = (j, kind, tuple(fractions))
    out = _SWEEPS.get(key)
    if out is None:
        a, b = (0.0, j.opened) if kind == "open" else (j.opened, 0.0)
        out = np.stack([articulation.joint_transform(j, a + (b - a) * f) for f in fractions])
        out.flags.writeable = False
        if len(_SWEEPS) >= 256:
            _SWEEPS.clear()
        _SWEEPS[key] = out
    return out


def describe_sweep(fraction: float, kind: str) -> str:
    """Where in a sweep: ``at 40% of the sweep``, or ``in the opened configuration`` at its end."""
    if fraction >= 1.0:
        return f"in the {'opened' if kind == 'open' else 'closed'} configuration"
    return f"at {fraction * 100:.0f}% of the sweep"


_ALIGNED = 1.0 - 1e-12
"""``|cos|`` of a primitive axis this close to the surface normal counts as exactly upright (tilt < 1.5e-6 rad)."""


def proven_stable(g: ContactGraph, objs, min_group: int = 1) -> set[str]:
    """The objects of ``objs`` that pass R4, shown for many at once with numpy (the common case of a large scene).

    An object is shown stable here when it has no joint, is made of boxes
    and cylinders only, its lowest primitive stands exactly upright (an axis
    along the surface normal) with its whole bottom face within R4's 2 mm of
    the plane, and the centre of mass of its subtree lies above that face
    (a cylinder's cap: the disc inscribed in its 64-gon) and inside the
    surface's region. Then the bottom face is part of the contact hull,
    whose support contains the centre of mass: :func:`stability_violation`
    would find nothing. Any other object is left out, for the exact test;
    so this only ever saves time (the initial check of 10,000
    objects). Surfaces holding fewer than ``min_group`` of them are left
    to the exact test too (one per plate of a stack: its setup costs more).
    """
    idx = g.spatial_index()
    groups: dict[tuple[str, str], list[str]] = {}
    for o in objs:
        node = g.nodes.get(o)
        p = g.parent.get(o)
        if node is None or p is None or node.joint is not None or not node.movable:
            continue
        if any(q.kind != "box" and q.kind != "cylinder" for q in node.primitives):
            continue
        groups.setdefault((p, g.surface[o]), []).append(o)
    groups = {k: v for k, v in groups.items() if len(v) >= min_group}
    if not groups:
        return set()
    # the loads of these objects only, in one bottom-up pass (a stack of N: O(N), not one step per depth)
    com = g.subtree_coms([o for members in groups.values() for o in members])
    out: set[str] = set()
    cos_in = np.cos(np.pi / CIRCLE_SEGMENTS)
    for (p, s), members in groups.items():
        try:
            surf = g.node_surface(p, s)
        except KeyError:
            continue
        F = g.surface_frame(p, s)
        if F[:3, 2] @ _UP < TOL.cos_angle:
            continue
        Finv = tf.inverse(F)
        rows = idx.rows_of(members)
        M = np.einsum("ij,njk->nik", Finv, idx.M[rows])  # each primitive in the surface frame
        boxes = idx.batch.aabbs(M, rows)
        # rows_of lists each member's primitives in turn: the member of each row, then its lowest primitive
        counts = np.array([idx.slices[o].stop - idx.slices[o].start for o in members])
        slot = np.repeat(np.arange(len(members)), counts)
        order = np.lexsort((np.arange(len(rows)), boxes[:, 0, 2], slot))
        first = order[np.searchsorted(slot[order], np.arange(len(members)))]
        low = boxes[first, 0, 2]
        k = first
        Mk = M[k]
        R, t = Mk[:, :3, :3], Mk[:, :3, 3]
        kinds = idx.batch.kind[rows[k]]
        half = idx.batch.half[rows[k]]
        radius = idx.batch.radius[rows[k]]
        vz = np.abs(R[:, 2, :])  # |cos| of each primitive axis with the surface normal
        up_axis = np.argmax(vz, axis=1)
        cyl = kinds == "cylinder"
        up_axis[cyl] = 2
        aligned = vz[np.arange(len(k)), up_axis] >= _ALIGNED
        # how much higher than the lowest point the rest of the bottom face lies (tilt times its size)
        spread = np.where(cyl, 2 * radius * np.sqrt(np.clip(1 - vz[:, 2] ** 2, 0, 1)), 0.0)
        for ax in range(3):
            spread = spread + np.where(~cyl & (up_axis != ax), 2 * half[:, ax] * vz[:, ax], 0.0)
        flat = aligned & (np.abs(low) <= TOL.contact) & (low + spread <= TOL.contact)
        c_world = np.array([com[o][0] for o in members])
        c = c_world @ Finv[:3, :3].T + Finv[:3, 3]
        local = np.einsum("nji,nj->ni", R, c - t)  # the centre of mass in the primitive's frame
        sides = np.ones((len(k), 3), bool)
        sides[np.arange(len(k)), up_axis] = False
        inside_box = np.all(~sides | (np.abs(local) <= half), axis=1)
        inside_cap = np.hypot(local[:, 0], local[:, 1]) <= radius * cos_in
        above = np.where(cyl, inside_cap, inside_box) & flat
        if surf.region.polygon is not None:
            above &= shapely.contains_xy(surf.region.polygon, c[:, 0], c[:, 1])
        out.update(o for o, ok in zip(members, above) if ok)
    return out
