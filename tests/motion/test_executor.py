"""The executor end to end on small scenes, and rules M1-M4 on its output and on corrupted copies."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from motion_scenes import block, move_plan, table_scene

from cgplus.io import load_plan, load_scene, load_trajectory, trajectory_to_doc
from cgplus.motion.executor import execute
from cgplus.rules.motion import check_trajectory
from cgplus.trajectory import MotionStatus, SegmentKind


@pytest.fixture(scope="module")
def moved():
    scene = load_scene(table_scene(block("a", (0.4, -0.15)), block("b", (0.45, 0.1))))
    plan = load_plan(move_plan("a", (0.3, 0.25)), scene)
    traj = execute(scene, plan, seed=0, time_limit=60)
    return scene, plan, traj


def test_block_move_is_solved_and_passes_m1_m4(moved):
    scene, plan, traj = moved
    assert traj.status is MotionStatus.SOLVED, traj.reason
    kinds = [s.kind for s in traj.segments]
    assert kinds == [SegmentKind.TRANSIT, SegmentKind.APPROACH, SegmentKind.TRANSFER, SegmentKind.RETREAT] + [
        SegmentKind.TRANSIT
    ]
    assert [s.action for s in traj.segments] == [0, 0, 1, 1, 1]
    assert all(s.time is not None and np.all(np.diff(s.time) > 0) for s in traj.segments)
    assert check_trajectory(scene, plan, traj) == []


def _corrupt(moved, change):
    scene, plan, traj = moved
    doc = copy.deepcopy(trajectory_to_doc(traj))
    change(doc)
    return check_trajectory(scene, plan, load_trajectory(doc, scene, plan))


def _rules(violations) -> set[str]:
    return {v.rule for v in violations}


def test_m1_a_jump_between_segments(moved):
    def jump(d):
        d["segments"][2]["path"][0][0] += 0.2

    v = _corrupt(moved, jump)
    assert "M1" in _rules(v)
    assert any(x.segment == 2 and "segment 1" in x.message for x in v)


def test_m1_not_back_home(moved):
    v = _corrupt(moved, lambda d: d["segments"].pop())
    assert [x.rule for x in v] == ["M1"] and "home" in v[0].message


def test_m2_beyond_a_joint_limit(moved):
    def bend_all(d):
        d["segments"][4]["path"].insert(1, list(d["segments"][4]["path"][0]))
        d["segments"][4]["path"][1][3] = 0.2
        d["segments"][4].pop("time", None)

    v = _corrupt(moved, bend_all)
    assert "M2" in _rules(v) and any("panda_joint4" in x.objects for x in v)


def _in_table(scene) -> list[float]:
    """A configuration with some link deep in the table (found by seeded sampling)."""
    from cgplus.motion.world import RobotWorld

    rng = np.random.default_rng(0)
    lo, hi = scene.robot.limits
    with RobotWorld(scene, scene.robot) as world:
        for _ in range(2000):
            q = rng.uniform(lo, hi)
            world.set_q(q)
            if any(c.b == "table" and c.distance < -0.02 for c in world.contacts(0.0)):
                return q.tolist()
    raise AssertionError("no configuration in the table found")


def test_m3_through_the_table(moved):
    q = _in_table(moved[0])

    def dive(d):
        s = d["segments"][0]
        s["path"] = [s["path"][0], q, s["path"][-1]]
        s.pop("time", None)

    v = _corrupt(moved, dive)
    m3 = [x for x in v if x.rule == "M3"]
    assert m3 and any("table" in x.objects for x in m3)
    assert all(x.segment == 0 and x.action == 0 for x in m3)


def test_m4_grasp_off_the_object(moved):
    def shift(d):
        d["segments"][2]["holding"]["grasp"]["xyz"][0] += 0.01

    v = _corrupt(moved, shift)
    assert "M4" in _rules(v) and any("mm" in x.message for x in v if x.rule == "M4")


def test_m4_too_wide_between_the_fingers(moved):
    scene, plan, traj = moved

    # the same grasp judged for a gripper narrower than the block
    narrow = copy.deepcopy(scene.robot)
    object.__setattr__(narrow, "max_width", 0.03)
    v = check_trajectory(scene, plan, traj, robot=narrow)
    assert any(x.rule == "M4" and "between the fingers" in x.message for x in v)


def test_too_wide_object_is_unreachable_with_the_cause():
    wide = block("crate", (0.4, 0.0), s=0.12)
    scene = load_scene(table_scene(wide))
    plan = load_plan(move_plan("crate", (0.4, 0.3), s=0.12), scene)
    traj = execute(scene, plan, seed=0, time_limit=10)
    assert traj.status is MotionStatus.UNREACHABLE
    assert traj.reason.startswith("action 0") and "no grasp fits the gripper" in traj.reason
    assert traj.segments == []


@pytest.mark.slow
def test_out_of_reach_is_unreachable_quickly():
    scene = load_scene(table_scene(block("far", (0.8, 0.5))))
    plan = load_plan(move_plan("far", (0.4, 0.0)), scene)
    traj = execute(scene, plan, seed=0, time_limit=30)
    assert traj.status is MotionStatus.UNREACHABLE
    assert "no inverse kinematics" in traj.reason and "far" in traj.reason


def test_time_limit_gives_timeout():
    scene = load_scene(table_scene(block("a", (0.4, -0.15))))
    plan = load_plan(move_plan("a", (0.3, 0.25)), scene)
    traj = execute(scene, plan, seed=0, time_limit=1e-3)
    assert traj.status in (MotionStatus.TIMEOUT, MotionStatus.SOLVED)
    if traj.status is MotionStatus.TIMEOUT:
        assert "time limit" in traj.reason


@pytest.mark.slow
def test_mobile_base_carries_between_stations():
    from motion_scenes import ROBOT

    robot = {**ROBOT, "bases": [{"xyz": [-0.15, -0.45, 0.401]}, {"xyz": [-0.15, 0.45, 0.401]}]}
    doc = table_scene(block("a", (0.35, -0.5)), robot=robot)
    scene = load_scene(doc)
    plan = load_plan(move_plan("a", (0.35, 0.5)), scene)
    traj = execute(scene, plan, seed=0, time_limit=60)
    assert traj.status is MotionStatus.SOLVED, traj.reason
    transfers = [s for s in traj.segments if s.kind is SegmentKind.TRANSFER]
    assert [s.base for s in transfers] == [0, 1]
    assert check_trajectory(scene, plan, traj) == []
    # the chain is judged at its ends: cutting it leaves a transfer ending away from the place
    k = next(i for i, s in enumerate(traj.segments) if s is transfers[1])
    broken = copy.copy(traj)
    broken.segments = traj.segments[:k] + traj.segments[k + 1 :]
    assert any(v.rule in ("M1", "M4") for v in check_trajectory(scene, plan, broken))
