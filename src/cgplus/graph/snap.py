"""Snapping perception-grade scenes onto their supports (``cgplus infer --snap TOL``).

A scene reconstructed by a perception system is close to valid but not
valid: objects float or sink by a few millimetres, stand tilted by half a
degree and overlap their neighbours. The contact graph+ (paper II) needs
exact contacts: rule R4 wants the lowest point within 2 mm of the surface
plane and the resting face within 1 degree of it, R6 at most 1 mm of
penetration. :func:`snap_scene` repairs such a scene in three steps and
reports each correction:

1. *assign*: every object gets the highest surface that could support it
   within ``tol`` (its support in the scene when none can): the tests of
   plain inference (:mod:`cgplus.graph.infer`: an upward surface whose
   region meets the contact footprint), on the object levelled onto that
   surface, with the gap allowed up to ``tol``. The highest one, not the
   nearest: a cup sunk 3 mm into a plate that lies on a table is on the
   plate, although its bottom is nearer the table's plane;
2. *level and lower*: from the lowest object up (supports first), each is rotated onto its
   nearest resting face (about its centre of mass) and moved along the
   surface normal until its lowest point lies on the plane; a contained one
   is moved back inside its container's box;
3. *push out*: it is then moved in the surface plane out of the objects
   already snapped that it penetrates (along coal's separating normal);
4. *apart together*: what still penetrates (an object pushed out of one
   neighbour into the next, three in a row) is pushed apart all at once,
   each pair sharing its separation (a fixture does not move), round after
   round until nothing penetrates or a move would exceed ``tol``.

Snapping works in the closed configuration of every door and drawer (the
file's), and opens again what was opened. Moves are bounded by ``tol`` (millimetres of height, of push) and by
``max_tilt`` (degrees): what needs more is left as it is and reported, as is
each object that stays on nothing, with the nearest surface and its gap.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery
from ..tolerances import TOL
from .contact_graph import ROOT, ContactGraph, ObjectNode

# the candidate surfaces and fits of plain inference, reused object by object
from .infer import (
    Snap,
    _best,
    _Candidate,
    _Fit,
    _fit,
    _ground_gap,
    _is_up,
    _surface_patch_box,
    infer_parents_report,
    nearest_surface,
    surface_gap,
)
from .resting import level_pose
from .surfaces import GROUND

_CLEARANCE = 1e-4
"""Objects pushed apart end this far apart (m): touching, never penetrating."""
_PUSH_ROUNDS = 8
_TOGETHER_ROUNDS = 24
"""Rounds of :func:`_separate_together`, each moving every penetrating object at once."""


@dataclass(frozen=True)
class Correction:
    """What snapping did to one object (lengths in m, angles in rad)."""

    object: str
    parent: str
    surface: str
    lift: float = 0.0  # along the surface normal: + up, - down
    tilt: float = 0.0  # rotation removed by levelling
    push: float = 0.0  # length of the move in the surface plane (penetrations, container walls)
    was: str | None = None  # the support before, when snapping changed it ("scene:ground")
    rests: bool = True  # False: it rests on nothing and was only levelled where it is (a fixture on a wall)

    def __str__(self) -> str:
        parts = [f"{self.object}: onto {self.parent}:{self.surface}" if self.rests else f"{self.object}: in place"]
        if self.was is not None:
            parts.append(f"(was {self.was})")
        moves = []
        if abs(self.lift) > 0.0:
            moves.append(f"{'raised' if self.lift > 0 else 'lowered'} {abs(self.lift) * 1000:.1f} mm")
        if self.tilt > 0.0:
            moves.append(f"levelled {np.degrees(self.tilt):.2f} deg")
        if self.push > 0.0:
            moves.append(f"pushed {self.push * 1000:.1f} mm out of contact")
        return " ".join(parts) + (": " + ", ".join(moves) if moves else "")


@dataclass(frozen=True)
class Unassigned:
    """An object that rests on nothing within the tolerance: its nearest surface and the gap (m)."""

    object: str
    parent: str
    surface: str
    gap: float  # lowest point above the plane of the nearest surface (negative: below it)
    tol: float

    def __str__(self) -> str:
        where = "above" if self.gap >= 0 else "below"
        return (
            f"{self.object}: rests on nothing within {self.tol * 1000:.1f} mm; nearest surface "
            f"{self.parent}:{self.surface}, its lowest point {abs(self.gap) * 1000:.1f} mm {where} that plane"
        )


@dataclass
class SnapReport:
    """The result of :func:`snap_scene`: the snapped scene and what changed."""

    scene: ContactGraph
    corrections: list[Correction] = field(default_factory=list)
    unassigned: list[Unassigned] = field(default_factory=list)
    unresolved: list[str] = field(default_factory=list)  # what snapping could not repair, one line each

    def lines(self) -> list[str]:
        return [str(c) for c in self.corrections] + [str(u) for u in self.unassigned] + self.unresolved


def unassigned_report(g: ContactGraph, objects: list[str], tol: float = TOL.infer_gap) -> list[Unassigned]:
    """:class:`Unassigned` records (nearest surface, gap) of objects that rest on nothing."""
    out = []
    for o in objects:
        p, s, gap = nearest_surface(g.nodes, g.pose, o, exclude=frozenset(g.subtree(o)))
        out.append(Unassigned(o, p, s, gap, tol))
    return out


def _holds(g: ContactGraph, obj: str, snap: Snap) -> bool:
    """Whether ``obj`` could rest on its current surface once snapped (gap within reach, footprint on it)."""
    p, s = g.parent.get(obj), g.surface.get(obj)
    if p is None:
        return False
    surf = GROUND if p == ROOT else g.nodes[p].surface(s)
    return surface_gap(g.nodes[obj], g.pose[obj], p, surf, g.surface_frame(p, s), snap) is not None


def _order(g: ContactGraph, keep: dict[str, bool]) -> list[str]:
    """Objects from the lowest up, each after the parent it keeps (so supports are snapped first)."""
    low = {o: float(g.world_aabb(o)[0, 2]) for o in g.nodes}
    out: list[str] = []
    seen: set[str] = set()
    for start in sorted(g.nodes, key=low.__getitem__):
        chain, cur = [], start
        while cur != ROOT and cur not in seen:
            seen.add(cur)
            chain.append(cur)
            cur = g.parent[cur] if keep[cur] else ROOT
        out.extend(reversed(chain))
    return out


class _Patches:
    """Upward surfaces of the scene at the current poses, with their world boxes (recomputed when a pose changes)."""

    def __init__(self, g: ContactGraph):
        self.g = g
        self._cache: dict[str, tuple[np.ndarray, list[tuple[_Candidate, np.ndarray]]]] = {}

    def of(self, obj: str, pose: np.ndarray) -> list[tuple[_Candidate, np.ndarray]]:
        hit = self._cache.get(obj)
        if hit is not None and hit[0] is pose:
            return hit[1]
        out = []
        for s in self.g.nodes[obj].surfaces:
            W = pose @ s.frame
            if _is_up(W):
                c = _Candidate(obj, s, W, tf.inverse(W))
                out.append((c, _surface_patch_box(c)))
        self._cache[obj] = (pose, out)
        return out


def _assign(
    g: ContactGraph, obj: str, poses: dict, parent: dict, snap: Snap, patches: _Patches
) -> tuple[str, str] | None:
    """The highest surface that could support ``obj`` within ``snap.reach``, or ``None``."""
    node, pose = g.nodes[obj], poses[obj]
    box = node.world_aabb(pose)
    dz = snap.reach + np.sin(snap.max_tilt) * float(np.linalg.norm(box[1, :2] - box[0, :2]))
    grow = TOL.footprint_buffer + TOL.contact

    def below_obj(cand: str) -> bool:  # cand rests (so far) on obj or on one of its descendants
        cur = cand
        while cur is not None and cur != ROOT:
            if cur == obj:
                return True
            cur = parent.get(cur)
        return False

    fits = []
    gap = _ground_gap(node, pose, snap)
    if abs(gap) <= snap.reach:
        fits.append(_Fit(ROOT, GROUND.name, gap, None, None))
    for o, other in g.nodes.items():
        if o == obj or not other.surfaces or (not node.movable and other.movable) or below_obj(o):
            continue
        for c, patch in patches.of(o, poses[o]):
            if (
                np.any(patch[0, :2] > box[1, :2] + grow)
                or np.any(patch[1, :2] < box[0, :2] - grow)
                or patch[0, 2] > box[0, 2] + dz
                or patch[1, 2] < box[0, 2] - dz
            ):
                continue
            f = _fit(node, pose, c, True, snap)
            if f is not None:
                fits.append(f)
    if not fits:
        return None
    com = tf.apply(pose, np.asarray(node.com, float)[None])[0]
    best = _best(fits, com, highest=True)
    return best.owner, best.surface


def _push_out(
    node: ObjectNode,
    pose: np.ndarray,
    frame: np.ndarray,
    others: list[tuple[str, ObjectNode, np.ndarray, np.ndarray]],
    budget: float,
    query: DistanceQuery,
) -> tuple[np.ndarray, float, str | None]:
    """Move ``node`` in the plane of ``frame`` out of ``others``; ``(pose, length moved, why not done)``."""
    normal = frame[:3, 2]
    start = pose[:3, 3].copy()

    def moved() -> float:
        return float(np.linalg.norm(pose[:3, 3] - start))

    for _ in range(_PUSH_ROUNDS):
        # deeper than a quarter of R6's limit is worth a push; resting contact (about 0) is not
        worst, direction, who = -TOL.penetration / 4, None, None
        own = node.world_aabb(pose)
        for oid, other, T, box in others:
            if np.any(box[0] > own[1] + 1e-6) or np.any(box[1] < own[0] - 1e-6):
                continue
            for a in other.primitives:
                for b in node.primitives:
                    sd = query(a, T @ a.frame, b, pose @ b.frame)
                    if sd < worst:
                        worst, who = sd, oid
                        direction = np.asarray(query.result.normal, float).copy()
        if who is None:
            return pose, moved(), None
        flat = direction - (direction @ normal) * normal  # pushed in the surface plane only
        if np.linalg.norm(flat) < 0.3 * np.linalg.norm(direction):
            return pose, moved(), f"penetrates {who} by {-worst * 1000:.1f} mm from above or below (not pushed)"
        flat /= np.linalg.norm(flat)
        step = (-worst + _CLEARANCE) / max(float(flat @ direction / np.linalg.norm(direction)), 0.3)
        to = pose[:3, 3] + step * flat
        if np.linalg.norm(to - start) > budget:
            why = f"penetrates {who} by {-worst * 1000:.1f} mm, more than the snapping tolerance can push"
            return pose, moved(), why
        pose = pose.copy()
        pose[:3, 3] = to
    return pose, moved(), None


def _deepest(g: ContactGraph, a: str, b: str, query: DistanceQuery) -> tuple[float, np.ndarray | None]:
    """The deepest penetration between two objects' primitives and its normal (pointing from ``a`` to ``b``)."""
    worst, normal = np.inf, None
    for p in g.nodes[a].primitives:
        for r in g.nodes[b].primitives:
            sd = query(p, g.pose[a] @ p.frame, r, g.pose[b] @ r.frame)
            if sd < worst:
                worst, normal = sd, np.asarray(query.result.normal, float).copy()
    return worst, normal


def _separate_together(g: ContactGraph, budget: float, query: DistanceQuery) -> tuple[dict[str, float], list[str]]:
    """Push the objects of ``g`` that still penetrate apart all at once, in place; ``(length pushed, unresolved)``.

    Each round finds every penetrating pair (deeper than a quarter of R6's
    limit, as :func:`_push_out`), and moves both objects, with what rests on
    them, half the depth each along the pair's normal in the horizontal
    plane (all of it for a movable object against a fixture), every pair at
    once: an object between two neighbours is pushed both ways and the
    neighbours make room. An object is never moved further than ``budget``
    from where the object-by-object pass left it.
    """
    from .proximal import penetrating_pairs

    movable = [o for o, n in g.nodes.items() if n.movable and g.parent.get(o) is not None]
    start = {o: g.pose[o][:3, 3].copy() for o in movable}
    stuck: dict[tuple[str, str], str] = {}
    for _ in range(_TOGETHER_ROUNDS):
        pairs = penetrating_pairs(g, movable, None, query, TOL.penetration / 4)
        pushes: dict[str, np.ndarray] = {}
        stuck = {}
        for a, b, _sd in pairs:
            if g.is_ancestor(a, b) or g.is_ancestor(b, a):
                continue  # a support and what it carries: snapping put one on the other
            depth, normal = _deepest(g, a, b, query)
            flat = normal - normal[2] * np.array([0.0, 0.0, 1.0])
            if np.linalg.norm(flat) < 0.3 * np.linalg.norm(normal):
                stuck[(a, b)] = f"penetrates {b} by {-depth * 1000:.1f} mm from above or below (not pushed)"
                continue
            flat /= np.linalg.norm(flat)
            step = (-depth + _CLEARANCE) / max(float(flat @ normal / np.linalg.norm(normal)), 0.3)
            movers = [(o, sign) for o, sign in ((a, -1.0), (b, 1.0)) if o in start]
            for o, sign in movers:
                pushes[o] = pushes.get(o, np.zeros(3)) + sign * step / len(movers) * flat
        moved = False
        for o, push in pushes.items():
            if np.linalg.norm(g.pose[o][:3, 3] + push - start[o]) > budget:
                continue  # this one has gone as far as snapping may move it
            for d in g.subtree(o):
                T = g.pose[d].copy()
                T[:3, 3] += push
                g.pose[d] = T
            moved = True
        if not pairs or not moved:
            break
    left = []
    for a, b, sd in penetrating_pairs(g, movable, None, query, TOL.penetration / 4):
        if g.is_ancestor(a, b) or g.is_ancestor(b, a):
            continue
        why = stuck.get((a, b), f"penetrates {b} by {-sd * 1000:.1f} mm, more than the snapping tolerance can push")
        left.append(f"{a}: {why}")
    pushed = {o: float(np.linalg.norm(g.pose[o][:3, 3] - start[o])) for o in movable}
    return {o: d for o, d in pushed.items() if d > 1e-7}, left


def _into_box(node: ObjectNode, pose: np.ndarray, parent_pose: np.ndarray, box: np.ndarray, budget: float):
    """Shift ``node`` in its container's xy so its box lies inside ``box`` (container frame); ``(pose, moved)``."""
    inv = tf.inverse(parent_pose)
    b = node.world_aabb(inv @ pose)
    shift = np.zeros(3)
    for ax in (0, 1):
        low, high = box[0, ax] - b[0, ax], b[1, ax] - box[1, ax]
        if low > 0 and high <= 0:
            shift[ax] = min(low, -high)
        elif high > 0 and low <= 0:
            shift[ax] = -min(high, -low)
    n = float(np.linalg.norm(shift))
    if n == 0.0 or n > budget:
        return pose, 0.0
    out = pose.copy()
    out[:3, 3] += parent_pose[:3, :3] @ shift
    return out, n


def snap_scene(g: ContactGraph, tol: float, *, max_tilt: float = TOL.snap_tilt) -> SnapReport:
    """Snap a perception-grade scene onto its supports (see the module docstring).

    Parameters
    ----------
    g : ContactGraph
        The scene as loaded (an object whose inferred support is far away, the
        ground under a table, is re-assigned); not modified.
    tol : float
        Largest gap (m) between an object's lowest point and a surface plane
        that snapping closes, and largest push out of a penetration.
    max_tilt : float
        Largest tilt (rad) from a resting face that levelling removes.

    Returns
    -------
    SnapReport
        The snapped scene, one :class:`Correction` per object that moved or
        changed support, the :class:`Unassigned` objects (left where they
        are, on the ground) and what could not be repaired.
    """
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive number of metres, got {tol!r}")
    snap = Snap(reach=float(tol), max_tilt=float(max_tilt))
    nodes = g.nodes
    given = g
    # snap in the closed configuration (the file's): an opened drawer sits outside the box it rests in
    opened = [o for o, n in nodes.items() if n.joint is not None and g.status.get(o) == "opened"]
    if opened:
        g = g.copy()
        for o in opened:
            g.set_status(o, "closed")
    keep = {o: _holds(g, o, snap) for o in nodes}
    parent: dict[str, str] = {}
    surface: dict[str, str] = {}
    floating: list[str] = []
    poses = dict(g.pose)
    query = DistanceQuery()
    report = SnapReport(given)
    done: list[tuple[str, ObjectNode, np.ndarray, np.ndarray]] = []  # snapped so far: id, node, pose, world box
    patches = _Patches(g)
    for o in _order(g, keep):
        node = nodes[o]
        # geometry decides; the support the scene gave is kept when nothing fits better (the highest fit wins)
        found = _assign(g, o, poses, parent, snap, patches)
        if found is None and keep[o]:
            found = g.parent[o], g.surface[o]
        if found is None:  # rests on nothing: levelled where it is, on the ground as plain inference has it
            parent[o], surface[o] = ROOT, GROUND.name
            if node.movable:
                floating.append(o)  # a fixture may hang where it is (R4 is not for fixtures)
            lev = level_pose(node.resting_faces, node.com, poses[o], snap.max_tilt)
            if lev is not None and lev[1] > 1e-6:
                poses[o] = lev[0]
                report.corrections.append(Correction(o, ROOT, GROUND.name, tilt=lev[1], rests=False))
            done.append((o, node, poses[o], node.world_aabb(poses[o])))
            continue
        p, s = found
        parent[o], surface[o] = p, s
        surf = GROUND if p == ROOT else nodes[p].surface(s)
        F = (np.eye(4) if p == ROOT else poses[p]) @ surf.frame
        T = tf.inverse(F) @ poses[o]
        lev = level_pose(node.resting_faces, node.com, T, snap.max_tilt)
        tilt = 0.0
        if lev is None:
            report.unresolved.append(f"{o}: tilted more than {np.degrees(max_tilt):.1f} deg from every resting face")
        else:
            T, tilt = lev[0], lev[1]
        lift = -float(node.world_aabb(T)[0, 2])
        T = T.copy()
        T[2, 3] += lift
        pose = F @ T
        push = 0.0
        if surf.is_contain:
            pose, push = _into_box(node, pose, poses[p], surf.box, snap.reach)
        pose, pushed, why = _push_out(node, pose, F, done, snap.reach, query)
        push += pushed
        if why:
            report.unresolved.append(f"{o}: {why}")
        poses[o] = pose
        done.append((o, node, pose, node.world_aabb(pose)))
        was = None if (g.parent[o], g.surface[o]) == (p, s) else f"{g.parent[o]}:{g.surface[o]}"
        small = 1e-7
        if abs(lift) > small or tilt > 1e-6 or push > small or was is not None:
            report.corrections.append(
                Correction(o, p, s, lift if abs(lift) > small else 0.0, tilt if tilt > 1e-6 else 0.0, push, was)
            )

    snapped = ContactGraph(nodes, parent, surface, poses, status=g.status, swap=g.swap, name=g.name, q=g.q)
    pushed, left = _separate_together(snapped, snap.reach, query)
    if pushed or left:
        report.unresolved = [u for u in report.unresolved if ": penetrates " not in u] + left
        poses = dict(snapped.pose)
        by_object = {c.object: c for c in report.corrections}
        for o, length in pushed.items():
            c = by_object.get(o) or Correction(o, parent[o], surface[o])
            by_object[o] = dataclasses.replace(c, push=c.push + length)
        report.corrections = list(by_object.values())
    index = {o: k for k, o in enumerate(nodes)}
    report.corrections.sort(key=lambda c: index[c.object])
    floating.sort(key=index.__getitem__)
    parent = {o: parent[o] for o in nodes}
    surface = {o: surface[o] for o in nodes}
    out = ContactGraph(nodes, parent, surface, poses, status=g.status, swap=g.swap, name=g.name, q=g.q)
    for o in opened:
        out.set_status(o, "opened")
    report.scene = out
    report.unassigned = unassigned_report(out, floating, tol)
    return report


def infer_scene(g: ContactGraph, snap: float | None = None) -> SnapReport:
    """The Python side of ``cgplus infer [--snap TOL]``: supports from geometry, snapped when asked.

    Parameters
    ----------
    g : ContactGraph
        A loaded scene.
    snap : float, optional
        Tolerance (m) of :func:`snap_scene`. Without it the scene is only
        inferred (formats.md, within 2 mm) and nothing moves.

    Returns
    -------
    SnapReport
        Without ``snap``: ``g`` itself, no corrections, and the objects whose
        support was not found from geometry (their nearest surface and gap).
    """
    if snap is not None:
        return snap_scene(g, snap)
    none = {o: None for o in g.nodes}
    floating = infer_parents_report(g.nodes, g.pose, none, none)[2]
    return SnapReport(g, unassigned=unassigned_report(g, floating))
