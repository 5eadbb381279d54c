"""``check --trajectory`` on corrupted trajectories, and what ``execute`` proves (issue 19).

The check reads the robot from its URDF on its own (:mod:`cgplus.rules.arm`);
where a test needs a third opinion (a self-collision), PyBullet gives it.
"""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest
from motion_scenes import HOME, block, move_plan, table_scene

from cgplus.io import load_plan, load_scene, load_trajectory, trajectory_to_doc
from cgplus.motion.executor import execute
from cgplus.rules.motion import actions_not_carried_out, check_trajectory
from cgplus.tolerances import MTOL, discretise
from cgplus.trajectory import MotionStatus

FOLDED = HOME.copy()
FOLDED[5] = -0.0873  # panda_joint6 at its lower limit: the wrist folds link7 into the forearm (link5)


@pytest.fixture(scope="module")
def moved():
    scene = load_scene(table_scene(block("a", (0.4, -0.15)), block("b", (0.45, 0.1))))
    plan = load_plan(move_plan("a", (0.3, 0.25)), scene)
    traj = execute(scene, plan, seed=0, time_limit=60)
    assert traj.status is MotionStatus.SOLVED, traj.reason
    return scene, plan, traj


def _doc(moved) -> dict:
    return copy.deepcopy(trajectory_to_doc(moved[2]))


def _check(moved, doc):
    scene, plan, _ = moved
    return check_trajectory(scene, plan, load_trajectory(doc, scene, plan))


def test_the_executors_trajectory_is_valid(moved):
    assert _check(moved, _doc(moved)) == []


def test_cut_short_after_the_transfer_does_not_end_at_home(moved):
    doc = _doc(moved)
    kinds = [s["kind"] for s in doc["segments"]]
    doc["segments"] = doc["segments"][: kinds.index("transfer") + 1]
    v = _check(moved, doc)
    assert [x.rule for x in v] == ["M1"] and "last waypoint" in v[0].message and "home" in v[0].message


def test_cut_short_before_the_transfer_leaves_the_pick_and_place_undone(moved):
    doc = _doc(moved)
    kinds = [s["kind"] for s in doc["segments"]]
    doc["segments"] = doc["segments"][: kinds.index("transfer")]
    v = _check(moved, doc)
    undone = {x.action for x in v if x.rule == "M4" and "not carried out" in x.message}
    assert undone == {0, 1}


def test_failed_without_segments_is_reported_as_failed(moved):
    doc = _doc(moved)
    doc.update(status="unreachable", reason="action 0 (pick a from table): no inverse kinematics", segments=[])
    v = _check(moved, doc)
    assert len(v) == 1 and v[0].rule == "unreachable" and v[0].action == 0
    assert str(v[0]) == "unreachable at action 0: action 0 (pick a from table): no inverse kinematics"


def test_failed_with_segments_names_the_first_action_not_carried_out(moved):
    doc = _doc(moved)
    kinds = [s["kind"] for s in doc["segments"]]
    doc.update(status="timeout", reason="time limit of 1 s reached at action 0")
    doc["segments"] = doc["segments"][: kinds.index("transfer")]
    v = _check(moved, doc)
    assert v[0].rule == "timeout" and str(v[0]).startswith("timeout at action 0: time limit")
    # a failed file is not also blamed for what it could not reach: only its status
    assert [x.rule for x in v] == ["timeout"]


def test_failed_on_the_way_home(moved):
    doc = _doc(moved)
    doc.update(status="unreachable", reason="the way home after the last action: no collision-free path")
    doc["segments"] = doc["segments"][:-1]
    v = _check(moved, doc)
    assert [x.rule for x in v] == ["unreachable"] and str(v[0]).startswith("unreachable on the way home: ")


def test_a_transfer_may_name_the_pick_it_serves(moved):
    doc = _doc(moved)
    k = next(i for i, s in enumerate(doc["segments"]) if s["kind"] == "transfer")
    assert doc["segments"][k]["action"] == 1
    doc["segments"][k]["action"] = 0  # another planner's convention (motion.md: readers accept both)
    assert _check(moved, doc) == []


def test_a_transfer_of_another_object_is_rejected(moved):
    doc = _doc(moved)
    k = next(i for i, s in enumerate(doc["segments"]) if s["kind"] == "transfer")
    doc["segments"][k]["holding"]["object"] = "b"
    v = _check(moved, doc)
    assert any(x.rule == "M4" and x.segment == k and "must serve the pick or the place of b" in x.message for x in v)
    assert any(x.rule == "M4" and x.action == 0 and "not carried out" in x.message for x in v)


def test_a_transfer_that_ends_away_from_the_place_is_rejected(moved):
    doc = _doc(moved)
    k = next(i for i, s in enumerate(doc["segments"]) if s["kind"] == "transfer")
    g = doc["segments"][k]["holding"]["grasp"]
    g["xyz"][0] += 0.01
    v = _check(moved, doc)
    assert any(x.rule == "M4" and "from the place pose" in x.message for x in v)


def _pybullet_self_distance(scene, q, a: str, b: str) -> float:
    """PyBullet's closest distance between links ``a`` and ``b`` at ``q`` (a reading independent of the check)."""
    import pybullet as p

    robot = scene.robot
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(robot.urdf_path, useFixedBase=True, physicsClientId=cid)
        joint = {}
        link = {robot.model.root: -1}
        for j in range(p.getNumJoints(body, physicsClientId=cid)):
            info = p.getJointInfo(body, j, physicsClientId=cid)
            joint[info[1].decode()] = j
            link[info[12].decode()] = j
        for name, v in zip(robot.joint_names, q):
            p.resetJointState(body, joint[name], float(v), physicsClientId=cid)
        pts = p.getClosestPoints(body, body, 0.05, link[a], link[b], physicsClientId=cid)
        return min(c[8] for c in pts) if pts else 0.05
    finally:
        p.disconnect(cid)


def test_an_arm_folded_into_itself_is_rejected(moved):
    scene = moved[0]
    assert _pybullet_self_distance(scene, FOLDED, "panda_link5", "panda_link7") < -MTOL.penetration
    doc = _doc(moved)
    gripper = doc["segments"][0]["gripper"]
    fold = {"action": 0, "kind": "transit", "base": 0, "holding": None, "gripper": gripper}
    fold["path"] = [HOME.tolist(), FOLDED.tolist(), HOME.tolist()]
    doc["segments"].insert(0, fold)
    v = _check(moved, doc)
    m3 = [x for x in v if x.rule == "M3"]
    assert m3 and all(x.segment == 0 for x in m3)
    assert any(set(x.objects) == {"panda_link5", "panda_link7"} for x in m3)


def test_the_check_interpolates_between_waypoints(tmp_path):
    """A post in front of the arm: a sweep of joint 1 between two clear waypoints passes through it."""
    home = HOME.copy()
    home[0] = 1.2
    robot = table_scene()["robot"]
    robot["home"] = home.tolist()
    post = block("post", (0.2, 0.0), s=0.04)
    post["geometry"] = [{"type": "box", "size": [0.04, 0.04, 0.8]}]
    post["pose"]["xyz"][2] = 0.4 + 0.4
    post["surfaces"] = []
    scene = load_scene(table_scene(block("a", (0.4, -0.3)), post, robot=robot))
    plan = load_plan(move_plan("a", (0.3, -0.35)), scene)
    other = home.copy()
    other[0] = -1.2
    doc = {
        "format": "cgplus-trajectory/1",
        "status": "solved",
        "joints": list(scene.robot.joint_names),
        "segments": [
            {"action": 0, "kind": "transit", "gripper": 0.08, "path": [home.tolist(), other.tolist(), home.tolist()]}
        ],
    }
    v = check_trajectory(scene, plan, load_trajectory(doc, scene, plan))
    hits = [x for x in v if x.rule == "M3" and "post" in x.objects]
    assert hits
    where = float(re.search(r"at waypoint ([0-9.]+)", hits[0].message).group(1))
    assert 0.0 < where < 1.0 or 1.0 < where < 2.0  # between waypoints: only the interpolation finds it


def test_discretise_keeps_every_piece_within_the_step():
    rng = np.random.default_rng(3)
    path = rng.uniform(-2, 2, (6, 7))
    qs, where = discretise(path)
    assert np.max(np.abs(np.diff(qs, axis=0))) <= MTOL.step + 1e-12
    assert np.all(np.diff(where) > 0) and where[-1] == len(path) - 1
    for k, q in enumerate(path):  # every waypoint is among the configurations
        assert np.min(np.abs(qs - q).max(axis=1)) < 1e-12, k


def test_actions_not_carried_out(moved):
    scene, plan, traj = moved
    assert actions_not_carried_out(scene, plan, traj) == []
    doc = _doc(moved)
    doc["segments"] = doc["segments"][:2]
    assert actions_not_carried_out(scene, plan, load_trajectory(doc, scene, plan)) == [0, 1]


def test_every_segment_of_a_pick_and_place_may_name_the_place(moved):
    """Another labelling: the approach and the transfer name the place (a transfer may name either)."""
    doc = _doc(moved)
    for s in doc["segments"]:
        if s["kind"] in ("approach", "transfer"):
            s["action"] = 1
    assert _check(moved, doc) == []


def test_every_segment_of_a_pick_and_place_may_name_the_pick(moved):
    doc = _doc(moved)
    for s in doc["segments"][:-1]:  # the way home names the last action
        s["action"] = 0
    assert _check(moved, doc) == []


def test_segments_out_of_the_plans_order_are_rejected():
    """Two moves; the second block's segments first: the check says so."""
    scene = load_scene(table_scene(block("a", (0.4, -0.15)), block("b", (0.45, 0.15))))
    two = move_plan("a", (0.3, -0.3))
    two["actions"] += move_plan("b", (0.3, 0.3))["actions"]
    plan = load_plan(two, scene)
    home = HOME.tolist()
    doc = {
        "format": "cgplus-trajectory/1",
        "status": "solved",
        "joints": list(scene.robot.joint_names),
        "segments": [
            {"action": 2, "kind": "transit", "path": [home, home]},
            {"action": 0, "kind": "transit", "path": [home, home]},
        ],
    }
    v = check_trajectory(scene, plan, load_trajectory(doc, scene, plan))
    assert any(x.segment == 1 and "serves action 0 after action 2" in x.message for x in v)


def test_adjacent_links_are_those_joined_by_one_joint_or_fixed_joints(moved):
    """motion.md M3, read literally by both the check and the executor (two implementations, one answer)."""
    from cgplus.motion.world import _adjacent
    from cgplus.rules.arm import ArmModel

    robot = moved[0].robot
    arm = ArmModel(robot)
    assert frozenset(("panda_link7", "panda_hand")) in arm.adjacent  # through panda_link8, fixed
    assert frozenset(("panda_link6", "panda_link7")) in arm.adjacent  # one joint
    assert frozenset(("panda_hand", "panda_leftfinger")) in arm.adjacent
    assert frozenset(("panda_link6", "panda_hand")) not in arm.adjacent  # a joint and then fixed ones
    assert frozenset(("panda_leftfinger", "panda_rightfinger")) not in arm.adjacent
    assert frozenset(("panda_link5", "panda_link7")) not in arm.adjacent
    links = arm.links
    mine = {frozenset((a, b)) for a, b in _adjacent(robot) if a in links and b in links}
    assert mine == {p for p in arm.adjacent if p <= set(links)}
