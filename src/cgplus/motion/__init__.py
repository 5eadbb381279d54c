"""The motion level: a robot arm carries out a plan (motion.md).

- :mod:`cgplus.robot`, :mod:`cgplus.trajectory` (below io and rules): the plain robot and trajectory types;
- :mod:`.grasps`: candidate grasps from an object's primitives;
- :mod:`.ik`: inverse kinematics with TRAC-IK;
- :mod:`.world`: the robot among the scene's objects in PyBullet (FK, collisions);
- :mod:`.planning`: RRT-Connect (OMPL), shortcuts, straight tool moves;
- :mod:`.timing`: TOPP-RA time parameterisation;
- :mod:`.executor`: :func:`execute`, a Plan into a :class:`Trajectory`.

Only the plain data types load eagerly; the heavy dependencies (pybullet,
ompl, pytracik, toppra) load when :func:`execute` runs.
"""

from ..robot import RobotSpec
from ..trajectory import Holding, MotionStatus, Segment, SegmentKind, Trajectory

__all__ = ["RobotSpec", "Trajectory", "Segment", "SegmentKind", "Holding", "MotionStatus", "execute"]


def __getattr__(name):
    if name == "execute":
        from .executor import execute

        return execute
    raise AttributeError(f"module 'cgplus.motion' has no attribute {name!r}")
