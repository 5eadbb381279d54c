"""What ``execute`` promises (issue 19): its solved trajectories pass the check and never fold the arm into
itself, the same seed writes the same file, timing failures are retried and recorded, failures are written
down (``simulate --trajectory``, ``plan --execute``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from motion_scenes import block, move_plan, table_scene

from cgplus.io import load_goal, load_plan, load_scene, load_trajectory, save_trajectory
from cgplus.motion import timing
from cgplus.rules.motion import check_trajectory
from cgplus.tolerances import discretise
from cgplus.trajectory import MotionStatus, Segment, SegmentKind, Trajectory

sys.path.insert(0, str(Path(__file__).parents[1] / "cli"))
from cli_support import run

PYBULLET_FULLER = 0.002
"""m: PyBullet's hulls of the Panda's links are about this much fuller than the URDF meshes' hulls."""


def _self_penetration(scene, traj) -> float:
    """Deepest penetration (m) of two non-adjacent links along ``traj``, as PyBullet reads the URDF."""
    import pybullet as p

    from cgplus.motion.world import _adjacent

    robot = scene.robot
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(robot.urdf_path, useFixedBase=True, flags=p.URDF_USE_SELF_COLLISION, physicsClientId=cid)
        joint, name = {}, {-1: robot.model.root}
        for j in range(p.getNumJoints(body, physicsClientId=cid)):
            info = p.getJointInfo(body, j, physicsClientId=cid)
            joint[info[1].decode()] = j
            name[j] = info[12].decode()
        adjacent = _adjacent(robot)
        arm = [joint[n] for n in robot.joint_names]
        fingers = [joint[j.name] for j in robot.model.finger_joints(robot.tool_link)]
        worst = 0.0
        for s in traj.segments:
            for f in fingers:
                p.resetJointState(body, f, (s.gripper or robot.max_width) / 2, physicsClientId=cid)
            for q in discretise(s.path)[0]:
                for j, v in zip(arm, q):
                    p.resetJointState(body, j, float(v), physicsClientId=cid)
                p.performCollisionDetection(physicsClientId=cid)
                for c in p.getContactPoints(body, body, physicsClientId=cid):
                    if c[3] != c[4] and (name[c[3]], name[c[4]]) not in adjacent:
                        worst = min(worst, c[8])
        return -worst
    finally:
        p.disconnect(cid)


@pytest.mark.slow
@pytest.mark.parametrize("example", ["tabletop-panda", "stacking-panda"])
def test_solved_trajectories_of_the_robot_examples_pass_and_do_not_self_collide(example):
    from cgplus.examples import get_example
    from cgplus.pipeline import plan_and_execute

    scene_doc, goal_doc = get_example(example)
    scene = load_scene(scene_doc)
    goal = load_goal(goal_doc, scene)
    plan, traj = plan_and_execute(scene, goal, seed=0, time_limit=120)
    assert traj is not None and traj.status is MotionStatus.SOLVED, traj and traj.reason
    assert check_trajectory(scene, plan, traj) == []
    assert _self_penetration(scene, traj) < 0.001 + PYBULLET_FULLER


def test_self_penetration_reading_sees_a_folded_arm():
    """The reading above can fail: the wrist folded into the forearm is seen."""
    from motion_scenes import HOME

    scene = load_scene(table_scene(block("a", (0.4, 0.0))))
    folded = HOME.copy()
    folded[5] = -0.0873
    traj = Trajectory(
        MotionStatus.SOLVED, scene.robot.joint_names, [Segment(0, SegmentKind.TRANSIT, np.array([HOME, folded]))]
    )
    assert _self_penetration(scene, traj) > 0.001 + PYBULLET_FULLER


@pytest.mark.slow
def test_execute_twice_writes_the_same_file(tmp_path, capsys):
    from cgplus.examples import get_example

    scene_doc, goal_doc = get_example("tabletop-panda")
    s, g, p = tmp_path / "scene.json", tmp_path / "goal.json", tmp_path / "plan.json"
    s.write_text(json.dumps(scene_doc))
    g.write_text(json.dumps(goal_doc))
    assert run(capsys, "plan", s, g, "-o", p, "--seed", "0").rc == 0
    files = []
    for k in range(2):
        t = tmp_path / f"traj{k}.json"
        r = run(capsys, "execute", s, p, "-o", t, "--seed", "3")
        assert r.rc == 0, r.out + r.err
        files.append(t.read_bytes())
    assert files[0] == files[1]
    assert run(capsys, "check", s, "--goal", g, "--plan", p, "--trajectory", tmp_path / "traj0.json").rc == 0


# -- timing ------------------------------------------------------------------------------


def test_a_toppra_failure_is_retried_relaxed_and_recorded(monkeypatch):
    real = timing._toppra
    calls = []

    def first_fails(path, s, vmax, amax, grid_n):
        calls.append(amax)
        return None if len(calls) == 1 else real(path, s, vmax, amax, grid_n)

    monkeypatch.setattr(timing, "_toppra", first_fails)
    path = np.array([[0.0] * 7, [0.5] * 7, [0.2] * 7])
    t, how = timing.time_path_with(path, np.ones(7))
    assert how == timing.RELAXED and calls[1] == pytest.approx(calls[0] / 2)
    assert len(t) == 3 and np.all(np.diff(t) > 0)


@pytest.mark.parametrize("n", [2, 3, 9])
def test_when_every_try_fails_constant_speed_has_one_time_per_waypoint(monkeypatch, n):
    monkeypatch.setattr(timing, "_toppra", lambda *a: None)
    path = np.linspace(np.zeros(7), np.full(7, 1.0), n)
    t, how = timing.time_path_with(path, np.ones(7))
    assert how == timing.CONSTANT and len(t) == n and t[0] == 0.0 and np.all(np.diff(t) > 0)


def test_the_timing_method_is_written_and_read_back(tmp_path, monkeypatch):
    monkeypatch.setattr(timing, "_toppra", lambda *a: None)
    scene = load_scene(table_scene(block("a", (0.4, 0.0))))
    home = scene.robot.home
    path = np.array([home, home + 0.1])
    t, how = timing.time_path_with(path, scene.robot.velocity_limits)
    traj = Trajectory(
        MotionStatus.SOLVED, scene.robot.joint_names, [Segment(0, SegmentKind.TRANSIT, path, time=t, timing=how)]
    )
    save_trajectory(traj, tmp_path / "t.json")
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["segments"][0]["timing"] == "constant-speed" and len(doc["segments"][0]["time"]) == 2
    back = load_trajectory(tmp_path / "t.json", scene)
    assert back.segments[0].timing == "constant-speed" and len(back.segments[0].time) == 2


# -- honest files ------------------------------------------------------------------------


def test_simulate_a_failed_trajectory_exits_1_naming_what_the_arm_did_not_do(tmp_path, capsys):
    scene_doc = table_scene(block("a", (0.4, -0.15)))
    s, p, t = tmp_path / "scene.json", tmp_path / "plan.json", tmp_path / "traj.json"
    s.write_text(json.dumps(scene_doc))
    p.write_text(json.dumps(move_plan("a", (0.3, 0.25))))
    scene = load_scene(s)
    t.write_text(
        json.dumps(
            {
                "format": "cgplus-trajectory/1",
                "status": "unreachable",
                "reason": "action 0 (pick a from table): no inverse kinematics",
                "joints": list(scene.robot.joint_names),
                "segments": [],
            }
        )
    )
    r = run(capsys, "simulate", s, p, "--trajectory", t)
    assert r.rc == 1, r.out
    assert "is unreachable: action 0 (pick a from table): no inverse kinematics" in r.out
    assert "does not carry out 2 action(s) of the plan: 0 (pick a from table), 1 (place a on table" in r.out
    assert "nothing slid" not in r.out


def test_a_failed_plan_execute_is_written_in_the_plan_file(tmp_path, capsys):
    robot = table_scene()["robot"]
    robot["gripper"]["max_width"] = 0.03  # the 4 cm blocks do not fit the gripper
    scene_doc = table_scene(block("a", (0.4, -0.15)), block("b", (0.4, 0.15)), robot=robot)
    goal = {"format": "cgplus-goal/1", "relations": [{"object": "a", "on": "b"}]}
    s, g = tmp_path / "scene.json", tmp_path / "goal.json"
    s.write_text(json.dumps(scene_doc))
    g.write_text(json.dumps(goal))
    p, t = tmp_path / "plan.json", tmp_path / "traj.json"
    r = run(capsys, "plan", s, g, "-o", p, "--execute", t)
    assert r.rc == 1, r.out + r.err
    doc = json.loads(p.read_text())
    assert doc["status"] == "solved"  # the plan itself is sound
    ex = doc["execution"]
    assert ex["status"] == "unreachable" and "no grasp fits the gripper" in ex["reason"]
    assert ex["trajectory"] == str(t)
    again = load_plan(p, load_scene(s))  # the field reads back
    assert again.execution["status"] == "unreachable"


def test_check_of_a_failed_trajectory_says_so_and_exits_1(tmp_path, capsys):
    s, p, t = tmp_path / "scene.json", tmp_path / "plan.json", tmp_path / "traj.json"
    g = tmp_path / "goal.json"
    s.write_text(json.dumps(table_scene(block("a", (0.4, -0.15)))))
    p.write_text(json.dumps(move_plan("a", (0.3, 0.25))))
    g.write_text(json.dumps({"format": "cgplus-goal/1", "relations": []}))
    scene = load_scene(s)
    t.write_text(
        json.dumps(
            {
                "format": "cgplus-trajectory/1",
                "status": "unreachable",
                "reason": "action 0 (pick a from table): no grasp fits the gripper",
                "joints": list(scene.robot.joint_names),
                "segments": [],
            }
        )
    )
    r = run(capsys, "check", s, "--goal", g, "--plan", p, "--trajectory", t)
    assert r.rc == 1, r.out
    assert "unreachable at action 0: action 0 (pick a from table): no grasp fits the gripper" in r.out
    assert ": valid" not in r.out


def test_execute_reports_a_trajectory_that_fails_its_check_as_not_solved(monkeypatch):
    from cgplus.constraints import Cause
    from cgplus.motion.executor import execute
    from cgplus.rules import motion as rules_motion
    from cgplus.rules.motion import TrajectoryViolation

    scene = load_scene(table_scene(block("a", (0.4, -0.15))))
    plan = load_plan(move_plan("a", (0.3, 0.2)), scene)
    seen = []

    def broken(scene, plan, traj, robot=None):
        seen.append(len(traj.segments))
        return [TrajectoryViolation(2, 1, "M3", ("panda_link5", "panda_hand"), "penetrate by 5.0 mm (limit 1 mm)")]

    monkeypatch.setattr(rules_motion, "check_trajectory", broken)
    traj = execute(scene, plan, seed=0, time_limit=60)
    assert seen and seen[0] == len(traj.segments) > 0  # the check saw the whole trajectory
    assert traj.status is MotionStatus.UNREACHABLE
    assert "fails its own check: segment 2, action 1: M3: panda_link5, panda_hand" in traj.reason
    assert traj.causes[-1].cause is Cause.CHECK and traj.causes[-1].action == 1


@pytest.mark.slow
def test_simulate_a_transfer_that_names_its_pick(tmp_path, capsys):
    """Another planner's convention (the transfer names the pick): the object is still let go at its place."""
    s, p, t = tmp_path / "scene.json", tmp_path / "plan.json", tmp_path / "traj.json"
    s.write_text(json.dumps(table_scene(block("a", (0.4, -0.15)), block("b", (0.45, 0.12)))))
    p.write_text(json.dumps(move_plan("a", (0.3, 0.25))))
    assert run(capsys, "execute", s, p, "-o", t).rc == 0
    doc = json.loads(t.read_text())
    for seg in doc["segments"]:
        if seg["kind"] == "transfer":
            seg["action"] = 0
    t.write_text(json.dumps(doc))
    r = run(capsys, "simulate", s, p, "--trajectory", t)
    assert r.rc == 0, r.out
    assert "nothing slid, toppled or fell" in r.out


def test_a_robot_whose_collision_mesh_is_missing_is_bad_input(tmp_path, capsys):
    import shutil

    import pybullet_data

    shutil.copytree(Path(pybullet_data.getDataPath()) / "franka_panda", tmp_path / "franka_panda")
    (tmp_path / "franka_panda" / "meshes" / "collision" / "link5.obj").unlink()
    s, p, g, t = (tmp_path / n for n in ("scene.json", "plan.json", "goal.json", "traj.json"))
    s.write_text(json.dumps(table_scene(block("a", (0.4, -0.15)))))  # the URDF is found next to the scene
    p.write_text(json.dumps(move_plan("a", (0.3, 0.2))))
    g.write_text(json.dumps({"format": "cgplus-goal/1", "relations": []}))
    scene = load_scene(s)
    assert scene.robot.urdf_path.startswith(str(tmp_path))
    home = [float(v) for v in scene.robot.home]
    t.write_text(
        json.dumps(
            {
                "format": "cgplus-trajectory/1",
                "status": "solved",
                "joints": list(scene.robot.joint_names),
                "segments": [{"action": 0, "kind": "transit", "path": [home]}],
            }
        )
    )
    for argv in (
        ("check", s, "--goal", g, "--plan", p, "--trajectory", t),
        ("execute", s, p, "-o", tmp_path / "o.json"),
    ):
        r = run(capsys, *argv)
        assert r.rc == 2, r.out + r.err
        assert r.err.strip().startswith(f"{s}: $.robot.urdf:") and len(r.err.strip().splitlines()) == 1, r.err
