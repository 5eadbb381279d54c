"""Tolerances of the validity rules R1-R7 (formats.md) and M1-M5 (motion.md), gathered in one place.

Every comparison against a geometric threshold in cgplus reads it from
:data:`TOL` (scene and plan rules) or :data:`MTOL` (trajectory rules); no
module writes these numbers itself. :func:`discretise` is the one cutting of a
joint path into configurations at most :attr:`MotionTolerances.step` apart:
the trajectory check, the executor's straight moves and the planner's final
path check all use it, so what the executor proves is what the check reads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerances:
    """Thresholds of the rules (metres, radians, square metres)."""

    contact: float = 2e-3
    """R4: lowest point within this of the surface plane; footprint points within this."""
    footprint_buffer: float = 1e-3
    """R4: the contact footprint is buffered by this."""
    angle: float = math.radians(1.0)
    """R4: surface normal up, resting-face normal down, lying cylinder axis flat."""
    com_margin: float = 1e-3
    """R4: centre of mass within this of the support polygon."""
    contain: float = 1e-3
    """R5: contained geometry within this of the container box."""
    penetration: float = 1e-3
    """R6: signed distance must be >= -penetration."""
    face_area: float = 1e-4
    """R4 / auto surfaces: mesh faces over 1 cm2 count."""
    infer_gap: float = 2e-3
    """Inference: a surface plane within this of an object's lowest point."""
    snap_tilt: float = math.radians(3.0)
    """Snapping (``--snap``): the largest tilt from a resting face that levelling removes."""

    @property
    def cos_angle(self) -> float:
        """``cos(angle)``: a unit normal is "up" when its z is at least this (R4; a surface one can stand on)."""
        return math.cos(self.angle)


TOL = Tolerances()


@dataclass(frozen=True)
class MotionTolerances:
    """Thresholds of the trajectory rules M1-M5 (motion.md; radians, metres)."""

    step: float = 0.01
    """M3: every straight piece of a path is checked at configurations at most this far apart (max over joints)."""
    joint: float = 1e-3
    """M1: a segment starts within this of where the previous one ended (and of ``home``)."""
    limit: float = 1e-9
    """M2: slack on the URDF joint limits (rounding only)."""
    penetration: float = 1e-3
    """M3: deepest allowed penetration of a link or the held object into anything."""
    support_zone: float = 0.02
    """M3: the held object may touch its support within this of the transfer's ends."""
    grasp_pos: float = 2e-3
    """M4: tool x grasp vs the object's pose, the end vs the place pose (m)."""
    grasp_angle: float = math.radians(2.0)
    """M4: the same, rotation (rad)."""
    width: float = 1e-6
    """M4: slack on the gripper's ``max_width``."""
    handle: float = 0.01
    """M5: the handle within this of the finger segment."""


MTOL = MotionTolerances()


def discretise(path, step: float = MTOL.step) -> tuple[np.ndarray, np.ndarray]:
    """Configurations along the piecewise-straight ``path`` ``(m, n)``, at most ``step`` apart on every joint.

    Returns the configurations ``(k, n)`` (every waypoint among them, in order)
    and their position along the path as waypoint index + fraction ``(k,)``.
    """
    path = np.asarray(path, float)
    if len(path) == 0:
        return path.reshape(0, path.shape[-1] if path.ndim == 2 else 0), np.zeros(0)
    qs, where = [path[:1]], [np.zeros(1)]
    for k, (a, b) in enumerate(zip(path[:-1], path[1:])):
        n = max(1, int(np.ceil(float(np.max(np.abs(b - a))) / step - 1e-12)))
        t = np.arange(1, n + 1) / n
        qs.append(a + t[:, None] * (b - a))
        where.append(k + t)
    return np.vstack(qs), np.concatenate(where)
