"""The scene's robot section and the trajectory format: reading, writing, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from motion_scenes import HOME, block, table_scene

from cgplus.errors import InputError
from cgplus.io import load_scene, load_trajectory, save_scene, save_trajectory, trajectory_to_doc
from cgplus.trajectory import Holding, MotionStatus, Segment, SegmentKind, Trajectory


def test_robot_loads_from_pybullet_data():
    g = load_scene(table_scene(block("a", (0.4, 0.0))))
    r = g.robot
    assert r.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert set(r.finger_links) == {"panda_leftfinger", "panda_rightfinger"}
    assert np.allclose(r.home, HOME)
    lo, hi = r.limits
    assert np.all(lo < hi) and lo[3] == pytest.approx(-3.0718, abs=0.1)
    assert g.copy().robot is r


def test_robot_round_trip(tmp_path):
    g = load_scene(table_scene(block("a", (0.4, 0.0))))
    save_scene(g, tmp_path / "s.json")
    doc = json.loads((tmp_path / "s.json").read_text())
    assert doc["robot"]["urdf"] == "franka_panda/panda.urdf"
    h = load_scene(tmp_path / "s.json")
    assert np.allclose(h.robot.bases[0], g.robot.bases[0]) and h.robot.tool_link == "panda_hand"


def _kuka_scene(tmp_path, gripper: dict) -> Path:
    import pybullet_data

    src = f"{pybullet_data.getDataPath()}/kuka_iiwa/model.urdf"
    (tmp_path / "arm.urdf").write_text(Path(src).read_text())
    doc = table_scene(
        block("a", (0.4, 0.0)),
        robot={
            "urdf": "arm.urdf",
            "bases": [{"xyz": [0, 0, 0.401]}],
            "tool_link": "lbr_iiwa_link_7",
            "gripper": gripper,
            "home": [0, 0, 0, -1.5, 0, 1.0, 0],
        },
    )
    (tmp_path / "s.json").write_text(json.dumps(doc))
    return tmp_path / "s.json"


def test_robot_urdf_next_to_the_scene(tmp_path):
    import pybullet_data

    src = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    (tmp_path / "franka_panda").mkdir()
    (tmp_path / "franka_panda" / "mine.urdf").write_text(src.read_text())
    doc = table_scene(block("a", (0.4, 0.0)))
    doc["robot"]["urdf"] = "franka_panda/mine.urdf"
    (tmp_path / "s.json").write_text(json.dumps(doc))
    g = load_scene(tmp_path / "s.json")
    assert g.robot.urdf_path == str((tmp_path / "franka_panda" / "mine.urdf").resolve())
    assert set(g.robot.finger_links) == {"panda_leftfinger", "panda_rightfinger"}


def test_an_arm_without_fingers_is_bad_input(tmp_path):
    """A gripper section copied onto an arm whose URDF has nothing that closes is refused, naming the field."""
    path = _kuka_scene(tmp_path, {"max_width": 0.08, "depth": 0.1})
    with pytest.raises(InputError) as exc:
        load_scene(path)
    assert exc.value.path == "$.robot.gripper"
    assert "finger" in str(exc.value)


@pytest.mark.parametrize(
    "joints, path, words",
    [
        (["lbr_iiwa_joint_9"], "$.robot.gripper.joints[0]", "no joint"),
        (["lbr_iiwa_joint_3"], "$.robot.gripper.joints[0]", "arm joint"),
    ],
)
def test_named_finger_joints_are_checked(tmp_path, joints, path, words):
    path_ = _kuka_scene(tmp_path, {"max_width": 0.08, "depth": 0.1, "joints": joints})
    with pytest.raises(InputError) as exc:
        load_scene(path_)
    assert exc.value.path == path
    assert words in str(exc.value)


def test_named_finger_joints_and_clearance_round_trip(tmp_path):
    doc = table_scene(block("a", (0.4, 0.0)))
    doc["robot"]["gripper"].update(joints=["panda_finger_joint1", "panda_finger_joint2"], clearance=0.004)
    g = load_scene(doc)
    assert g.robot.finger_joints == ("panda_finger_joint1", "panda_finger_joint2")
    assert g.robot.clearance == 0.004
    save_scene(g, tmp_path / "s.json")
    again = load_scene(tmp_path / "s.json")
    assert again.robot.finger_joints == g.robot.finger_joints and again.robot.clearance == 0.004


@pytest.mark.parametrize(
    "change, path",
    [
        (lambda r: r.update(urdf="nowhere/robot.urdf"), "$.robot.urdf"),
        (lambda r: r.update(tool_link="panda_claw"), "$.robot.tool_link"),
        (lambda r: r.update(home=[0.0] * 6), "$.robot.home"),
        (lambda r: r["home"].__setitem__(3, 1.0), "$.robot.home[3]"),
        (lambda r: r.update(bases=[]), "$.robot.bases"),
        (lambda r: r["gripper"].update(max_width=-0.1), "$.robot.gripper.max_width"),
        (lambda r: r.pop("gripper"), "$.robot.gripper"),
        (lambda r: r.update(speed=1), "$.robot.speed"),
    ],
)
def test_robot_bad_input_names_the_field(change, path):
    doc = table_scene(block("a", (0.4, 0.0)))
    change(doc["robot"])
    with pytest.raises(InputError) as err:
        load_scene(doc)
    assert err.value.path == path
    assert "\n" not in str(err.value)


def _trajectory() -> Trajectory:
    q1 = HOME + 0.1
    grasp = np.eye(4)
    grasp[2, 3] = 0.1
    return Trajectory(
        MotionStatus.SOLVED,
        tuple(f"panda_joint{i}" for i in range(1, 8)),
        [
            Segment(0, SegmentKind.TRANSIT, np.array([HOME, q1]), 0, None, 0.05, np.array([0.0, 0.5])),
            Segment(1, SegmentKind.TRANSFER, np.array([q1, HOME]), 0, Holding("a", grasp), 0.04, None),
        ],
        timings={"total": 1.0},
    )


def test_trajectory_round_trip(tmp_path):
    g = load_scene(table_scene(block("a", (0.4, 0.0))))
    t = _trajectory()
    save_trajectory(t, tmp_path / "t.json")
    back = load_trajectory(tmp_path / "t.json", g)
    assert back.status is MotionStatus.SOLVED and len(back.segments) == 2
    assert np.allclose(back.segments[0].path, t.segments[0].path)
    assert np.allclose(back.segments[1].holding.grasp, t.segments[1].holding.grasp)
    assert back.segments[0].time is not None and back.segments[1].time is None


@pytest.mark.parametrize(
    "change, path",
    [
        (lambda d: d["segments"][0]["path"][1].pop(), "$.segments[0].path[1]"),
        (lambda d: d["segments"][0].update(time=[0.5, 0.1]), "$.segments[0].time"),
        (lambda d: d["segments"][0].update(time=[0.0]), "$.segments[0].time"),
        (lambda d: d["segments"][0].update(kind="teleport"), "$.segments[0].kind"),
        (lambda d: d["segments"][1].update(base=3), "$.segments[1].base"),
        (lambda d: d["segments"][1]["holding"].update(object="ghost"), "$.segments[1].holding.object"),
        (lambda d: d.update(joints=["j1"]), "$.joints"),
        (lambda d: d.update(status="done"), "$.status"),
    ],
)
def test_trajectory_bad_input_names_the_field(change, path):
    g = load_scene(table_scene(block("a", (0.4, 0.0))))
    doc = trajectory_to_doc(_trajectory())
    change(doc)
    with pytest.raises(InputError) as err:
        load_trajectory(doc, g)
    assert err.value.path == path
