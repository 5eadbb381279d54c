"""Moved to :mod:`cgplus.robot` (below io and rules); this name stays for branches still importing it."""

from ..robot import RobotSpec

__all__ = ["RobotSpec"]
