"""Collision-free joint paths: OMPL's RRT-Connect, path shortening, straight tool moves.

The OMPL 2 wheel (``ompl``) plans in the box of the arm's joint limits with a
Python validity callback (a PyBullet collision query, about 0.1 ms). Its
RRT-Connect spins until its time limit when the start or the goal is invalid,
so both are checked first. Every returned path is re-checked along straight
pieces at most :data:`CHECK_STEP` rad apart, the resolution of rule M3.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .._optional import require
from ..geometry import transforms as tf
from ..tolerances import MTOL, discretise
from .failures import MotionFailure, OutOfTime

CHECK_STEP = MTOL.step
"""rad: straight pieces are checked at most this far apart on every joint (motion.md, M3)."""
PLAN_STEP = MTOL.step
"""rad: resolution of the planner's own edge checks (OMPL's motion validator), the rules' resolution."""
RRT_ITERATIONS = 4000
"""Iterations of RRT-Connect per query (a count, not a time: the answer depends on the seed only)."""
SHORTCUTS = 60
"""Random shortcut attempts on a path found by RRT-Connect."""
JUMP = 0.25
"""rad: largest joint change allowed between two IK solutions 1 cm apart on a straight tool move."""


def interpolate(path: np.ndarray, step: float = CHECK_STEP) -> np.ndarray:
    """Waypoints of ``path`` ``(m, n)`` with every straight piece cut at most ``step`` apart (max norm)."""
    return discretise(path, step)[0]


def first_invalid(path: np.ndarray, valid: Callable[[np.ndarray], bool], step: float = CHECK_STEP) -> int | None:
    """Index into ``interpolate(path, step)`` of the first invalid configuration, or None."""
    for i, q in enumerate(interpolate(path, step)):
        if not valid(q):
            return i
    return None


def _coarse_first(k: int) -> list[int]:
    """``0 .. k-1`` coarse to fine (every 2^m-th first, then the ones between): a blocked edge is found early."""
    order, seen = [], set()
    stride = 1 << max(0, (k - 1).bit_length())
    while stride >= 1:
        for i in range(stride - 1, k, stride):
            if i not in seen:
                seen.add(i)
                order.append(i)
        stride //= 2
    for i in range(k):  # k not a power of two: the rest, in order
        if i not in seen:
            order.append(i)
    return order


def _edge_free(a, b, valid, step) -> bool:
    """Whether every configuration of the straight piece ``a``-``b`` (at most ``step`` apart) is valid.

    The same configurations are checked as in order from ``a``, coarse to fine,
    so a blocked piece is refused after a few checks, a free one after all.
    """
    qs = discretise(np.array([a, b]), step)[0][1:]
    return all(valid(qs[i]) for i in _coarse_first(len(qs)))


def shortcut(
    path: np.ndarray, valid, rng: np.random.Generator, tries: int = SHORTCUTS, step: float = PLAN_STEP
) -> np.ndarray:
    """Random shortcuts: replace the stretch between two waypoints by a straight piece when it is free.

    A pair found blocked is not tried again until the path changes (on a
    three-waypoint path the only pair used to be re-checked on every try).
    """
    path = [np.asarray(q, float) for q in path]
    blocked: set[tuple[int, int]] = set()
    for _ in range(tries):
        n = len(path)
        if n <= 2 or len(blocked) >= (n - 1) * (n - 2) // 2:  # every pair two or more apart is blocked
            break
        i, j = sorted(rng.choice(n, size=2, replace=False))
        if j - i < 2 or (i, j) in blocked:
            continue
        if _edge_free(path[i], path[j], valid, step):
            path = path[: i + 1] + path[j:]
            blocked = set()
        else:
            blocked.add((i, j))
    return np.array(path)


def plan_joint_path(
    valid: Callable[[np.ndarray], bool],
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    rng: np.random.Generator,
    time_limit: float | None = None,
    iterations: int = RRT_ITERATIONS,
) -> np.ndarray:
    """A collision-free joint path ``(m, n)`` from ``start`` to ``goal``.

    A straight piece is tried first; otherwise RRT-Connect (OMPL, seeded from
    ``rng``, at most ``iterations`` iterations: the answer depends on the seed
    only) and shortcuts. Raises :class:`MotionFailure` with the reason, or
    :class:`OutOfTime` when the wall-clock ``time_limit`` (s, the outer limit
    only) runs out first.
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    if not valid(start):
        raise MotionFailure("the start configuration is in collision")
    if not valid(goal):
        raise MotionFailure("the goal configuration is in collision")
    if _edge_free(start, goal, valid, CHECK_STEP):
        return np.array([start, goal])
    deadline = None if time_limit is None else time.perf_counter() + time_limit
    for _ in range(3):
        path = _rrt_connect(valid, start, goal, lower, upper, rng, iterations, deadline)
        path = shortcut(path, valid, rng)
        if first_invalid(path, valid) is None:
            return path
        # an edge check let a thin obstacle through: plan again (rare)
    raise MotionFailure("no collision-free path: every path found crosses an obstacle between checks")


def _rrt_connect(valid, start, goal, lower, upper, rng, iterations: int, deadline: float | None) -> np.ndarray:
    ob = require("ompl.base", extra="motion")
    og = require("ompl.geometric", extra="motion")
    ou = require("ompl.util", extra="motion")
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    # OMPL seeds each sampler from one generator: re-seeding it before each query makes the query reproducible
    ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
    n = len(start)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def check(s) -> bool:
        return bool(valid(np.fromiter((s[i] for i in range(n)), float, n)))

    ss.setStateValidityChecker(check)
    si = ss.getSpaceInformation()
    # the motion validator at the rules' resolution (L2 steps of MTOL.step: no joint moves more between checks)
    si.setStateValidityCheckingResolution(PLAN_STEP / max(space.getMaximumExtent(), 1e-9))
    a, b = space.allocState(), space.allocState()
    for i in range(n):
        a[i], b[i] = float(start[i]), float(goal[i])
    ss.setStartAndGoalStates(a, b)
    ss.setPlanner(og.RRTConnect(si))
    count = [0, False]

    def stop() -> bool:  # once per RRT-Connect iteration
        count[0] += 1
        if deadline is not None and count[0] % 16 == 0 and time.perf_counter() > deadline:
            count[1] = True
            return True
        return count[0] > iterations

    solved = ss.solve(ob.PlannerTerminationCondition(stop))
    out = None
    if solved and ss.haveExactSolutionPath():
        p = ss.getSolutionPath()
        out = np.array([[p.getState(k)[i] for i in range(n)] for k in range(p.getStateCount())])
        out[0], out[-1] = start, goal
    ss.clear()
    if out is None:
        if count[1]:
            raise OutOfTime("the time limit ran out while planning a path")
        raise MotionFailure(f"no collision-free path found in {iterations} iterations of RRT-Connect")
    return out


def straight_tool_path(ik, base: np.ndarray, q0: np.ndarray, T0: np.ndarray, T1: np.ndarray, step: float = 0.02):
    """Joint waypoints moving the tool on the straight line from ``T0`` to ``T1`` (same orientation).

    Starts at ``q0`` (the tool at ``T0``); each point is an IK solution seeded
    by the previous one, a step halved (twice at most) where TRAC-IK misses or
    the arm would jump (a wrist flip). Raises :class:`MotionFailure` when even
    that fails.
    """
    d = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
    k = max(1, int(np.ceil(d / step)))

    def at(t: float) -> np.ndarray:
        T = T0.copy()
        T[:3, 3] = T0[:3, 3] + (T1[:3, 3] - T0[:3, 3]) * t
        return T

    def reach(q_from, t0, t1, depth) -> list[np.ndarray]:
        q = ik.solve(at(t1), base, q_from)
        if q is not None and np.max(np.abs(q - q_from)) <= JUMP:
            return [q]
        if depth == 0:
            raise MotionFailure("no inverse kinematics along the straight approach")
        mid = (t0 + t1) / 2
        first = reach(q_from, t0, mid, depth - 1)
        return first + reach(first[-1], mid, t1, depth - 1)

    path = [np.asarray(q0, float)]
    for i in range(1, k + 1):
        path += reach(path[-1], (i - 1) / k, i / k, 2)
    return np.array(path)


def tool_offset(T: np.ndarray, dz: float) -> np.ndarray:
    """``T`` moved by ``dz`` along its own z axis."""
    return T @ tf.translation([0.0, 0.0, dz])


def world_offset(T: np.ndarray, dz: float) -> np.ndarray:
    """``T`` moved by ``dz`` along the world z axis."""
    out = T.copy()
    out[2, 3] += dz
    return out
