"""Inverse kinematics of the arm: damped least squares with an iteration budget (deterministic).

TRAC-IK (``pytracik``) races KDL's Newton iterations against an SQP solver
in two threads under a time limit and restarts randomly from an unseeded
generator: the same call returns different joint values from run to run, so
a trajectory could not be reproduced from its seed. This solver is
Levenberg-Marquardt on KDL's forward kinematics of the chain (through
``pytracik``; they agree with PyBullet's to 1e-6), with joint limits by
clipping and a budget counted in iterations: the same target and seed give the same answer on every run.
Random restarts are the caller's, drawn from the executor's seeded generator
(:meth:`InverseKinematics.random_seed`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .._optional import require
from ..geometry import transforms as tf
from ..robot import RobotSpec
from ..sim.bullet import _Quiet

IK_ITERATIONS = 150
"""Iterations per call, restarts included (a reachable pose converges in 5-20 from a near seed)."""
QUICK_ITERATIONS = 40
"""Iterations per random restart: a miss costs less."""
IK_EPSILON = 1e-5
"""Position (m) and rotation (rad) error at which a solution is accepted."""
STALL = 6
"""Iterations without a 10 % decrease of the squared error after which a seed is given up."""
MAX_STEP = 0.3
"""rad: largest joint change of one iteration."""


def _log_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis x angle) of ``R``."""
    c = (np.trace(R) - 1.0) / 2.0
    c = min(1.0, max(-1.0, c))
    angle = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return w / 2.0
    if math.pi - angle < 1e-6:  # half a turn: the axis from the symmetric part
        k = int(np.argmax(np.diag(R)))
        a = (R[:, k] + np.eye(3)[k]) / math.sqrt(max(2.0 * (1.0 + R[k, k]), 1e-12))
        return a * angle
    return w * (angle / (2.0 * math.sin(angle)))


class InverseKinematics:
    """Forward and inverse kinematics of the chain from ``robot``'s root link to its tool link.

    Forward kinematics are KDL's (through ``pytracik``, about 6 us a call); the
    Jacobian is taken by finite differences of them.
    """

    def __init__(self, robot: RobotSpec):
        self.tracik = require("pytracik", extra="motion")
        self.robot = robot
        # the binding may keep pointers into these strings: they live as long as the solver
        self._args = (robot.model.root, robot.tool_link, Path(robot.urdf_path).read_text(encoding="utf-8"))
        with _Quiet():  # KDL prints a warning about the root link's inertia on stdout
            self.solver = self.tracik.TRAC_IK(*self._args, 0.005, IK_EPSILON, self.tracik.SolveType.Speed)
        lo, hi = robot.limits
        self.lower = np.where(np.isfinite(lo), lo, -np.pi)
        self.upper = np.where(np.isfinite(hi), hi, np.pi)
        self._n = len(self.lower)

    def _fk(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose in the root frame ``(4, 4)`` and the geometric Jacobian ``(6, n)`` (linear; angular)."""
        fk, solver = self.tracik.fk, self.solver
        T = np.asarray(fk(solver, q), float)
        h = 1e-7
        Ts = np.array([fk(solver, q + h * e) for e in np.eye(self._n)])
        J = np.empty((6, self._n))
        J[:3] = ((Ts[:, :3, 3] - T[:3, 3]) / h).T
        M = Ts[:, :3, :3] @ T[:3, :3].T  # the small rotation of each perturbation, world axes
        J[3] = (M[:, 2, 1] - M[:, 1, 2]) / (2 * h)
        J[4] = (M[:, 0, 2] - M[:, 2, 0]) / (2 * h)
        J[5] = (M[:, 1, 0] - M[:, 0, 1]) / (2 * h)
        return T, J

    def fk(self, q, base: np.ndarray) -> np.ndarray:
        """World pose of the tool at joint values ``q`` with the base at ``base`` (4, 4)."""
        return base @ np.asarray(self.tracik.fk(self.solver, np.asarray(q, float)), float)

    def solve(self, target: np.ndarray, base: np.ndarray, seed, quick: bool = False) -> np.ndarray | None:
        """Joint values putting the tool at world pose ``target`` from ``seed``, or None.

        A seed that stalls in a local minimum is followed by restarts from
        configurations drawn from a generator of fixed seed (as TRAC-IK restarts
        its Newton iterations), within :data:`IK_ITERATIONS` in all; ``quick``
        (for the caller's own random restarts): :data:`QUICK_ITERATIONS` from
        ``seed`` alone.
        """
        T = tf.inverse(base) @ target
        budget = QUICK_ITERATIONS if quick else IK_ITERATIONS
        rng = None
        q0 = np.asarray(seed, float)
        while budget > 0:
            q, used = self._descend(T, q0, budget)
            if q is not None:
                return q
            budget -= used
            if quick:
                return None
            rng = rng if rng is not None else np.random.default_rng(0)
            q0 = rng.uniform(self.lower, self.upper)
        return None

    def _descend(self, T: np.ndarray, seed, budget: int) -> tuple[np.ndarray | None, int]:
        """Levenberg-Marquardt from ``seed``: the solution (or None on a stall or the budget's end), iterations used."""
        q = np.clip(np.asarray(seed, float), self.lower, self.upper)

        def error(q):
            Tc, J = self._fk(q)
            e = np.concatenate([T[:3, 3] - Tc[:3, 3], _log_rotation(T[:3, :3] @ Tc[:3, :3].T)])
            return e, J

        e, J = error(q)
        cost = float(e @ e)
        lam = 1e-2
        stalled = 0
        for it in range(budget):
            if np.linalg.norm(e[:3]) < IK_EPSILON and np.linalg.norm(e[3:]) < IK_EPSILON:
                return q, it
            if stalled >= STALL:  # a local minimum (often at a joint limit): another seed will do better
                return None, it
            A = J @ J.T + lam * np.eye(6)
            dq = J.T @ np.linalg.solve(A, e)
            big = float(np.max(np.abs(dq)))
            if big > MAX_STEP:
                dq *= MAX_STEP / big
            q_new = np.clip(q + dq, self.lower, self.upper)
            e_new, J_new = error(q_new)
            c_new = float(e_new @ e_new)
            if c_new < cost:
                stalled = stalled + 1 if c_new > 0.9 * cost else 0
                q, e, J, cost = q_new, e_new, J_new, c_new
                lam = max(lam * 0.3, 1e-6)
            else:
                stalled += 1
                lam = min(lam * 4.0, 1e3)
        if np.linalg.norm(e[:3]) < IK_EPSILON and np.linalg.norm(e[3:]) < IK_EPSILON:
            return q, budget
        return None, budget

    def random_seed(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(self.lower, self.upper)
