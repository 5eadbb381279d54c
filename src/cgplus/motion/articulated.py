"""``open`` and ``close`` with the arm: take the handle, follow it along the joint's motion.

The tool faces the door or drawer front at the handle, the handle between
the fingers just short of the fingertips; the ``open`` / ``close`` segment
moves the tool with the part (the handle's frame displaced by the joint) in
steps of :data:`SWEEP_STEP`, each an IK solution seeded by the previous one.
"""

from __future__ import annotations

import numpy as np

from ..geometry import transforms as tf
from ..graph.articulation import Joint, JointType, handle_world, joint_transform, joint_value
from ..problem import Action, apply_action
from ..tolerances import discretise
from ..trajectory import Segment, SegmentKind
from .failures import ActionFailure, MotionFailure
from .grasps import _frame
from .planning import JUMP, tool_offset

SWEEP_STEP = 0.01
"""m of handle travel between two waypoints of an open / close."""
HANDLE_INSET = 0.01
"""m: the handle sits this far short of the fingertips."""
GRIP = 0.01
"""m: finger opening while holding a handle."""


def part_motion(g, obj: str, q0: float, q1: float) -> np.ndarray:
    """World displacement ``(4, 4)`` of the moving part of ``obj`` from joint value ``q0`` to ``q1``."""
    from ..graph.articulation import closed_pose

    j = g.nodes[obj].joint
    T = closed_pose(g, obj)
    return T @ joint_transform(j, q1) @ tf.inverse(T @ joint_transform(j, q0))


def _push_direction(g, obj: str, j: Joint, q: float) -> np.ndarray:
    """World direction ``(3,)`` in which the handle moves when the joint opens, at joint value ``q``."""
    h0 = handle_world(g, obj, q)
    dq = 1e-3 * np.sign(j.opened)
    d = handle_world(g, obj, q + dq) - h0
    return d / np.linalg.norm(d)


def handle_grasps(g, obj: str, depth: float) -> list[np.ndarray]:
    """Tool poses ``(4, 4)`` taking the handle of ``obj`` at its current value, best first.

    The tool's z axis points into the front (against the opening motion), the
    fingers close across the part's motion; the handle lies on the tool's z
    axis :data:`HANDLE_INSET` short of the fingertips.
    """
    j = g.nodes[obj].joint
    q = joint_value(g, obj)
    h = handle_world(g, obj, q)
    out_dir = _push_direction(g, obj, j, q)
    approach = -out_dir
    axis_w = g.pose[obj][:3, :3] @ np.asarray(j.axis, float)
    if j.type is JointType.REVOLUTE:
        finger = np.cross(axis_w, approach)
    else:
        finger = np.cross([0.0, 0.0, 1.0], approach)
        if np.linalg.norm(finger) < 1e-6:
            finger = np.array([1.0, 0.0, 0.0])
    out = []
    for sign in (1.0, -1.0):
        origin = h - approach * (depth - HANDLE_INSET)
        out.append(_frame(approach, sign * finger, origin))
    return out


SWEEP_STARTS = 8
"""Random IK restarts for an arm configuration at the handle from which the whole sweep is feasible."""


def _sweep(ex, a: Action, base_T, q_grasp, q0: float, q1: float, valid) -> np.ndarray:
    """Joint path moving the tool with the part from joint value ``q0`` to ``q1``, starting at ``q_grasp``."""
    g, world, o = ex.g, ex.world, a.object
    world.set_gripper(GRIP)
    T_tool0 = world.tool_pose(q_grasp)
    travel = np.linalg.norm(handle_world(g, o, q1) - handle_world(g, o, q0))
    n = max(2, int(np.ceil(travel / SWEEP_STEP)))
    path = [q_grasp]
    q_prev = q0
    try:
        for s in range(1, n + 1):
            q = q0 + (q1 - q0) * s / n
            T = part_motion(g, o, q0, q) @ T_tool0
            sol = ex.ik.solve(T, base_T, path[-1])
            if sol is None or np.max(np.abs(sol - path[-1])) > JUMP:
                raise MotionFailure(f"no inverse kinematics along the {a.type} of {o}")
            # between two waypoints at the rules' resolution, the part moving along with the arm
            qs, where = discretise(np.array([path[-1], sol]))
            for x, f in zip(qs[1:], where[1:]):
                world.set_door(g, o, q_prev + (q - q_prev) * f)
                if not valid(x):
                    raise MotionFailure(f"no collision-free path along the {a.type} of {o}")
            path.append(sol)
            q_prev = q
    finally:
        world.set_door(g, o, q0)
        world.set_gripper(ex.robot.max_width)
    return np.array(path)


def open_close(ex, i: int, a: Action) -> None:
    """Segments for ``open`` / ``close`` action ``i`` of the executor ``ex``: transit, approach, the sweep, retreat."""
    g, world, robot = ex.g, ex.world, ex.robot
    node = g.nodes.get(a.object)
    if node is None or node.joint is None:
        # a symbolic door (a status without a joint): nothing for the arm to do
        apply_action(g, a)
        world.sync(g)
        return
    j = node.joint
    if j.handle is None:
        raise ActionFailure(f"{a.object} has no handle to take (joint.handle)")
    q0 = joint_value(g, a.object)
    q1 = j.opened if a.type == "open" else 0.0
    errors = []
    for k in ex._stations([handle_world(g, a.object, q0)]):
        base_T = robot.bases[k]
        world.set_base(k)
        for T_grasp in handle_grasps(g, a.object, robot.depth):
            try:
                _try(ex, i, a, k, base_T, T_grasp, q0, q1)
                return
            except MotionFailure as exc:
                errors.append(exc.reason)
                world.sync(ex.g)
    why = next((e for e in errors if "path" in e), errors[0] if errors else "no inverse kinematics")
    raise ActionFailure(f"{why} at the handle of {a.object}")


def _try(ex, i, a, k, base_T, T_grasp, q0, q1) -> None:
    g, world, p, robot = ex.g, ex.world, ex.params, ex.robot
    o = a.object
    touch = frozenset({o})
    world.release()
    world.sync(g)
    world.set_gripper(robot.max_width)
    T_pre = tool_offset(T_grasp, -p.pregrasp)
    # the sweep needs an arm configuration that stays clear of its limits: try a few
    valid = ex._valid_fn(touch=touch)
    failure = MotionFailure("no inverse kinematics at the handle")
    for seed in [ex.q, robot.home, *(ex.ik.random_seed(ex.rng) for _ in range(SWEEP_STARTS))]:
        q_grasp = ex._ik(T_grasp, base_T, [seed], valid)
        if q_grasp is None:
            continue
        try:
            sweep = _sweep(ex, a, base_T, q_grasp, q0, q1, valid)
            # planned backwards from the handle, so that the approach ends where the sweep starts
            approach = ex._straight(base_T, q_grasp, T_grasp, T_pre, valid)[::-1].copy()
            break
        except MotionFailure as exc:
            failure = exc
            world.sync(g)
    else:
        raise failure
    new = []
    q_start = ex.q
    if k != ex.base:
        if not np.allclose(ex.q, robot.home):
            world.set_base(ex.base)
            path = ex._plan(ex._valid_fn(), ex.q, robot.home)
            new.append(Segment(i, SegmentKind.TRANSIT, path, ex.base, None, robot.max_width))
            world.set_base(k)
        q_start = np.asarray(robot.home, float)
    transit = ex._plan(ex._valid_fn(), q_start, approach[0])
    new.append(Segment(i, SegmentKind.TRANSIT, transit, k, None, robot.max_width))
    new.append(Segment(i, SegmentKind.APPROACH, approach, k, None, robot.max_width))
    kind = SegmentKind.OPEN if a.type == "open" else SegmentKind.CLOSE
    new.append(Segment(i, kind, sweep, k, None, GRIP))
    after = g.copy()
    apply_action(after, a)
    world.sync(after)
    world.set_gripper(robot.max_width)
    T_end = world.tool_pose(sweep[-1])
    retreat = ex._straight(base_T, sweep[-1], T_end, tool_offset(T_end, -p.pregrasp), ex._valid_fn(touch=touch))
    new.append(Segment(i, SegmentKind.RETREAT, retreat, k, None, robot.max_width))
    ex.segments.extend(new)
    ex.q = retreat[-1]
    ex.base = k
    ex.g = after
