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

FINGER_CLEARANCE = 0.01
"""m, the default of ``gripper.clearance``: the fingers open this much wider than the object (5 mm a side).

Why: the pads must clear the object's sides while the hand descends, against
the IK error, the 2 mm pose tolerance of M4 and a perceived pose's error. It
does not limit what fits: an object wider than ``max_width - clearance`` but
no wider than ``max_width`` is taken with the fingers fully open (M3 allows
the fingers to touch the object they grasp during the approach)."""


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
    clearance : float
        How much wider than the object the fingers open before closing, when
        they can (m; ``gripper.clearance``, default
        :data:`FINGER_CLEARANCE`). It never refuses an
        object up to ``max_width``.
    finger_joints : tuple of str
        The gripper's finger joints (``gripper.joints``); empty: every movable
        joint below the tool link.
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
    clearance: float = FINGER_CLEARANCE
    finger_joints: tuple[str, ...] = ()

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
    def fingers(self) -> tuple:
        """The gripper's finger joints (:class:`cgplus.motion.urdf.UrdfJoint`): the named ones, else those below the tool."""
        if self.finger_joints:
            by_name = {j.name: j for j in self.model.joints}
            return tuple(by_name[n] for n in self.finger_joints)
        return tuple(self.model.finger_joints(self.tool_link))

    @cached_property
    def finger_links(self) -> tuple[str, ...]:
        """Links moved by the finger joints (and everything below them)."""
        out = []
        for j in self.fingers:
            out += [j.child, *self.model.descendants(j.child)]
        return tuple(dict.fromkeys(out))
