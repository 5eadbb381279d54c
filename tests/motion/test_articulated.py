"""``open`` / ``close`` with the arm on a hinged door and a drawer, and rule M5."""

from __future__ import annotations

import copy

import pytest

from cgplus.examples.articulated import door_scene, drawer_scene
from cgplus.examples.robot_scenes import panda
from cgplus.io import load_plan, load_scene, load_trajectory, trajectory_to_doc
from cgplus.motion.executor import execute
from cgplus.rules.motion import check_trajectory
from cgplus.trajectory import MotionStatus, SegmentKind


def _open_close(obj: str) -> dict:
    return {
        "format": "cgplus-plan/1",
        "status": "solved",
        "actions": [{"type": "open", "object": obj}, {"type": "close", "object": obj}],
    }


@pytest.fixture(scope="module")
def door():
    doc = door_scene(box_xy=None)
    doc["objects"][1]["joint"]["opened"] = -1.1
    doc["robot"] = panda([(0.7, 0.3, 0.4, 3.14159)])
    scene = load_scene(doc)
    plan = load_plan(_open_close("cabinet"), scene)
    return scene, plan, execute(scene, plan, seed=0, time_limit=60)


@pytest.mark.slow
def test_door_opens_and_closes_with_the_hand_on_the_handle(door):
    scene, plan, traj = door
    assert traj.status is MotionStatus.SOLVED, traj.reason
    kinds = [s.kind for s in traj.segments]
    assert SegmentKind.OPEN in kinds and SegmentKind.CLOSE in kinds
    assert check_trajectory(scene, plan, traj) == []


@pytest.mark.slow
def test_m5_a_sweep_cut_short(door):
    scene, plan, traj = door
    doc = copy.deepcopy(trajectory_to_doc(traj))
    k = next(i for i, s in enumerate(doc["segments"]) if s["kind"] == "open")
    seg = doc["segments"][k]
    seg["path"] = seg["path"][: len(seg["path"]) // 2]
    seg.pop("time")
    v = check_trajectory(scene, plan, load_trajectory(doc, scene, plan))
    m5 = [x for x in v if x.rule == "M5"]
    assert m5 and m5[0].segment == k and "opened configuration" in m5[0].message


@pytest.mark.slow
def test_m5_hand_away_from_the_handle(door):
    scene, plan, traj = door
    doc = copy.deepcopy(trajectory_to_doc(traj))
    k = next(i for i, s in enumerate(doc["segments"]) if s["kind"] == "close")
    for q in doc["segments"][k]["path"]:
        q[0] += 0.3
    v = check_trajectory(scene, plan, load_trajectory(doc, scene, plan))
    assert any(x.rule == "M5" and x.segment == k and "starts with the handle" in x.message for x in v)


@pytest.mark.slow
def test_drawer_opens_with_its_load():
    doc = drawer_scene()
    doc["robot"] = panda([(0.95, 0.0, 0.4, 3.14159)])
    scene = load_scene(doc)
    plan = load_plan(_open_close("drawer"), scene)
    traj = execute(scene, plan, seed=0, time_limit=60)
    assert traj.status is MotionStatus.SOLVED, traj.reason
    assert check_trajectory(scene, plan, traj) == []


def test_open_without_a_handle_is_unreachable():
    doc = door_scene(box_xy=None)
    del doc["objects"][1]["joint"]["handle"]
    doc["robot"] = panda([(0.7, 0.3, 0.4, 3.14159)])
    scene = load_scene(doc)
    plan = load_plan(_open_close("cabinet"), scene)
    traj = execute(scene, plan, seed=0, time_limit=10)
    assert traj.status is MotionStatus.UNREACHABLE and "handle" in traj.reason
