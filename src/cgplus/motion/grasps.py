"""Candidate grasps of an object from its primitives (issue 14, item 2).

A grasp is the object's pose in the tool frame. The tool's z axis points from
the hand towards the fingertips (which reach ``depth`` past the tool origin)
and the fingers close along its y axis. Candidates approach the object's box
(its primitives' bounding box in the object frame) along each of its six
axes, the fingers across one of the two others, in both finger directions;
a lone cylinder is also taken from the side at eight angles about its axis.
Only grasps whose extent between the fingers fits ``max_width`` are kept;
they are ranked top-down first, since a hand from above disturbs the
neighbours least.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..graph import ObjectNode

CLEARANCE = 0.01
"""m: the fingers open this much wider than the object."""
FINGER_PAD = 0.035
"""m: how far past the object's near face the fingertips go, at most."""
TIP_MARGIN = 0.01
HIGH = 0.025
"""m: side grasps near the top hold the object this far below its top."""
"""m: fingertips stay this far from the object's far face."""


@dataclass(frozen=True, eq=False)
class Grasp:
    """``pose``: the object's pose ``(4, 4)`` in the tool frame; ``width``: its extent between the fingers."""

    pose: np.ndarray
    width: float
    approach: np.ndarray
    """Unit approach direction (the tool's z axis) in the object frame."""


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


def _grasp(center, approach, finger, half_a: float, width: float, depth: float) -> Grasp:
    pad = min(FINGER_PAD, max(2 * half_a - TIP_MARGIN, 0.005))
    origin = center - approach * (half_a + depth - pad)
    T_obj_tool = _frame(approach, finger, origin)
    return Grasp(tf.inverse(T_obj_tool), float(width), approach / np.linalg.norm(approach))


def candidate_grasps(node: ObjectNode, max_width: float, depth: float) -> list[Grasp]:
    """Every grasp of ``node`` whose width fits ``max_width`` (object frame; ranking is per pose, see :func:`rank`)."""
    lo, hi = node.local_aabb()
    center, half = (lo + hi) / 2, (hi - lo) / 2
    axes = np.eye(3)
    out = []
    for a in range(3):
        for sign in (1.0, -1.0):
            approach = -sign * axes[a]
            for f in range(3):
                if f == a or 2 * half[f] > max_width - CLEARANCE:
                    continue
                for fs in (1.0, -1.0):
                    out.append(_grasp(center, approach, fs * axes[f], half[a], 2 * half[f], depth))
                    if a != 2 and half[2] - HIGH > 0.01:  # from the side, also near the top: the wrist clears floors
                        high = center + axes[2] * (half[2] - HIGH)
                        out.append(_grasp(high, approach, fs * axes[f], half[a], 2 * half[f], depth))
    prims = node.primitives
    if len(prims) == 1 and prims[0].kind == "cylinder" and 2 * prims[0].radius <= max_width - CLEARANCE:
        c = prims[0]
        axis, mid, r = c.frame[:3, 2], c.frame[:3, 3], float(c.radius)
        ref = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
        ref /= np.linalg.norm(ref)
        for k in range(8):
            th = k * np.pi / 4
            approach = np.cos(th) * ref + np.sin(th) * np.cross(axis, ref)
            finger = np.cross(axis, approach)
            out.append(_grasp(mid, approach, finger, r, 2 * r, depth))
            if c.height / 2 - HIGH > 0.01:
                out.append(_grasp(mid + axis * (c.height / 2 - HIGH), approach, finger, r, 2 * r, depth))
    return out


def rank(grasps: list[Grasp], T_obj: np.ndarray, max_up: float = 0.3) -> list[Grasp]:
    """Grasps usable at object pose ``T_obj``, top-down first; none approaches from below."""
    scored = []
    for g in grasps:
        dz = float((T_obj[:3, :3] @ g.approach)[2])
        if dz <= max_up:
            scored.append((dz, len(scored), g))
    return [g for _, _, g in sorted(scored, key=lambda t: (round(t[0], 3), t[1]))]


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
