"""Grasps, inverse kinematics, joint-space planning and timing on their own."""

from __future__ import annotations

import numpy as np
import pytest
from motion_scenes import HOME, block, table_scene

from cgplus.geometry import transforms as tf
from cgplus.io import load_scene
from cgplus.motion.grasps import candidate_grasps, rank, symmetries
from cgplus.motion.planning import MotionFailure, first_invalid, interpolate, plan_joint_path
from cgplus.motion.timing import time_path


def _node(size):
    doc = table_scene({**block("a", (0.4, 0.0)), "geometry": [{"type": "box", "size": list(size)}], "surfaces": "auto"})
    return load_scene(doc).nodes["a"]


def test_grasps_fit_the_gripper_and_hold_the_object_between_the_fingers():
    node = _node((0.04, 0.06, 0.1))
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    assert gs
    lo, hi = node.local_aabb()
    for g in gs:
        assert g.width <= 0.08
        # the fingertips' point (0, 0, depth) of the tool frame lies inside the object's box
        tool = np.linalg.inv(g.pose)  # the tool's pose in the object frame
        tip = (tool @ [0.0, 0.0, 0.11 - 0.012, 1.0])[:3]
        assert np.all(tip > lo - 1e-9) and np.all(tip < hi + 1e-9), tip
        # and the tool origin outside it
        origin = tool[:3, 3]
        assert np.any(origin < lo) or np.any(origin > hi)
    top = rank(gs, np.eye(4))[0]
    assert np.allclose(top.approach, [0, 0, -1])
    assert all((g.approach @ [0, 0, 1]) <= 0.3 for g in rank(gs, np.eye(4)))


def test_too_wide_object_has_no_grasp():
    assert candidate_grasps(_node((0.12, 0.12, 0.12)), max_width=0.08, depth=0.11) == []


def test_symmetries_of_a_square_block():
    node = _node((0.04, 0.04, 0.04))
    assert len(symmetries(node)) == 3
    assert len(symmetries(_node((0.04, 0.06, 0.04)))) == 1


def test_ik_reaches_the_target_within_a_tenth_of_a_millimetre():
    from cgplus.motion.ik import InverseKinematics

    g = load_scene(table_scene(block("a", (0.4, 0.0))))
    ik = InverseKinematics(g.robot)
    base = g.robot.bases[0]
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(20):
        q = ik.random_seed(rng)
        T = ik.fk(q, base)
        # TRAC-IK stops on a wall-clock budget: on a loaded machine a few restarts stand in for its time
        seeds = [HOME, *(ik.random_seed(rng) for _ in range(4))]
        sol = next((x for x in (ik.solve(T, base, s) for s in seeds) if x is not None), None)
        if sol is None:
            continue
        hits += 1
        dp, da = tf.pose_distance(ik.fk(sol, base), T)
        assert dp < 1e-4 and da < 1e-3
        assert np.all(sol >= ik.lower - 1e-9) and np.all(sol <= ik.upper + 1e-9)
    assert hits >= 15


def test_interpolation_is_fine_enough():
    path = np.array([[0.0, 0.0], [0.5, -0.2], [0.5, 0.3]])
    q = interpolate(path, 0.01)
    assert np.max(np.abs(np.diff(q, axis=0))) <= 0.01 + 1e-12
    assert np.allclose(q[0], path[0]) and np.allclose(q[-1], path[-1])


def _wall(q):
    # a wall across x = 0 with a gap above y = 0.8
    return not (abs(q[0]) < 0.1 and q[1] < 0.8)


def test_rrt_connect_goes_around_a_wall():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    path = plan_joint_path(_wall, np.array([-0.5, 0.0]), np.array([0.5, 0.0]), lo, hi, rng=np.random.default_rng(1))
    assert first_invalid(path, _wall) is None
    assert np.allclose(path[0], [-0.5, 0.0]) and np.allclose(path[-1], [0.5, 0.0])
    assert path[:, 1].max() > 0.8


def test_invalid_goal_is_refused_at_once():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    with pytest.raises(MotionFailure, match="goal"):
        plan_joint_path(_wall, np.array([-0.5, 0.0]), np.array([0.0, 0.0]), lo, hi, rng=np.random.default_rng(0))


def test_times_respect_the_speed_limits():
    path = np.array([[0.0, 0.0], [0.5, 0.2], [1.0, 0.2], [1.2, 0.6]])
    vmax = np.array([1.0, 2.0])
    t = time_path(path, vmax)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    speed = np.abs(np.diff(path, axis=0)) / np.diff(t)[:, None]
    assert np.all(speed <= vmax + 1e-6)
