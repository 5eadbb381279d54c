"""Time parameterisation of joint paths with TOPP-RA (the ``toppra`` wheel).

The path stays the piecewise-linear one that was collision-checked: TOPP-RA
runs on a spline through its waypoints (parameterised by arc length) under
the URDF speed limits and :data:`ACCELERATION` limits, and each waypoint gets
the time at which the time-optimal motion reaches its arc length. Moving
along straight pieces between the timed waypoints therefore never leaves the
checked path.

When TOPP-RA fails (numerically, or its answer stalls) it is tried again with
relaxed constraints: a finer grid and half the acceleration, then the speed
limits alone; only then constant speed within the limits. Which one timed a
segment is recorded (:data:`TOPPRA`, :data:`RELAXED`, :data:`VELOCITY`,
:data:`CONSTANT`: the segment's optional ``timing`` field), and every answer
has one increasing time per waypoint.
"""

from __future__ import annotations

import logging

import numpy as np

from .._optional import require

ACCELERATION = 3.0
"""rad/s^2 on every joint."""
SPEED_SCALE = 0.5
"""Fraction of the URDF speed limits used (a careful arm)."""
GRID = 40

TOPPRA = "toppra"
"""Time-optimal under the speed and acceleration limits."""
RELAXED = "toppra-relaxed"
"""TOPP-RA on a finer grid with half the acceleration limit (the first try failed)."""
VELOCITY = "toppra-velocity"
"""TOPP-RA under the speed limits only (both tries with accelerations failed)."""
CONSTANT = "constant-speed"
"""Constant speed within the limits: a tiny or degenerate path, or every TOPP-RA try failed."""
METHODS = (TOPPRA, RELAXED, VELOCITY, CONSTANT)


def _constant_times(path: np.ndarray, vmax: np.ndarray) -> np.ndarray:
    """Times at constant speed within the limits, one per waypoint of ``path``."""
    if len(path) < 2:
        return np.zeros(len(path))
    dt = np.max(np.abs(np.diff(path, axis=0)) / vmax, axis=1)
    return np.concatenate([[0.0], np.cumsum(np.maximum(dt, 1e-3))])


def _toppra(path: np.ndarray, s: np.ndarray, vmax: np.ndarray, amax: float | None, grid_n: int) -> np.ndarray | None:
    """Waypoint times ``(m,)`` from TOPP-RA, or None when it fails or stalls."""
    ta = require("toppra", extra="motion")
    logging.getLogger("toppra").setLevel(logging.ERROR)
    p, ss = path, s
    if len(p) == 2:  # through 2 points a spline is the straight line; its midpoint gives TOPP-RA a cubic
        p = np.vstack([p[0], p.mean(axis=0), p[1]])
        ss = np.array([0.0, s[-1] / 2, s[-1]])
    n = p.shape[1]
    try:
        spline = ta.SplineInterpolator(ss, p, bc_type="clamped")
        constraints = [ta.constraint.JointVelocityConstraint(np.stack([-vmax, vmax], axis=1))]
        if amax is not None:
            alim = np.stack([-np.full(n, amax), np.full(n, amax)], axis=1)
            constraints.append(ta.constraint.JointAccelerationConstraint(alim))
        grid = np.linspace(0.0, s[-1], grid_n)
        inst = ta.algorithm.TOPPRA(constraints, spline, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    except Exception:  # TOPP-RA failed numerically on this path
        return None
    if sd is None or len(sd) != len(grid) or not np.all(np.isfinite(sd)):
        return None
    sd = np.maximum(sd, 0.0)
    if np.any(sd[1:-1] < 1e-6):  # stalled inside the path: the answer is not usable
        return None
    dt = 2.0 * np.diff(grid) / np.maximum(sd[:-1] + sd[1:], 1e-9)
    t = np.interp(s, grid, np.concatenate([[0.0], np.cumsum(dt)]))
    # strictly increasing even where two waypoints fall at the same instant
    t = np.maximum.accumulate(t + np.arange(len(t)) * 1e-6)
    return t if np.all(np.isfinite(t)) else None


def time_path_with(path: np.ndarray, vmax: np.ndarray, amax: float = ACCELERATION) -> tuple[np.ndarray, str]:
    """Increasing times ``(m,)`` for waypoints ``path`` ``(m, n)``, starting at 0, and how they were found.

    The method is one of :data:`METHODS`; the times always number one per waypoint.
    """
    path = np.asarray(path, float)
    vmax = np.asarray(vmax, float) * SPEED_SCALE
    if len(path) < 2:
        return np.zeros(len(path)), CONSTANT
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    slow = _constant_times(path, vmax)
    if s[-1] < 1e-4 or np.any(seg < 1e-9):
        return slow, CONSTANT
    grid_n = max(GRID, min(len(s) * 2, 200))
    tries = ((TOPPRA, amax, grid_n), (RELAXED, amax / 2, min(2 * grid_n, 400)), (VELOCITY, None, grid_n))
    for method, a, n_grid in tries:
        t = _toppra(path, s, vmax, a, n_grid)
        # an answer far slower than constant speed is a numerical failure too
        if t is not None and len(t) == len(path) and t[-1] <= 4.0 * slow[-1] + 1.0:
            return t, method
    return slow, CONSTANT


def time_path(path: np.ndarray, vmax: np.ndarray, amax: float = ACCELERATION) -> np.ndarray:
    """:func:`time_path_with` without the method."""
    return time_path_with(path, vmax, amax)[0]
