"""Inverse kinematics of the arm with TRAC-IK (the ``pytracik`` wheel).

TRAC-IK runs KDL's Newton iterations and an SQP solver side by side and
returns the first answer within ``epsilon``; PyBullet's own damped least
squares misses 1 mm / 1 degree in most calls, too coarse for M4's grasp
tolerances. ``pytracik`` reads the joint limits of the URDF as zero, so they
are set from :attr:`RobotSpec.limits` here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._optional import require
from ..geometry import transforms as tf
from ..robot import RobotSpec
from ..sim.bullet import _Quiet

IK_TIMEOUT = 0.005
"""Seconds TRAC-IK may spend on one seed."""
IK_EPSILON = 1e-5
QUICK_TIMEOUT = 0.0015
"""Seconds per random restart: a reachable pose converges well within it; a miss costs less."""


class InverseKinematics:
    """TRAC-IK for the chain from ``robot``'s root link to its tool link."""

    def __init__(self, robot: RobotSpec):
        self.tracik = require("pytracik", extra="motion")
        self.robot = robot
        # the binding may keep pointers into these strings: they live as long as the solver
        self._args = (robot.model.root, robot.tool_link, Path(robot.urdf_path).read_text(encoding="utf-8"))
        with _Quiet():  # KDL prints a warning about the root link's inertia on stdout
            self.solver = self.tracik.TRAC_IK(*self._args, IK_TIMEOUT, IK_EPSILON, self.tracik.SolveType.Speed)
            self.quick = self.tracik.TRAC_IK(*self._args, QUICK_TIMEOUT, IK_EPSILON, self.tracik.SolveType.Speed)
        lo, hi = robot.limits
        self.lower = np.where(np.isfinite(lo), lo, -np.pi)
        self.upper = np.where(np.isfinite(hi), hi, np.pi)
        self.tracik.set_joint_limits(self.solver, self.lower.tolist(), self.upper.tolist())
        self.tracik.set_joint_limits(self.quick, self.lower.tolist(), self.upper.tolist())

    def fk(self, q, base: np.ndarray) -> np.ndarray:
        """World pose of the tool at joint values ``q`` with the base at ``base`` (4, 4)."""
        return base @ np.asarray(self.tracik.fk(self.solver, np.asarray(q, float)))

    def solve(self, target: np.ndarray, base: np.ndarray, seed, quick: bool = False) -> np.ndarray | None:
        """Joint values putting the tool at world pose ``target`` from ``seed``, or None.

        ``quick``: a shorter time budget (:data:`QUICK_TIMEOUT`), for random restarts.
        """
        T = tf.inverse(base) @ target
        x, y, z, w = tf.to_quat(T)
        solver = self.quick if quick else self.solver
        r = self.tracik.ik(solver, np.asarray(seed, float), *T[:3, 3], x, y, z, w)
        if r[0] < 0:
            return None
        q = np.asarray(r[1:], float)
        return np.clip(q, self.lower, self.upper)

    def random_seed(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(self.lower, self.upper)
