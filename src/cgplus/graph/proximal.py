"""Proximal relations ``E`` of the contact graph+ (paper section II-A, eq. 1), and the one broad phase.

``E`` holds the pairs of physically nearby objects whose geometry must not
penetrate: ``sd(m_i, m_j) > 0`` for every primitive pair. They are found by a
broad phase on world axis-aligned boxes, then checked exactly with coal's
signed distance.

:class:`SpatialIndex` is that broad phase, the only cache of world boxes in
cgplus: one row per primitive, built once per scene and shared by every copy
of the graph (:meth:`ContactGraph.spatial_index`). An edit replaces pose
arrays; the index recomputes the rows of exactly the objects whose pose array
is not the one it last saw, so a query after a move costs what moved, not
what the scene holds. The rule checker (R6), the task planner's placement
checks, the scene check and the drawings all read it.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from ..geometry.collision import DistanceQuery, PrimitiveBatch, aabbs_overlap
from ..tolerances import TOL
from . import articulation
from .surfaces import ROOT

if TYPE_CHECKING:
    from .contact_graph import ContactGraph

_SWEEP_ABOVE = 512
"""All-pairs test below this many boxes, sort-and-sweep above."""
_PAIR_CHUNK = 1 << 21
"""Candidate pairs tested per vectorised step of the sweep (bounds its memory)."""
_FEW_FOCUS = 48
"""Up to this many focus primitives, one vectorised box test each; more, one sweep over all of them."""


class SpatialIndex:
    """World AABBs ``(n, 2, 3)`` of every primitive of a scene, kept in step with a graph's poses.

    Parameters
    ----------
    g : ContactGraph
        The scene; rows follow its object order, each object's primitives
        contiguous (``slices[obj]``).

    Notes
    -----
    Rows are tagged with the pose array they were computed from (``posed``).
    :meth:`sync` brings the rows in step with a graph by recomputing the
    objects that graph wrote since it last synced and those any other graph
    sharing the index recomputed meanwhile (``log``); anything else is
    unchanged by construction, so a sync costs the moved objects only.
    """

    def __init__(self, g: ContactGraph):
        self.nodes = g.nodes
        self.ids: list[str] = list(g.nodes)
        self.row: dict[str, int] = {o: k for k, o in enumerate(self.ids)}
        owners, prims, frames = [], [], []
        self.slices: dict[str, slice] = {}
        for k, (o, node) in enumerate(g.nodes.items()):
            self.slices[o] = slice(len(prims), len(prims) + len(node.primitives))
            for p in node.primitives:
                owners.append(k)
                prims.append(p)
                frames.append(p.frame)
        self.owner = np.asarray(owners, dtype=np.intp)
        """Object row of each primitive."""
        self.owners: list[str] = [self.ids[k] for k in owners]
        """Object id of each primitive."""
        self.doors = {o for o, n in g.nodes.items() if getattr(n, "joint", None) is not None and not n.joint.moves_all}
        """Articulated objects whose joint moves only some primitives: their frames follow ``q`` too."""
        self.batch = PrimitiveBatch(prims)
        self.frames = np.array(frames, float).reshape(-1, 4, 4)
        self.starts = np.array([self.slices[o].start for o in self.ids], dtype=np.intp)
        poses = [g.pose[o] for o in self.ids]
        T = np.stack([poses[k] for k in self.owner]) if len(self.owner) else np.zeros((0, 4, 4))
        self.M = T @ self.frames
        """World frame ``(n, 4, 4)`` of each primitive."""
        for o in self.doors:
            self.M[self.slices[o]] = articulation.primitive_frames(g, o)
        self.boxes = self.batch.aabbs(self.M)
        """World box ``(n, 2, 3)`` [min; max] of each primitive."""
        self.posed: dict[str, np.ndarray] = dict(zip(self.ids, poses))
        self.log: list[str] = []
        self._obj_boxes = self._reduce(self.boxes) if len(self.ids) else np.zeros((0, 2, 3))

    # -- keeping in step -------------------------------------------------------
    def _reduce(self, boxes: np.ndarray) -> np.ndarray:
        lo = np.minimum.reduceat(boxes[:, 0], self.starts, axis=0)
        hi = np.maximum.reduceat(boxes[:, 1], self.starts, axis=0)
        return np.stack([lo, hi], axis=1)

    def rows_of(self, objs: Iterable[str]) -> np.ndarray:
        """Primitive rows of the objects ``objs``."""
        rs = [np.arange(self.slices[o].start, self.slices[o].stop) for o in objs]
        return np.concatenate(rs) if rs else np.zeros(0, dtype=np.intp)

    def sync(self, g: ContactGraph) -> None:
        """Recompute the rows whose object's pose in ``g`` is not the one they were computed from."""
        pos = g._index_pos
        check = g.pose.dirty
        if pos < len(self.log):
            check = check | set(self.log[pos:])
        if len(check) > len(self.ids) // 4 + 16:
            check = self.ids  # many changes: one pass over every object is cheaper than the bookkeeping
        stale = [o for o in check if self.posed.get(o) is not g.pose[o]]
        if stale:
            rows = self.rows_of(stale)
            T = np.stack([g.pose[self.ids[k]] for k in self.owner[rows]])
            self.M[rows] = T @ self.frames[rows]
            for o in self.doors.intersection(stale):  # a door's pose array is replaced when its joint moves
                self.M[self.slices[o]] = articulation.primitive_frames(g, o)
            self.boxes[rows] = self.batch.aabbs(self.M[rows], rows)
            for o in stale:
                self.posed[o] = g.pose[o]
                s = self.slices[o]
                b = self.boxes[s]
                self._obj_boxes[self.row[o]] = (b[:, 0].min(axis=0), b[:, 1].max(axis=0))
            self.log.extend(stale)
        g.pose.dirty = set()
        g._index_pos = len(self.log)

    # -- queries ---------------------------------------------------------------
    def object_boxes(self) -> np.ndarray:
        """World box ``(m, 2, 3)`` of each object, in :attr:`ids` order (a view: read it before the next sync)."""
        return self._obj_boxes

    def object_box(self, obj: str) -> np.ndarray:
        """World box ``(2, 3)`` of ``obj`` (a copy: rows change when another graph syncs)."""
        return self._obj_boxes[self.row[obj]].copy()

    def objects_near(self, box: np.ndarray, margin: float = 0.0, exclude: Iterable[str] = ()) -> list[str]:
        """Objects whose boxes overlap ``box`` ``(2, 3)`` grown by ``margin``, in :attr:`ids` order."""
        m = aabbs_overlap(self._obj_boxes, np.asarray(box, float), margin)
        for o in exclude:
            k = self.row.get(o)
            if k is not None:
                m[k] = False
        return [self.ids[k] for k in np.flatnonzero(m)]

    def object_pairs(self, margin: float = 0.0, objects: Iterable[str] | None = None) -> list[tuple[str, str]]:
        """Pairs ``(a, b)``, ``a`` before ``b`` in :attr:`ids` order, whose object boxes lie within ``margin``."""
        if objects is None:
            rows = np.arange(len(self.ids))
        else:
            rows = np.array(sorted({self.row[o] for o in objects}), dtype=np.intp)
        ii, jj = overlapping_pairs(self._obj_boxes[rows], margin)
        return [(self.ids[rows[i]], self.ids[rows[j]]) for i, j in zip(ii, jj)]


def overlapping_pairs(boxes: np.ndarray, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``i < j`` of boxes ``(n, 2, 3)`` within ``margin`` of each other (overlap at 0), sorted.

    A negative ``margin`` asks for overlap deeper than ``-margin`` on every
    axis (rule R6's tolerance). Below :data:`_SWEEP_ABOVE` boxes every pair
    is tested at once; above, sort-and-sweep on x: box ``a`` can only meet
    the boxes that start before it ends, and those candidates are tested in
    vectorised chunks, so the cost follows the number of close pairs.
    """
    n = len(boxes)
    if n < 2:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    lo, hi = boxes[:, 0], boxes[:, 1]
    if n > _GRID_ABOVE:
        hit = _grid_pairs(boxes, margin)
        if hit is not None:
            return hit
    if n <= _SWEEP_ABOVE:
        m = np.all((lo[:, None, :] <= hi[None, :, :] + margin) & (hi[:, None, :] >= lo[None, :, :] - margin), axis=2)
        return np.nonzero(np.triu(m, 1))
    order = np.argsort(lo[:, 0], kind="stable")
    lo_s, hi_s = lo[order], hi[order]
    ends = np.searchsorted(lo_s[:, 0], hi_s[:, 0] + margin, side="right")
    counts = np.maximum(ends - np.arange(1, n + 1), 0)
    out_i, out_j = [], []
    csum = np.cumsum(counts)
    a0 = 0
    while a0 < n:
        # boxes a0 .. a1-1 contribute at most _PAIR_CHUNK candidates (or one box alone, however many)
        base = csum[a0 - 1] if a0 else 0
        a1 = max(a0 + 1, int(np.searchsorted(csum, base + _PAIR_CHUNK, side="right")))
        a1 = min(a1, n)
        c = counts[a0:a1]
        total = int(c.sum())
        if total:
            a = np.repeat(np.arange(a0, a1), c)
            first = np.repeat(np.cumsum(c) - c, c)
            b = a + 1 + (np.arange(total) - first)
            ok = np.all((lo_s[b] <= hi_s[a] + margin) & (hi_s[b] >= lo_s[a] - margin), axis=1)
            out_i.append(order[a[ok]])
            out_j.append(order[b[ok]])
        a0 = a1
    if not out_i:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    i, j = np.minimum(i, j), np.maximum(i, j)
    k = np.lexsort((j, i))
    return i[k], j[k]


_GRID_ABOVE = 4096
"""From this many boxes, a uniform grid in xy before the sort-and-sweep (objects laid out on a table)."""
_GRID_BIG = 64
"""At most this many boxes larger than a grid cell (tables, containers), each tested against all; more: no grid."""


def _grid_pairs(boxes: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray] | None:
    """:func:`overlapping_pairs` by a uniform grid in xy, or ``None`` when the boxes do not suit one.

    A sweep along x meets every box of a column of objects laid out on a
    table (the square root of their number, each); a grid whose cells are
    twice the typical box meets the few in the neighbouring cells. A box no
    larger than a cell starts in one cell and reaches at most the next one
    along each axis, so two such boxes can overlap only if their start cells
    are neighbours; the few larger boxes are tested against every box. The
    candidates are then tested exactly, as by the sweep: the same pairs.
    """
    lo, hi = boxes[:, 0], boxes[:, 1]
    grow = max(margin, 0.0) / 2.0
    glo, ghi = lo[:, :2] - grow, hi[:, :2] + grow
    ext = (ghi - glo).max(axis=1)
    cell = 2.0 * float(np.median(ext))
    if not np.isfinite(cell) or cell <= 0.0:
        return None
    big = np.flatnonzero(ext > cell)
    if len(big) > _GRID_BIG:
        return None
    small = np.flatnonzero(ext <= cell)
    c = np.floor(glo[small] / cell).astype(np.int64)
    c -= c.min(axis=0)
    width = int(c[:, 1].max()) + 3
    key = c[:, 0] * width + c[:, 1] + 1  # +1: a neighbour at dy = -1 stays in the same column's range
    order = np.argsort(key, kind="stable")
    key_s, idx_s = key[order], small[order]
    cells, start, count = np.unique(key_s, return_index=True, return_counts=True)
    out_i, out_j = [], []
    for dx, dy in ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1)):
        target = cells + dx * width + dy
        k = np.searchsorted(cells, target)
        ok = (k < len(cells)) & (cells[np.minimum(k, len(cells) - 1)] == target)
        a, b = np.flatnonzero(ok), k[ok]
        ca, cb = count[a], count[b]
        total = ca * cb
        if not total.sum():
            continue
        rep = np.repeat(np.arange(len(a)), total)
        offs = np.arange(int(total.sum())) - np.repeat(np.cumsum(total) - total, total)
        ia = start[a][rep] + offs // cb[rep]
        ib = start[b][rep] + offs % cb[rep]
        if dx == 0 and dy == 0:
            keep = ia < ib  # within one cell: each pair once
            ia, ib = ia[keep], ib[keep]
        out_i.append(idx_s[ia])
        out_j.append(idx_s[ib])
    for i in big:  # each large box against every box (large ones once)
        others = np.flatnonzero(~np.isin(np.arange(len(boxes)), big[big <= i]))
        out_i.append(np.full(len(others), i))
        out_j.append(others)
    if not out_i:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    ok = np.all((lo[j] <= hi[i] + margin) & (hi[j] >= lo[i] - margin), axis=1)
    i, j = i[ok], j[ok]
    i, j = np.minimum(i, j), np.maximum(i, j)
    k = np.lexsort((j, i))
    return i[k].astype(np.intp), j[k].astype(np.intp)


def penetrating_pairs(
    g: ContactGraph,
    objects: Iterable[str],
    others: Iterable[str] | None = None,
    query: DistanceQuery | None = None,
    tol: float = TOL.penetration,
    *,
    exclude: Iterable[str] = (),
    deadline=None,
) -> list[tuple[str, str, float]]:
    """Pairs ``(a, b, sd)``, ``a < b`` by name, of objects whose primitives penetrate by more than ``tol`` (R6).

    Each of ``objects`` is checked against ``others`` (default: every object
    of ``g``) and against the other ``objects``; ``exclude`` (e.g. what the
    hand holds) takes part in no pair. The broad phase is ``g``'s
    :class:`SpatialIndex`; boxes must overlap by more than ``tol`` on every
    axis before coal computes a signed distance. ``sd`` is the deepest
    penetration among the two objects' primitive pairs. ``deadline`` (a
    :class:`cgplus.utils.Deadline`) is checked between exact queries.
    """
    query = query or DistanceQuery()
    idx = g.spatial_index()
    objs = list(dict.fromkeys(objects))
    if not objs:
        return []
    n_obj = len(idx.ids)
    focus_obj = np.zeros(n_obj, bool)
    focus_obj[[idx.row[o] for o in objs]] = True
    if others is None:
        pool_obj = np.ones(n_obj, bool)
    else:
        pool_obj = focus_obj.copy()
        pool_obj[[idx.row[o] for o in others]] = True
    drop = [idx.row[o] for o in exclude if o in idx.row]
    if drop:
        pool_obj[drop] = False
        focus_obj[drop] = False
    return penetrating_primitives(g, focus_obj[idx.owner], pool_obj[idx.owner], query, tol, deadline=deadline)


def penetrating_primitives(
    g: ContactGraph, focus: np.ndarray, pool: np.ndarray, query: DistanceQuery, tol: float, *, deadline=None
) -> list[tuple[str, str, float]]:
    """:func:`penetrating_pairs` between primitive masks ``focus`` and ``pool`` ``(n,)`` of ``g``'s index.

    For callers that check part of an object (the moving panel of a door).
    """
    idx = g.spatial_index()
    boxes, owner = idx.boxes, idx.owner
    fi = np.flatnonzero(focus)
    if len(fi) <= _FEW_FOCUS:
        cand_i, cand_j = [], []
        rows = np.arange(len(owner))
        for i in fi:
            b = boxes[i]
            hit = pool & np.all((boxes[:, 0] <= b[1] - tol) & (boxes[:, 1] >= b[0] + tol), axis=1)
            hit &= owner != owner[i]
            hit &= ~focus | (rows > i)  # each focus pair once
            js = np.flatnonzero(hit)
            cand_i.append(np.full(len(js), i))
            cand_j.append(js)
        ii = np.concatenate(cand_i) if cand_i else np.zeros(0, np.intp)
        jj = np.concatenate(cand_j) if cand_j else np.zeros(0, np.intp)
    else:
        pr = np.flatnonzero(pool)
        a, b = overlapping_pairs(boxes[pr], -tol)
        ii, jj = pr[a], pr[b]
        keep = (focus[ii] | focus[jj]) & (owner[ii] != owner[jj])
        ii, jj = ii[keep], jj[keep]
    out: dict[tuple[str, str], float] = {}
    M, prims = idx.M, idx.batch.prims
    for k, (i, j) in enumerate(zip(ii.tolist(), jj.tolist())):
        if deadline is not None and k % 256 == 255:
            deadline.check()
        a, b = idx.ids[owner[i]], idx.ids[owner[j]]
        key = (a, b) if a < b else (b, a)
        sd = query(prims[i], M[i], prims[j], M[j])
        if sd < -tol and sd < out.get(key, np.inf):
            out[key] = sd
    return [(a, b, sd) for (a, b), sd in sorted(out.items())]


def proximal_pairs(
    g: ContactGraph, margin: float = 0.0, objects: list[str] | None = None, supporting: bool = True
) -> list[tuple[str, str]]:
    """Pairs of objects whose world boxes lie within ``margin`` of each other: the broad phase of ``E``.

    Parameters
    ----------
    g : ContactGraph
    margin : float
        Grow every box by this (m) before the test.
    objects : list of str, optional
        Consider only pairs of these objects (default: every object).
    supporting : bool
        Keep parent-child pairs (rule R6 checks them too); ``False`` gives the
        paper's ``E`` proper, which links non-supporting pairs only.

    Returns
    -------
    list of (str, str)
        ``(a, b)`` with ``a`` before ``b`` in the graph's object order, sorted.
    """
    out = g.spatial_index().object_pairs(margin, objects)
    if not supporting:
        out = [(a, b) for a, b in out if g.parent.get(a) != b and g.parent.get(b) != a]
    return out


def candidates_near(g: ContactGraph, obj_ids: list[str], box: np.ndarray, margin: float = 0.0) -> list[str]:
    """Which of ``obj_ids`` have world boxes overlapping ``box`` ``(2, 3)`` grown by ``margin``, in their order."""
    if not obj_ids:
        return []
    idx = g.spatial_index()
    m = aabbs_overlap(idx.object_boxes()[[idx.row[o] for o in obj_ids]], np.asarray(box, float), margin)
    return [o for o, k in zip(obj_ids, m) if k]


def min_signed_distance(g: ContactGraph, a: str, b: str, query: DistanceQuery | None = None) -> float:
    """Signed distance (m) between objects ``a`` and ``b``: the minimum over their primitive pairs.

    Negative when they penetrate; its magnitude is then the deepest
    penetration among the pairs (coal's EPA).
    """
    q = DistanceQuery() if query is None else query
    pa = [(p, g.pose[a] @ p.frame) for p in g.nodes[a].primitives]
    pb = [(p, g.pose[b] @ p.frame) for p in g.nodes[b].primitives]
    return min(q(p, Tp, r, Tr) for p, Tp in pa for r, Tr in pb)


def collisions(
    g: ContactGraph,
    ids: Iterable[str],
    against: Iterable[str] | None = None,
    tol: float = TOL.penetration,
    query: DistanceQuery | None = None,
) -> list[tuple[str, str, float]]:
    """Pairs ``(a, b, sd)`` with ``a`` in ``ids`` and ``b`` in ``against`` (or ``ids``) that penetrate beyond ``tol``.

    The object-first view of :func:`penetrating_pairs` (``a`` is the object
    of ``ids``; each pair once).
    """
    ids = list(ids)
    mine = set(ids)
    out = []
    for a, b, sd in penetrating_pairs(g, ids, against, query, tol):
        if a not in mine:
            a, b = b, a
        out.append((a, b, sd))
    return out


def near_surface(
    g: ContactGraph, parent: str, surface: str, reach: float, height: float, window=None
) -> set[str] | None:
    """Objects whose world boxes come within ``reach`` of surface ``parent:surface`` and ``height`` above it.

    The broad phase of a placement on one surface (goal poses, paper III-B):
    what lies beyond cannot touch an object put down there, however it
    overhangs, when ``reach`` bounds how far the object sticks out of the
    region and ``height`` how tall it stands. ``window`` ``(x0, y0, x1, y1)``
    (surface frame) stands for the region when the placement is confined to
    part of it. ``None`` for an unbounded region (the ground) without a
    window: everything is near.
    """
    surf = g.node_surface(parent, surface)
    if surf.region.unbounded and surf.box is None and window is None:
        return None
    if surf.box is not None and window is None:  # a container's interior, in the object frame
        lo, hi = surf.box
        T = np.eye(4) if parent == ROOT else g.pose[parent]
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2] + height)])
    else:
        x0, y0, x1, y1 = surf.region.polygon.bounds if window is None else window
        T = g.surface_frame(parent, surface)
        corners = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (0.0, height)])
    w = corners @ T[:3, :3].T + T[:3, 3]
    box = np.stack([w.min(axis=0), w.max(axis=0)])
    return set(g.spatial_index().objects_near(box, reach))
