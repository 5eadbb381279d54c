"""``cgplus execute``, ``check --trajectory``, ``simulate --trajectory`` and ``plan --execute`` from the command line."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from motion_scenes import block, move_plan, table_scene

sys.path.insert(0, str(Path(__file__).parents[1] / "cli"))
from cli_support import assert_bad_input, run


def _files(tmp_path, scene_doc, plan_doc):
    s, p = tmp_path / "scene.json", tmp_path / "plan.json"
    s.write_text(json.dumps(scene_doc))
    p.write_text(json.dumps(plan_doc))
    g = tmp_path / "goal.json"
    g.write_text(json.dumps({"format": "cgplus-goal/1", "relations": []}))
    return s, p, g


def test_execute_then_check(tmp_path, capsys):
    s, p, g = _files(tmp_path, table_scene(block("a", (0.4, -0.15))), move_plan("a", (0.35, 0.2)))
    t = tmp_path / "traj.json"
    r = run(capsys, "execute", s, p, "-o", t, "--seed", "1")
    assert r.rc == 0, r.out + r.err
    assert "trajectory written" in r.out
    doc = json.loads(t.read_text())
    assert doc["format"] == "cgplus-trajectory/1" and doc["status"] == "solved"
    r = run(capsys, "check", s, "--goal", g, "--plan", p, "--trajectory", t)
    assert r.rc == 0 and "valid" in r.out
    doc["segments"][0]["path"][0][2] += 0.1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    r = run(capsys, "check", s, "--goal", g, "--plan", p, "--trajectory", bad)
    assert r.rc == 1
    assert "segment 0, action 0: M1: robot:" in r.out


def test_execute_unreachable_names_action_and_cause(tmp_path, capsys):
    s, p, _ = _files(tmp_path, table_scene(block("crate", (0.4, 0.0), s=0.12)), move_plan("crate", (0.4, 0.3), s=0.12))
    r = run(capsys, "execute", s, p, "-o", tmp_path / "t.json")
    assert r.rc == 1
    assert "unreachable: action 0 (pick crate from table): no grasp fits the gripper" in r.out
    assert json.loads((tmp_path / "t.json").read_text())["status"] == "unreachable"


def test_execute_without_robot_is_bad_input(tmp_path, capsys):
    doc = table_scene(block("a", (0.4, 0.0)))
    del doc["robot"]
    s, p, _ = _files(tmp_path, doc, move_plan("a", (0.3, 0.2)))
    assert_bad_input(run(capsys, "execute", s, p, "-o", tmp_path / "t.json"), s, "$.robot")


def test_execute_bad_robot_is_one_line(tmp_path, capsys):
    doc = table_scene(block("a", (0.4, 0.0)))
    doc["robot"]["home"] = [0.0] * 3
    s, p, _ = _files(tmp_path, doc, move_plan("a", (0.3, 0.2)))
    assert_bad_input(run(capsys, "execute", s, p, "-o", tmp_path / "t.json"), s, "$.robot.home")


def test_check_trajectory_needs_plan(tmp_path, capsys):
    s, p, g = _files(tmp_path, table_scene(block("a", (0.4, 0.0))), move_plan("a", (0.3, 0.2)))
    assert run(capsys, "check", s, "--trajectory", tmp_path / "t.json").rc == 2


@pytest.mark.slow
def test_simulate_with_the_arm(tmp_path, capsys):
    s, p, _ = _files(
        tmp_path, table_scene(block("a", (0.4, -0.15)), block("b", (0.45, 0.12))), move_plan("a", (0.3, 0.25))
    )
    t = tmp_path / "traj.json"
    assert run(capsys, "execute", s, p, "-o", t).rc == 0
    r = run(capsys, "simulate", s, p, "--trajectory", t)
    assert r.rc == 0, r.out
    assert "nothing slid, toppled or fell" in r.out


@pytest.mark.slow
def test_plan_execute_tabletop_panda(tmp_path, capsys):
    from cgplus.examples import get_example

    scene, goal = get_example("tabletop-panda")
    s, g = tmp_path / "scene.json", tmp_path / "goal.json"
    s.write_text(json.dumps(scene))
    g.write_text(json.dumps(goal))
    p, t = tmp_path / "plan.json", tmp_path / "traj.json"
    r = run(capsys, "plan", s, g, "-o", p, "--execute", t)
    assert r.rc == 0, r.out + r.err
    r = run(capsys, "check", s, "--goal", g, "--plan", p, "--trajectory", t)
    assert r.rc == 0, r.out
