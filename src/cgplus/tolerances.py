"""Tolerances of the validity rules R1-R7 (formats.md), gathered in one place.

Every comparison against a geometric threshold in cgplus reads it from
:data:`TOL`; no module writes these numbers itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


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
