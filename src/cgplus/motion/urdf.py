"""Moved to :mod:`cgplus.robot` (below io and rules); this name stays for branches still importing it."""

from ..robot import MOVABLE, UrdfJoint, UrdfModel, read_urdf

__all__ = ["MOVABLE", "UrdfJoint", "UrdfModel", "read_urdf"]
