"""Moved to :mod:`cgplus.trajectory` (below io and rules); this name stays for branches still importing it."""

from ..trajectory import Holding, MotionStatus, Segment, SegmentKind, Trajectory

__all__ = ["Holding", "MotionStatus", "Segment", "SegmentKind", "Trajectory"]
