"""Proximal relations ``E`` of the contact graph+ (paper section II-A, eq. 1).

``E`` holds the pairs of physically nearby objects whose geometry must not
penetrate: ``sd(m_i, m_j) > 0`` for every primitive pair. They are found by a
broad phase on world axis-aligned boxes, then checked exactly with coal's
signed distance. :class:`AabbIndex` keeps the boxes of a graph in one
``(n, 2, 3)`` array so that the planner's many placement checks cost one
vectorised test each, plus the coal calls that survive it.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..geometry.collision import DistanceQuery, aabbs_overlap
from ..tolerances import TOL
from .contact_graph import ContactGraph

_SWEEP_ABOVE = 512  # all-pairs test below this many objects, sort-and-sweep above


class AabbIndex:
    """World boxes of a graph's objects, ``boxes`` ``(n, 2, 3)`` [min; max], one row per id.

    Build once, then :meth:`update` the rows of the objects an edit moved
    (a moved subtree: ``update(g.subtree(obj))``).

    >>> import numpy as np
    >>> from cgplus.geometry import primitives
    >>> from cgplus.graph import ContactGraph, ObjectNode
    >>> nodes = {k: ObjectNode(k, "box", (primitives.box([1, 1, 1]),)) for k in "ab"}
    >>> pose = {"a": np.eye(4), "b": np.eye(4)}
    >>> pose["b"][0, 3] = 3.0
    >>> idx = AabbIndex(ContactGraph(nodes, {"a": "scene", "b": "scene"}, {"a": "ground", "b": "ground"}, pose))
    >>> idx.query(np.array([[-1, -1, -1], [1, 1, 1.0]]))
    ['a']
    """

    def __init__(self, g: ContactGraph, ids: Iterable[str] | None = None):
        self.g = g
        self.ids: list[str] = list(g.nodes if ids is None else ids)
        self.row: dict[str, int] = {o: k for k, o in enumerate(self.ids)}
        self.boxes = np.zeros((len(self.ids), 2, 3))
        self.active = np.ones(len(self.ids), bool)
        for k, o in enumerate(self.ids):
            self.boxes[k] = g.world_aabb(o)

    def update(self, ids: Iterable[str], g: ContactGraph | None = None) -> None:
        """Recompute the rows of ``ids`` from the poses of ``g`` (default: the graph it was built on)."""
        if g is not None:
            self.g = g
        for o in ids:
            self.boxes[self.row[o]] = self.g.world_aabb(o)

    def set_active(self, ids: Iterable[str], active: bool) -> None:
        """Leave objects out of (or put them back into) every query, e.g. what the hand holds."""
        for o in ids:
            self.active[self.row[o]] = active

    def box(self, obj: str) -> np.ndarray:
        """The stored box ``(2, 3)`` of ``obj``."""
        return self.boxes[self.row[obj]]

    def mask(self, box: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Rows ``(n,)`` whose boxes overlap ``box`` ``(2, 3)`` grown by ``margin`` (active ones only)."""
        return aabbs_overlap(self.boxes, np.asarray(box, float), margin) & self.active

    def query(self, box: np.ndarray, margin: float = 0.0, exclude: Iterable[str] = ()) -> list[str]:
        """Ids whose boxes overlap ``box`` ``(2, 3)`` grown by ``margin``, in index order."""
        m = self.mask(box, margin)
        for o in exclude:
            k = self.row.get(o)
            if k is not None:
                m[k] = False
        return [self.ids[k] for k in np.flatnonzero(m)]

    def pairs(self, margin: float = 0.0) -> list[tuple[str, str]]:
        """Every pair ``(a, b)`` (a before b in index order) of active objects whose boxes overlap."""
        act = np.flatnonzero(self.active)
        b = self.boxes[act]
        ii, jj = _overlapping_pairs(b, margin)
        return [(self.ids[act[i]], self.ids[act[j]]) for i, j in zip(ii, jj)]


def _overlapping_pairs(boxes: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``i < j`` of boxes ``(n, 2, 3)`` that lie within ``margin`` of each other (overlap at 0)."""
    n = len(boxes)
    if n < 2:
        return np.zeros(0, int), np.zeros(0, int)
    lo, hi = boxes[:, 0], boxes[:, 1]
    if n <= _SWEEP_ABOVE:
        m = np.all((lo[:, None, :] <= hi[None, :, :] + margin) & (hi[:, None, :] >= lo[None, :, :] - margin), axis=2)
        ii, jj = np.nonzero(np.triu(m, 1))
        return ii, jj
    # sort-and-sweep on x: box i can only meet the boxes that start before it ends
    order = np.argsort(lo[:, 0], kind="stable")
    lo_s, hi_s = lo[order], hi[order]
    ends = np.searchsorted(lo_s[:, 0], hi_s[:, 0] + margin, side="right")
    out_i, out_j = [], []
    for a in range(n - 1):
        if ends[a] <= a + 1:
            continue
        c = np.arange(a + 1, ends[a])
        ok = np.all((lo_s[c] <= hi_s[a] + margin) & (hi_s[c] >= lo_s[a] - margin), axis=1)
        c = c[ok]
        out_i.append(np.full(len(c), order[a]))
        out_j.append(order[c])
    if not out_i:
        return np.zeros(0, int), np.zeros(0, int)
    i, j = np.concatenate(out_i), np.concatenate(out_j)
    i, j = np.minimum(i, j), np.maximum(i, j)
    k = np.lexsort((j, i))
    return i[k], j[k]


def proximal_pairs(
    g: ContactGraph,
    margin: float = 0.0,
    objects: list[str] | None = None,
    supporting: bool = True,
    index: AabbIndex | None = None,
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
    index : AabbIndex, optional
        Up-to-date boxes to reuse instead of recomputing them.

    Returns
    -------
    list of (str, str)
        ``(a, b)`` with ``a`` before ``b`` in the graph's object order, sorted.
    """
    if objects is None:
        ids = list(g.nodes)
    else:
        keep = set(objects)
        ids = [o for o in g.nodes if o in keep]
    if index is None:
        boxes = np.stack([g.world_aabb(o) for o in ids]) if ids else np.zeros((0, 2, 3))
    else:
        boxes = index.boxes[[index.row[o] for o in ids]] if ids else np.zeros((0, 2, 3))
    ii, jj = _overlapping_pairs(boxes, margin)
    out = [(ids[i], ids[j]) for i, j in zip(ii, jj)]
    if not supporting:
        out = [(a, b) for a, b in out if g.parent.get(a) != b and g.parent.get(b) != a]
    return out


def candidates_near(
    g: ContactGraph, obj_ids: list[str], box: np.ndarray, margin: float = 0.0, index: AabbIndex | None = None
) -> list[str]:
    """Which of ``obj_ids`` have world boxes overlapping ``box`` ``(2, 3)`` grown by ``margin``."""
    if not obj_ids:
        return []
    if index is None:
        boxes = np.stack([g.world_aabb(o) for o in obj_ids])
    else:
        boxes = index.boxes[[index.row[o] for o in obj_ids]]
    m = aabbs_overlap(boxes, np.asarray(box, float), margin)
    return [o for o, k in zip(obj_ids, m) if k]


def _world_primitives(g: ContactGraph, obj: str, T: np.ndarray | None = None):
    T = g.pose[obj] if T is None else T
    return [(p, T @ p.frame) for p in g.nodes[obj].primitives]


def min_signed_distance(g: ContactGraph, a: str, b: str, query: DistanceQuery | None = None) -> float:
    """Signed distance (m) between objects ``a`` and ``b``: the minimum over their primitive pairs.

    Negative when they penetrate; its magnitude is then the deepest
    penetration among the pairs (coal's EPA).
    """
    q = DistanceQuery() if query is None else query
    pa, pb = _world_primitives(g, a), _world_primitives(g, b)
    return min(q(p, Tp, r, Tr) for p, Tp in pa for r, Tr in pb)


def collisions(
    g: ContactGraph,
    ids: Iterable[str],
    against: Iterable[str] | None = None,
    tol: float = TOL.penetration,
    index: AabbIndex | None = None,
    query: DistanceQuery | None = None,
) -> list[tuple[str, str, float]]:
    """Pairs ``(a, b, sd)`` with ``a`` in ``ids`` and ``b`` in ``against`` that penetrate by more than ``tol``.

    Parameters
    ----------
    g : ContactGraph
        Poses are read from ``g`` for ``ids``; boxes of ``against`` come from
        ``index`` when given (keep it up to date with :meth:`AabbIndex.update`).
    ids : iterable of str
        Objects to check (e.g. a placed subtree).
    against : iterable of str, optional
        Objects to check them against; default every other object of ``g``
        (of ``index`` when given, so its inactive objects are skipped).
    tol : float
        Report ``sd < -tol`` (rule R6).
    index : AabbIndex, optional
        The broad phase; built on the fly when absent.
    query : DistanceQuery, optional
        A reusable coal query.

    Returns
    -------
    list of (str, str, float)
        Each penetrating pair once, with its signed distance (< -tol).
    """
    ids = list(ids)
    q = DistanceQuery() if query is None else query
    if index is None:
        pool = list(g.nodes) if against is None else list(against)
        index = AabbIndex(g, pool)
        allowed = None
    else:
        allowed = None if against is None else set(against)
    mine = set(ids)
    done: set[tuple[str, str]] = set()
    out = []
    for a in ids:
        box = g.world_aabb(a)
        near = index.mask(box, 0.0)
        pa = None
        for k in np.flatnonzero(near):
            b = index.ids[k]
            if b == a or (allowed is not None and b not in allowed):
                continue
            key = (a, b) if a < b else (b, a)
            if b in mine and key in done:
                continue
            done.add(key)
            if pa is None:
                pa = _world_primitives(g, a)
            d = min(q(p, Tp, r, Tr) for p, Tp in pa for r, Tr in _world_primitives(g, b))
            if d < -tol:
                out.append((a, b, d))
    return out
