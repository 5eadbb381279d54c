"""The robot of a scene (motion.md, "The robot"): its URDF, base stations, tool and gripper.

:class:`RobotSpec` is a plain value read by :mod:`cgplus.io` from a scene's
top-level ``robot`` section; :class:`cgplus.motion.world.RobotWorld` turns it
into PyBullet bodies for kinematics and collision checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .urdf import UrdfModel, read_urdf


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """A scene's robot.

    Parameters
    ----------
    urdf : str
        The URDF path as written in the scene (relative to it, or inside ``pybullet_data``).
    urdf_path : str
        The resolved absolute path of the URDF file.
    bases : tuple of (4, 4) float
        World poses of the base link, one per station (several: a mobile base).
    tool_link : str
        The link grasps are expressed in.
    max_width, depth : float
        The gripper: widest graspable extent; reach of the fingertips past the
        tool origin along its z axis (m).
    home : (n,) float
        Joint values of the arm's actuated joints (URDF order): where every trajectory starts and ends.
    """

    urdf: str
    urdf_path: str
    bases: tuple[np.ndarray, ...]
    tool_link: str
    max_width: float
    depth: float
    home: np.ndarray
    spec: dict = field(default_factory=dict)

    @cached_property
    def model(self) -> UrdfModel:
        return read_urdf(self.urdf_path)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """The arm's actuated joints, URDF order (the columns of a trajectory's ``path``)."""
        return tuple(j.name for j in self.model.arm_joints(self.tool_link))

    @cached_property
    def limits(self) -> np.ndarray:
        """``(2, n)`` lower and upper joint limits of the arm (URDF)."""
        js = self.model.arm_joints(self.tool_link)
        return np.array([[j.lower for j in js], [j.upper for j in js]], float)

    @cached_property
    def velocity_limits(self) -> np.ndarray:
        """``(n,)`` joint speed limits (URDF ``velocity``)."""
        return np.array([j.velocity for j in self.model.arm_joints(self.tool_link)], float)

    @cached_property
    def finger_links(self) -> tuple[str, ...]:
        return tuple(self.model.finger_links(self.tool_link))
