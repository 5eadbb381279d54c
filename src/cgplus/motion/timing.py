"""Time parameterisation of joint paths with TOPP-RA (the ``toppra`` wheel).

The path stays the piecewise-linear one that was collision-checked: TOPP-RA
runs on a spline through its waypoints (parameterised by arc length) under
the URDF speed limits and :data:`ACCELERATION` limits, and each waypoint gets
the time at which the time-optimal motion reaches its arc length. Moving
along straight pieces between the timed waypoints therefore never leaves the
checked path.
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


def _fallback_times(path: np.ndarray, vmax: np.ndarray) -> np.ndarray:
    """Times at constant speed within the limits (for tiny or degenerate paths)."""
    dt = np.max(np.abs(np.diff(path, axis=0)) / vmax, axis=1)
    return np.concatenate([[0.0], np.cumsum(np.maximum(dt, 1e-3))])


def time_path(path: np.ndarray, vmax: np.ndarray, amax: float = ACCELERATION) -> np.ndarray:
    """Increasing times ``(m,)`` for waypoints ``path`` ``(m, n)``, starting at 0, at rest at both ends."""
    path = np.asarray(path, float)
    vmax = np.asarray(vmax, float) * SPEED_SCALE
    if len(path) < 2:
        return np.zeros(len(path))
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] < 1e-4 or np.any(seg < 1e-9):
        return _fallback_times(path, vmax)
    ta = require("toppra", extra="motion")
    logging.getLogger("toppra").setLevel(logging.ERROR)
    try:
        # through 2 points a spline is the straight line; add its midpoint so TOPP-RA has a cubic
        if len(path) == 2:
            path = np.vstack([path[0], path.mean(axis=0), path[1]])
            s = np.array([0.0, s[-1] / 2, s[-1]])
        spline = ta.SplineInterpolator(s, path, bc_type="clamped")
        n = path.shape[1]
        vlim = np.stack([-vmax, vmax], axis=1)
        alim = np.stack([-np.full(n, amax), np.full(n, amax)], axis=1)
        pc_v = ta.constraint.JointVelocityConstraint(vlim)
        pc_a = ta.constraint.JointAccelerationConstraint(alim)
        grid = np.linspace(0.0, s[-1], max(GRID, min(len(s) * 2, 200)))
        inst = ta.algorithm.TOPPRA([pc_v, pc_a], spline, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    except Exception:  # TOPP-RA failed numerically on this path: constant speed is always admissible
        return _fallback_times(path if len(path) == len(seg) + 1 else path, vmax)
    if sd is None or not np.all(np.isfinite(sd)):
        return _fallback_times(path, vmax)
    sd = np.maximum(sd, 0.0)
    if np.any(sd[1:-1] < 1e-6):  # stalled inside the path: TOPP-RA's answer is not usable
        return _fallback_times(path, vmax)
    ds = np.diff(grid)
    dt = 2.0 * ds / np.maximum(sd[:-1] + sd[1:], 1e-9)
    t_grid = np.concatenate([[0.0], np.cumsum(dt)])
    t = np.interp(s, grid, t_grid)
    if len(t) != len(seg) + 1:  # the midpoint added above
        t = t[[0, -1]]
    # strictly increasing even where TOPP-RA put two waypoints at the same instant
    t = np.maximum.accumulate(t + np.arange(len(t)) * 1e-6)
    slow = _fallback_times(path if len(path) == len(t) else path[[0, -1]], vmax)
    if not np.isfinite(t[-1]) or t[-1] > 4.0 * slow[-1] + 1.0:
        return slow
    return t
