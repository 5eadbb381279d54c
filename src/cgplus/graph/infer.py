"""Inference of the supporting relations ``S`` from geometry (formats.md, "inferred").

When a scene leaves ``parent`` (and ``surface``) out, the parse tree is
recovered from the poses: an object rests on the upward-facing surface whose
plane is within ``TOL.infer_gap`` of the object's lowest point and which
overlaps its contact footprint (the one with the smallest gap, then the
largest margin of the centre of mass of the object with its descendants
inside the overlap); failing that, on the ground. A fixture rests on fixtures
only.

The candidate supporters of each object are pruned with one vectorised test
on world boxes (the surface patch's box must overlap the object's box in xy,
and its height range must reach the object's bottom), so only a handful of
exact footprint tests run per object.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry import box as shapely_box

from ..errors import InputError
from ..geometry import transforms as tf
from ..geometry.regions import Region2D, convex_footprint
from ..tolerances import TOL
from .contact_graph import ROOT, ObjectNode
from .proximal import overlapping_pairs
from .resting import contact_points, level_pose
from .surfaces import GROUND, Surface

_TIE = 1e-9  # gaps closer than this (m) are equal; the margin decides


@dataclass(frozen=True)
class _Candidate:
    """One upward-facing surface that might support others (world quantities)."""

    owner: str
    surface: Surface
    frame: np.ndarray  # (4, 4) world frame of the surface
    inv: np.ndarray  # (4, 4) its inverse

    def holds(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Whether the region contains the rectangle ``[x0, x1] x [y0, y1]`` (surface frame)."""
        poly = self.surface.region.polygon
        rx0, ry0, rx1, ry1 = poly.bounds
        if x0 < rx0 or y0 < ry0 or x1 > rx1 or y1 > ry1:
            return False
        if self._rectangular:
            return True
        return bool(poly.contains(shapely_box(x0, y0, x1, y1)))

    @cached_property
    def _rectangular(self) -> bool:
        """Whether the region is its own bounding rectangle (a table top): containment is then a bounds test."""
        poly = self.surface.region.polygon
        x0, y0, x1, y1 = poly.bounds
        return bool(poly.area >= (x1 - x0) * (y1 - y0) * (1.0 - 1e-12))


@dataclass(frozen=True)
class _Fit:
    """How an object sits on one candidate surface."""

    owner: str
    surface: str
    gap: float  # object's lowest point above the plane, along the normal (m)
    given_overlap: Polygon | None  # footprint ∩ region, surface frame; None if unbounded
    frame: np.ndarray | None  # (4, 4) world frame of the surface (for the margin)
    footprint_of: tuple | None = None
    """``(node, T)`` when the region holds the whole footprint: the overlap is computed only if a tie asks."""

    @cached_property
    def overlap(self) -> Polygon | None:
        if self.footprint_of is None:
            return self.given_overlap
        node, T = self.footprint_of
        pts = contact_points(node.primitives, T, tol=TOL.contact)
        return convex_footprint(pts[:, :2], TOL.footprint_buffer)


def _path(index: dict[str, int] | None, obj: str, field: str) -> str:
    if index is None or obj not in index:
        return "$"
    return f"$.objects[{index[obj]}].{field}"


def _surface_patch_box(c: _Candidate) -> np.ndarray:
    """World box ``(2, 3)`` of the surface's region (its polygon's bounding rectangle on the plane)."""
    x0, y0, x1, y1 = c.surface.region.bounds()
    corners = np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
    w = tf.apply(c.frame, corners)
    return np.vstack([w.min(axis=0), w.max(axis=0)])


def _is_up(frame: np.ndarray) -> bool:
    return bool(frame[2, 2] >= TOL.cos_angle)


@dataclass(frozen=True)
class Snap:
    """Loose inference for perception-grade poses (``--snap``): gap within ``reach``, tilt within ``max_tilt``."""

    reach: float  # m
    max_tilt: float = TOL.snap_tilt  # rad


def _fit(node: ObjectNode, pose: np.ndarray, c: _Candidate, require: bool, snap: Snap | None = None) -> _Fit | None:
    """The exact test of one object on one candidate surface.

    With ``require`` the rule's conditions apply (gap within ``TOL.infer_gap``,
    footprint overlaps the region, centre inside a contain box) and ``None``
    means the surface does not support the object; without it only the gap is
    computed (the fallback of a given parent). With ``snap`` the object is
    first levelled onto its nearest resting face, the gap may reach
    ``snap.reach`` and the footprint is taken at the object's lowest point.
    """
    T = c.inv @ pose  # object in the surface frame
    plane = 0.0
    if snap is not None:
        lev = level_pose(node.resting_faces, node.com, T, snap.max_tilt)
        if lev is None:
            return None
        T = lev[0]
    box = node.world_aabb(T)
    gap = float(box[0, 2])
    if not require:
        return _Fit(c.owner, c.surface.name, gap, None, c.frame)
    if abs(gap) > (TOL.infer_gap if snap is None else snap.reach):
        return None
    if snap is not None:
        plane = gap  # where the object will rest once moved onto the plane
    poly = c.surface.region.polygon
    if snap is None and poly is not None and not c.surface.is_contain and abs(gap) <= TOL.contact:
        # the lowest point touches, so the footprint is not empty; it lies in the object's box, so a region
        # holding that box (grown by the footprint's buffer) holds the footprint: the overlap is all of it
        b = TOL.footprint_buffer
        if c.holds(box[0, 0] - b, box[0, 1] - b, box[1, 0] + b, box[1, 1] + b):
            return _Fit(c.owner, c.surface.name, gap, None, c.frame, (node, T))
    if c.surface.is_contain:
        cx, cy = (box[0, :2] + box[1, :2]) / 2.0
        x0, y0, x1, y1 = poly.bounds
        if not (x0 <= cx <= x1 and y0 <= cy <= y1):
            return None
    pts = contact_points(node.primitives, T, plane_z=plane, tol=TOL.contact)
    if len(pts) == 0:
        return None
    fp = convex_footprint(pts[:, :2], TOL.footprint_buffer)
    if poly is None:
        return _Fit(c.owner, c.surface.name, gap, fp, c.frame)
    overlap = fp.intersection(poly)
    if overlap.is_empty or overlap.area <= 0.0:
        return None
    return _Fit(c.owner, c.surface.name, gap, overlap, c.frame)


def _prune(boxes, todo, cbox, cowner, cfixture, fixture, grow: float) -> dict[int, np.ndarray]:
    """For each object ``k`` of ``todo``, the candidates whose patch could support it, in candidate order.

    A patch must overlap the object's box grown by ``grow`` in xy, and reach
    its lowest point within the inference gap, widened for a tilted object
    (its lowest corner lies below the plane's height under its centre by up
    to its width times sin(angle)); a fixture rests on fixtures only. All
    objects at once: one sort-and-sweep over the query boxes and the patches
    (:func:`.proximal.overlapping_pairs`), so the cost follows the pairs
    that meet, not objects times candidates.
    """
    if not todo or not len(cbox):
        return {}
    k = np.asarray(todo, dtype=np.intp)
    b = boxes[k]
    low = b[:, 0, 2]
    dz = TOL.infer_gap + np.sin(TOL.angle) * np.linalg.norm(b[:, 1, :2] - b[:, 0, :2], axis=1)
    q = np.empty((len(k), 2, 3))
    q[:, 0, :2], q[:, 1, :2] = b[:, 0, :2] - grow, b[:, 1, :2] + grow
    q[:, 0, 2], q[:, 1, 2] = low - dz, low + dz
    ii, jj = overlapping_pairs(np.concatenate([q, cbox]), 0.0)
    cross = (ii < len(k)) & (jj >= len(k))
    qi, cj = ii[cross], jj[cross] - len(k)
    obj = k[qi]
    keep = (cowner[cj] != obj) & (~fixture[obj] | cfixture[cj])
    obj, cj = obj[keep], cj[keep]
    order = np.lexsort((cj, obj))
    obj, cj = obj[order], cj[order]
    starts = np.flatnonzero(np.r_[True, obj[1:] != obj[:-1]]) if len(obj) else np.zeros(0, np.intp)
    return {int(obj[s]): cj[s:e] for s, e in zip(starts, [*starts[1:], len(obj)])}


def _margin(fit: _Fit, com_world: np.ndarray) -> float:
    """Signed depth (m, positive inside) of the centre of mass in the overlap's convex hull."""
    if fit.overlap is None:
        return float("inf")
    c = tf.apply(tf.inverse(fit.frame), com_world[None])[0]
    return float(-Region2D(fit.overlap.convex_hull).sdf(c[None, :2])[0])


def _best(fits: list[_Fit], com_world: np.ndarray, highest: bool = False) -> _Fit:
    """Smallest |gap| (``highest``: smallest signed gap), then the largest centre-of-mass margin.

    Ties keep the first. With ``highest`` the surface whose plane is highest
    above the object's lowest point wins: an object sunk 3 mm into a plate
    that lies on a table is on the plate, not 2 mm above the table.
    """
    key = (lambda f: f.gap) if highest else (lambda f: abs(f.gap))
    g0 = min(key(f) for f in fits)
    near = [f for f in fits if key(f) <= g0 + _TIE]
    if len(near) == 1:
        return near[0]
    margins = [_margin(f, com_world) for f in near]
    return near[int(np.argmax(margins))]


class _Forest:
    """The partial parse tree built so far: parents, children and subtree centres of mass."""

    def __init__(self, nodes: dict[str, ObjectNode], poses: dict[str, np.ndarray]):
        self.nodes = nodes
        self.parent: dict[str, str | None] = {}
        self.children: dict[str, list[str]] = {i: [] for i in nodes}
        self.mass = {i: float(n.mass) for i, n in nodes.items()}
        self.com = {i: tf.apply(poses[i], np.asarray(n.com, float)[None])[0] for i, n in nodes.items()}

    def attach(self, obj: str, parent: str) -> None:
        self.parent[obj] = parent
        if parent in self.children:
            self.children[parent].append(obj)

    def is_descendant(self, cand: str, obj: str) -> bool:
        """Whether ``cand`` lies in the subtree of ``obj`` (``cand == obj`` included)."""
        seen = set()
        cur: str | None = cand
        while cur is not None and cur != ROOT and cur not in seen:
            if cur == obj:
                return True
            seen.add(cur)
            cur = self.parent.get(cur)
        return False

    def subtree_com(self, obj: str) -> np.ndarray:
        """World centre of mass ``(3,)`` of ``obj`` with the descendants attached so far."""
        stack, ids, seen = [obj], [], set()
        while stack:
            o = stack.pop()
            if o in seen:
                continue
            seen.add(o)
            ids.append(o)
            stack.extend(self.children.get(o, ()))
        m = np.array([self.mass[i] for i in ids])
        c = np.array([self.com[i] for i in ids])
        total = m.sum()
        return (m[:, None] * c).sum(axis=0) / total if total > 0 else c[0]


def infer_parents_report(
    nodes: dict[str, ObjectNode],
    poses: dict[str, np.ndarray],
    parent: dict[str, str | None],
    surface: dict[str, str | None],
    index: dict[str, int] | None = None,
    deadline=None,
) -> tuple[dict[str, str], dict[str, str], list[str]]:
    """Fill in every missing ``parent`` and ``surface`` from geometry, and list what floats.

    Parameters
    ----------
    nodes : dict of str to ObjectNode
        Every object but the root.
    poses : dict of str to (4, 4) float
        World pose of each object.
    parent, surface : dict of str to str or None
        What the scene file says; a missing key or ``None`` is to be inferred.
    index : dict of str to int, optional
        Position of each object in the file's ``objects``, for error paths.
    deadline : cgplus.utils.Deadline, optional
        Checked as objects are decided (raises :class:`cgplus.errors.PlanningTimeout`).

    Returns
    -------
    parent, surface : dict of str to str
        Complete supporting relations; the parent relation is a tree rooted
        at ``scene`` (given relations are kept as they are).
    floating : list of str
        Objects that rest on nothing: no surface supports them and their
        lowest point is not within ``TOL.infer_gap`` of the ground. They are
        put on ``scene``/``ground`` all the same (``cgplus infer`` exits 1).

    Raises
    ------
    InputError
        A ``surface`` without ``parent``, a parent that is not an object, or a
        given parent that has no surfaces.

    Notes
    -----
    Objects are decided from the highest lowest point down. An object's
    candidate supporter must not be in its own subtree as built so far, which
    keeps the relation a forest at every step whatever the order; going
    top-down means that when an object is decided, everything resting on it
    (higher up) is already attached, so the centre of mass used to break ties
    is that of the object with its descendants, as formats.md asks, rather
    than the object's own.
    """
    ids = list(nodes)
    pos = {o: k for k, o in enumerate(ids)}
    # -- checks on what is given -----------------------------------------------
    for i in ids:
        p, s = parent.get(i), surface.get(i)
        if p is None and s is not None:
            raise InputError(f"object {i} has surface {s!r} but no parent", path=_path(index, i, "surface"))
        if p is not None and p != ROOT and p not in nodes:
            raise InputError(f"object {i} has unknown parent {p!r}", path=_path(index, i, "parent"))
        if p is not None and p != ROOT and s is None and not nodes[p].surfaces:
            raise InputError(f"object {i} has parent {p} which has no surfaces", path=_path(index, i, "parent"))

    out_parent: dict[str, str] = {}
    out_surface: dict[str, str] = {}
    floating: list[str] = []
    forest = _Forest(nodes, poses)
    for i in ids:
        p = parent.get(i)
        if p is not None:
            forest.attach(i, p)

    # -- world boxes of objects and candidate surfaces --------------------------
    boxes = np.stack([nodes[i].world_aabb(poses[i]) for i in ids]) if ids else np.zeros((0, 2, 3))
    cands: list[_Candidate] = []
    for o in ids:
        for s in nodes[o].surfaces:
            W = poses[o] @ s.frame
            if _is_up(W):
                cands.append(_Candidate(o, s, W, tf.inverse(W)))
    if cands:
        cbox = np.stack([_surface_patch_box(c) for c in cands])
        cowner = np.array([pos[c.owner] for c in cands])
        cfixture = np.array([not nodes[c.owner].movable for c in cands])
    else:
        cbox = np.zeros((0, 2, 3))
        cowner = np.zeros(0, int)
        cfixture = np.zeros(0, bool)
    grow = TOL.footprint_buffer + TOL.contact

    # -- missing parent: top-down over lowest points ------------------------------
    todo = [k for k, i in enumerate(ids) if parent.get(i) is None]
    todo.sort(key=lambda k: -boxes[k, 0, 2])
    near = _prune(boxes, todo, cbox, cowner, cfixture, np.array([not nodes[i].movable for i in ids], bool), grow)
    for n_done, k in enumerate(todo):
        if deadline is not None and n_done % 256 == 0:
            deadline.check()
        i = ids[k]
        fits = []
        for j in near.get(k, ()):
            c = cands[j]
            if forest.is_descendant(c.owner, i):
                continue
            f = _fit(nodes[i], poses[i], c, True)
            if f is not None:
                fits.append(f)
        if fits:
            best = _best(fits, forest.subtree_com(i))
            out_parent[i], out_surface[i] = best.owner, best.surface
        else:
            out_parent[i], out_surface[i] = ROOT, GROUND.name
            if abs(boxes[k, 0, 2]) > TOL.infer_gap:
                floating.append(i)
        forest.attach(i, out_parent[i])

    # -- given parent, missing surface (after the loop: subtrees are complete) --
    for i in ids:
        p, s = parent.get(i), surface.get(i)
        if p is None:
            continue
        out_parent[i] = p
        if s is not None:
            out_surface[i] = s
            continue
        if p == ROOT:
            out_surface[i] = GROUND.name
            continue
        own = [c for c in cands if c.owner == p]
        fits = [f for f in (_fit(nodes[i], poses[i], c, True) for c in own) if f is not None]
        if fits:
            out_surface[i] = _best(fits, forest.subtree_com(i)).surface
            continue
        pool = own or [
            _Candidate(p, s2, poses[p] @ s2.frame, tf.inverse(poses[p] @ s2.frame)) for s2 in nodes[p].surfaces
        ]
        loose = [_fit(nodes[i], poses[i], c, False) for c in pool]
        out_surface[i] = min(loose, key=lambda f: abs(f.gap)).surface

    floating.sort(key=pos.__getitem__)
    return {i: out_parent[i] for i in ids}, {i: out_surface[i] for i in ids}, floating


def _ground_gap(node: ObjectNode, pose: np.ndarray, snap: Snap | None) -> float:
    """Height (m) of the object's lowest point above the ground (levelled first with ``snap``)."""
    if snap is not None:
        lev = level_pose(node.resting_faces, node.com, pose, snap.max_tilt)
        if lev is not None:
            pose = lev[0]
    return float(node.world_aabb(pose)[0, 2])


def surface_gap(
    node: ObjectNode, pose: np.ndarray, owner: str, surface: Surface, frame: np.ndarray, snap: Snap | None = None
) -> float | None:
    """Gap (m) of an object above one surface if the surface could support it (formats.md, "inferred"), else None.

    ``frame`` is the surface's world frame; ``owner`` the id of its object.
    With ``snap`` the loose test of :func:`infer_parents_report` applies.
    """
    if owner == ROOT:
        gap = _ground_gap(node, pose, snap)
        return gap if abs(gap) <= (TOL.infer_gap if snap is None else snap.reach) else None
    if not _is_up(frame):
        return None
    f = _fit(node, pose, _Candidate(owner, surface, frame, tf.inverse(frame)), True, snap)
    return None if f is None else f.gap


def nearest_surface(
    nodes: dict[str, ObjectNode], poses: dict[str, np.ndarray], obj: str, exclude: frozenset = frozenset()
) -> tuple[str, str, float]:
    """The upward-facing surface nearest below or above an object, whatever the gap: ``(owner, surface, gap)``.

    Only surfaces whose region lies under the object's box (in the plane) are
    considered, the ground always; ``gap`` (m) is the object's lowest point
    above the plane (negative: below it) once levelled onto its nearest
    resting face, as snapping would (up to ``TOL.snap_tilt``). Objects in
    ``exclude`` (the object's subtree) are skipped. For messages about
    objects that rest on nothing.
    """
    node, pose = nodes[obj], poses[obj]
    snap = Snap(reach=np.inf)
    best = (ROOT, GROUND.name, _ground_gap(node, pose, snap))
    for o, other in nodes.items():
        if o == obj or o in exclude:
            continue
        for s in other.surfaces:
            W = poses[o] @ s.frame
            if not _is_up(W):
                continue
            T = tf.inverse(W) @ pose
            lev = level_pose(node.resting_faces, node.com, T, snap.max_tilt)
            box = node.world_aabb(T if lev is None else lev[0])
            if s.region.polygon is not None:
                x0, y0, x1, y1 = s.region.polygon.bounds
                if box[1, 0] < x0 or box[0, 0] > x1 or box[1, 1] < y0 or box[0, 1] > y1:
                    continue
            gap = float(box[0, 2])
            if box[1, 2] <= 0.0:
                continue  # the plane is above the whole object: it cannot be what holds it
            if abs(gap) < abs(best[2]):
                best = (o, s.name, gap)
    return best


def infer_parents(
    nodes: dict[str, ObjectNode],
    poses: dict[str, np.ndarray],
    parent: dict[str, str | None],
    surface: dict[str, str | None],
    index: dict[str, int] | None = None,
    deadline=None,
) -> tuple[dict[str, str], dict[str, str]]:
    """``parent`` and ``surface`` with every missing entry inferred (see :func:`infer_parents_report`)."""
    p, s, _ = infer_parents_report(nodes, poses, parent, surface, index, deadline)
    return p, s


def unsupported(
    nodes: dict[str, ObjectNode],
    poses: dict[str, np.ndarray],
    parent: dict[str, str | None],
    surface: dict[str, str | None],
) -> list[str]:
    """Objects whose inferred support is nothing (they float); empty when every object rests."""
    return infer_parents_report(nodes, poses, parent, surface)[2]
