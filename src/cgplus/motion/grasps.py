"""Candidate grasps of an object from its real geometry, ranked by cheap tests before inverse kinematics.

A grasp is the object's pose in the tool frame. The tool's z axis points from
the hand towards the fingertips (which reach ``depth`` past the tool origin)
and the fingers close along its y axis.

Candidates come from every primitive in its own orientation in the object
frame: the face pairs of a box (fingers across one pair of faces, the hand at
a face of another), a cylinder's or cone's side (eight directions about its
axis) and caps, a sphere's axes, and for a mesh its hull's oriented box and
its antipodal facet pairs (two facets with opposite normals, fingers along
them). The object's own frame and the oriented box of its whole geometry add
the directions of multi-part objects. The width of a grasp is the object's
extent between the fingers measured with the primitives' support functions,
exactly as rule M4 measures it, so a 55 mm post turned 45 degrees in its
frame is 55 mm across. Every candidate whose width is at most ``max_width``
is kept (motion.md allows extent <= ``max_width``); the fingers open
:data:`FINGER_CLEARANCE` wider when the gripper can.

No candidate is dropped by count: :func:`order` ranks them all per pick and
place by cheap tests (the approach direction against the support, the
hand's boxes at the grasp and the pre-grasp against the neighbours'
primitives), and the executor tries them in that order under its time limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..graph import ObjectNode
from ..robot import FINGER_CLEARANCE

FINGER_PAD = 0.035
"""m: how far past the object's near face the fingertips go, at most."""
TIP_MARGIN = 0.01
"""m: fingertips stay this far from the object's far face."""
HIGH = 0.025
"""m: grasps near an end of a long object hold it this far from that end (a side grasp near the top)."""
MAX_UP = 0.3
"""A grasp whose approach direction has a world z above this comes from below, through the support."""
CLEAR = 0.002
"""m: a grasp whose hand boxes overlap the neighbours by no more than this passes the cheap test."""
SIDE_ANGLES = 8
"""Directions about a cylinder's or cone's axis for side grasps (and finger directions on its caps)."""


@dataclass(frozen=True, eq=False)
class Grasp:
    """``pose``: the object's pose ``(4, 4)`` in the tool frame; ``width``: its extent between the fingers."""

    pose: np.ndarray
    width: float
    approach: np.ndarray
    """Unit approach direction (the tool's z axis) in the object frame."""
    family: str = ""
    """Which feature of the geometry the grasp takes: ``p0:+z`` (the hand at primitive 0's +z face),
    ``p1:side``, ``p1:cap+z``, ``hull:f3`` (antipodal facets), ``obb:-x``, ``frame:+y``."""

    def opening(self, max_width: float, clearance: float = FINGER_CLEARANCE) -> float:
        """How far the fingers open before closing on the object (at most ``max_width``)."""
        return float(min(max_width, self.width + clearance))


class NoGrasp(Exception):
    """No candidate grasp fits the gripper."""


def _frame(approach: np.ndarray, finger: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Tool pose in the object frame: z along ``approach``, y along ``finger``, at ``origin``."""
    z = approach / np.linalg.norm(approach)
    y = finger - z * (finger @ z)
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, origin
    return T


def extent(node: ObjectNode, u: np.ndarray) -> tuple[float, float]:
    """``(lo, hi)``: the object's geometry spans ``[lo, hi]`` along unit ``u`` (object frame), exactly."""
    u = np.asarray(u, float)
    hi = lo = -np.inf
    for p in node.primitives:
        F = p.frame
        d = F[:3, :3].T @ u
        c = float(F[:3, 3] @ u)
        hi = max(hi, c + float(p.support(d[None])[0]))
        lo = max(lo, -c + float(p.support(-d[None])[0]))
    return -lo, hi


def _perp(u: np.ndarray) -> np.ndarray:
    ref = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    v = np.cross(u, ref)
    return v / np.linalg.norm(v)


def _box_pairs(R: np.ndarray, family: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """Hand at each face of a box with axes ``R`` (columns), fingers across each of the two other pairs."""
    out = []
    names = "xyz"
    for a in range(3):
        for sign in (1.0, -1.0):
            for f in range(3):
                if f == a:
                    continue
                for fs in (1.0, -1.0):
                    face = f"{'+' if sign > 0 else '-'}{names[a]}"
                    out.append((-sign * R[:, a], fs * R[:, f], f"{family}:{face}"))
    return out


def _round_pairs(axis: np.ndarray, family: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """A body of revolution about ``axis``: side grasps about it, and both caps with fingers turned about it."""
    ref = _perp(axis)
    other = np.cross(axis, ref)
    out = []
    for k in range(SIDE_ANGLES):
        th = 2 * np.pi * k / SIDE_ANGLES
        approach = np.cos(th) * ref + np.sin(th) * other
        finger = np.cross(axis, approach)
        out += [(approach, finger, f"{family}:side"), (approach, -finger, f"{family}:side")]
    for sign, cap in ((1.0, "cap+z"), (-1.0, "cap-z")):
        for k in range(SIDE_ANGLES):
            th = 2 * np.pi * k / SIDE_ANGLES
            out.append((-sign * axis, np.cos(th) * ref + np.sin(th) * other, f"{family}:{cap}"))
    return out


def _hull_pairs(points: np.ndarray, hull, R_hull: np.ndarray, family: str) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """A mesh: its oriented box's face pairs, and fingers on each antipodal pair of hull facets."""
    import trimesh

    T, _ = trimesh.bounds.oriented_bounds(points)
    R = tf.inverse(T)[:3, :3]
    out = _box_pairs(R, f"{family}:obb")
    from ..geometry.primitives import hull_facets

    facets = [(R_hull @ np.asarray(n, float), a) for n, a in hull_facets(hull) if a > 1e-4]
    for i, (n, _) in enumerate(facets):
        for m, _ in facets[i + 1 :]:
            if n @ m > -0.97:
                continue
            finger = (n - m) / np.linalg.norm(n - m)
            for axis in R.T:
                approach = axis - finger * (axis @ finger)
                if np.linalg.norm(approach) < 0.5:
                    continue
                approach /= np.linalg.norm(approach)
                for s in (1.0, -1.0):
                    out += [(s * approach, finger, f"{family}:f{i}"), (s * approach, -finger, f"{family}:f{i}")]
    return out


def _directions(node: ObjectNode) -> list[tuple[np.ndarray, np.ndarray, str]]:
    """(approach, finger, family) direction pairs in the object frame, from every primitive."""
    out = []
    for k, p in enumerate(node.primitives):
        R = p.frame[:3, :3]
        if p.kind in ("box", "sphere"):
            out += _box_pairs(R, f"p{k}")
        elif p.kind in ("cylinder", "cone"):
            out += _round_pairs(R[:, 2], f"p{k}")
        elif p.kind == "mesh":
            pts = tf.apply(p.frame, np.asarray(p.hull.vertices, float))
            out += _hull_pairs(pts, p.hull, R, f"p{k}")
    if len(node.primitives) > 1:
        import trimesh

        pts = np.vstack([tf.apply(p.frame, p.points) for p in node.primitives])
        T, _ = trimesh.bounds.oriented_bounds(pts)
        out += _box_pairs(tf.inverse(T)[:3, :3], "obb")
    out += _box_pairs(np.eye(3), "frame")
    return out


def candidate_grasps(
    node: ObjectNode, max_width: float, depth: float, clearance: float = FINGER_CLEARANCE
) -> list[Grasp]:
    """Every grasp of ``node`` whose width between the fingers is at most ``max_width`` (object frame).

    ``clearance`` does not filter (see :data:`FINGER_CLEARANCE`); it is taken so
    that callers pass the gripper's one value around. Ranking is per pose: :func:`order`.
    """
    del clearance
    out, seen = [], set()
    for approach, finger, family in _directions(node):
        a = approach / np.linalg.norm(approach)
        f = finger - a * (finger @ a)
        if np.linalg.norm(f) < 1e-6:
            continue
        f /= np.linalg.norm(f)
        x = np.cross(f, a)
        flo, fhi = extent(node, f)
        width = fhi - flo
        if width > max_width + 1e-9:
            continue
        alo, ahi = extent(node, a)
        xlo, xhi = extent(node, x)
        span = ahi - alo
        pad = min(FINGER_PAD, max(span - TIP_MARGIN, 0.005))
        along = [(xlo + xhi) / 2]
        if xhi - xlo > 2 * HIGH + 0.02:  # a long object: near either end too (a side grasp near the top)
            along += [xhi - HIGH, xlo + HIGH]
        for t in along:
            origin = a * (alo + pad - depth) + f * (flo + fhi) / 2 + x * t
            key = (*np.round(a, 3), *np.round(f, 3), *np.round(origin, 3))
            if key in seen:
                continue
            seen.add(key)
            out.append(Grasp(tf.inverse(_frame(a, f, origin)), float(width), a, family))
    return out


def narrowest(node: ObjectNode) -> float:
    """The object's least width between two fingers over every candidate direction (m)."""
    best = np.inf
    for approach, finger, _ in _directions(node):
        a = approach / np.linalg.norm(approach)
        f = finger - a * (finger @ a)
        if np.linalg.norm(f) < 1e-6:
            continue
        lo, hi = extent(node, f / np.linalg.norm(f))
        best = min(best, hi - lo)
    return float(best)


def rank(grasps: list[Grasp], T_obj: np.ndarray, max_up: float = MAX_UP) -> list[Grasp]:
    """Grasps usable at object pose ``T_obj``, top-down first; none approaches from below (through its support)."""
    scored = []
    for g in grasps:
        dz = float((T_obj[:3, :3] @ g.approach)[2])
        if dz <= max_up:
            scored.append((dz, len(scored), g))
    return [g for _, _, g in sorted(scored, key=lambda t: (round(t[0], 3), t[1]))]


# -- cheap tests: the hand's boxes against the neighbours' primitives -------------------------------


@dataclass(frozen=True)
class Boxes:
    """Oriented boxes: ``center`` (n, 3), ``axes`` (n, 3, 3) (columns), ``half`` (n, 3) half extents."""

    center: np.ndarray
    axes: np.ndarray
    half: np.ndarray

    def __len__(self) -> int:
        return len(self.center)

    def moved(self, T: np.ndarray) -> Boxes:
        """The boxes carried by the rigid motion ``T`` (4, 4)."""
        return Boxes(self.center @ T[:3, :3].T + T[:3, 3], T[:3, :3] @ self.axes, self.half)


def primitive_boxes(primitives, frames: np.ndarray) -> Boxes:
    """Oriented bounding boxes of ``primitives`` at world ``frames`` (n, 4, 4)."""
    cs, ax, hs = [], [], []
    for p, F in zip(primitives, frames):
        if p.kind == "box":
            c, h = np.zeros(3), np.asarray(p.size, float) / 2
        elif p.kind == "sphere":
            c, h = np.zeros(3), np.full(3, p.radius)
        elif p.kind in ("cylinder", "cone"):
            c, h = np.zeros(3), np.array([p.radius, p.radius, p.height / 2])
        else:
            pts = p.points
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            c, h = (lo + hi) / 2, (hi - lo) / 2
        cs.append(F[:3, :3] @ c + F[:3, 3])
        ax.append(F[:3, :3])
        hs.append(h)
    if not cs:
        return Boxes(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))
    return Boxes(np.array(cs), np.array(ax), np.array(hs))


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.stack(
        [
            u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1],
            u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2],
            u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0],
        ],
        axis=-1,
    )


def overlap(a: Boxes, b: Boxes) -> np.ndarray:
    """``(len(a), len(b))`` penetration depth of each pair of oriented boxes (0 when apart), by separating axes."""
    na, nb = len(a), len(b)
    if not na or not nb:
        return np.zeros((na, nb))
    A = np.broadcast_to(a.axes[:, None], (na, nb, 3, 3))
    B = np.broadcast_to(b.axes[None, :], (na, nb, 3, 3))
    axes = [A[..., :, i] for i in range(3)] + [B[..., :, j] for j in range(3)]
    axes += [_cross(A[..., :, i], B[..., :, j]) for i in range(3) for j in range(3)]
    L = np.stack(axes, axis=2)  # (na, nb, 15, 3)
    norm = np.sqrt(np.einsum("ijkd,ijkd->ijk", L, L))
    ok = norm > 1e-9
    L = L / np.where(ok, norm, 1.0)[..., None]
    d = b.center[None, :, :] - a.center[:, None, :]
    ra = np.einsum("ijkc,ic->ijk", np.abs(np.einsum("ijkd,ijdc->ijkc", L, A)), a.half)
    rb = np.einsum("ijkc,jc->ijk", np.abs(np.einsum("ijkd,ijdc->ijkc", L, B)), b.half)
    sep = ra + rb - np.abs(np.einsum("ijkd,ijd->ijk", L, d))
    sep = np.where(ok, sep, np.inf)
    return np.maximum(sep.min(axis=2), 0.0)


def hand_cost(
    grasps: list[Grasp], T_obj: np.ndarray, hand: Boxes, obstacles: Boxes, back: float, max_width: float
) -> np.ndarray:
    """``(len(grasps),)``: the deepest overlap (m) of the hand's boxes with ``obstacles``, at the grasp and ``back`` m behind it.

    ``hand``: boxes in the tool frame with the fingers open at ``max_width``
    (the fingers' boxes are the ones off the tool's y = 0 plane; they close to
    each grasp's opening). Only obstacles within reach of the hand count.
    """
    n, h = len(grasps), len(hand)
    if not n or not len(obstacles) or not h:
        return np.zeros(n)
    reach = float(np.linalg.norm(hand.center, axis=1).max() + np.linalg.norm(hand.half, axis=1).max() + back)
    near = np.linalg.norm(obstacles.center - T_obj[:3, 3], axis=1) - np.linalg.norm(obstacles.half, axis=1) < reach
    if not near.any():
        return np.zeros(n)
    obstacles = Boxes(obstacles.center[near], obstacles.axes[near], obstacles.half[near])
    side = np.sign(np.round(hand.center[:, 1], 4))
    centers, axes = [], []
    for g in grasps:
        c = hand.center.copy()
        c[:, 1] -= side * (max_width - g.opening(max_width)) / 2
        T = T_obj @ tf.inverse(g.pose)
        R = T[:3, :3]
        for dz in (0.0, -back):
            centers.append((c + [0.0, 0.0, dz]) @ R.T + T[:3, 3])
            axes.append(np.broadcast_to(R, (h, 3, 3)))
    boxes = Boxes(np.concatenate(centers), np.concatenate(axes), np.tile(hand.half, (2 * n, 1)))
    depth = overlap(boxes, obstacles).max(axis=1)
    return depth.reshape(n, 2 * h).max(axis=1)


def order(
    grasps: list[Grasp],
    T_pick: np.ndarray,
    T_places: list[np.ndarray],
    cost_pick: np.ndarray | None = None,
    cost_place: np.ndarray | None = None,
) -> list[Grasp]:
    """Every grasp usable at ``T_pick`` and at one of ``T_places``, the most promising first.

    Those whose hand is clear (``cost_*`` at most :data:`CLEAR`) at both ends first, then by
    the deeper overlap; among equals, the one coming most from above at the
    pick and the place (a hand from above disturbs the neighbours least).
    """
    n = len(grasps)
    cp = np.zeros(n) if cost_pick is None else cost_pick
    cq = np.zeros(n) if cost_place is None else cost_place
    keys = []
    for k, g in enumerate(grasps):
        up0 = float((T_pick[:3, :3] @ g.approach)[2])
        ups = [float((T[:3, :3] @ g.approach)[2]) for T in T_places]
        if up0 > MAX_UP or min(ups) > MAX_UP:
            continue
        worst = max(cp[k], cq[k])
        keys.append((worst > CLEAR, round(worst, 3), round(up0 + min(ups), 2), k))
    keys.sort()
    return [grasps[k] for *_, k in keys]


def symmetries(node: ObjectNode, tol: float = 1e-6) -> list[np.ndarray]:
    """Turns ``(4, 4)`` about the object's z axis that map its geometry onto itself (identity excluded).

    Known for one primitive centred on the object's z axis: a box turns by a
    half turn (a quarter turn too when its base is square), a z-aligned
    cylinder, cone or sphere by any angle (eighths of a turn are offered).
    Placing the object turned by one of these fills the same space.
    """
    if len(node.primitives) != 1:
        return []
    p = node.primitives[0]
    F = p.frame
    if np.linalg.norm(F[:2, 3]) > tol or abs(abs(F[2, 2]) - 1.0) > tol:
        return []
    if p.kind == "box":
        sx, sy = (np.abs(F[:3, :3]) @ np.asarray(p.size, float))[:2]
        steps = [1, 2, 3] if abs(sx - sy) < tol else [2]
        angles = [k * np.pi / 2 for k in steps]
    elif p.kind in ("cylinder", "cone", "sphere"):
        angles = [k * np.pi / 4 for k in range(1, 8)]
    else:
        return []
    return [tf.planar(0.0, 0.0, a) for a in angles]
