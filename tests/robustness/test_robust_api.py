"""The Python API checks its arguments: a clear TypeError or ValueError naming the argument, or a path accepted."""

from __future__ import annotations

import math

import numpy as np
import pytest
from robust_support import documents, write

import cgplus
from cgplus.errors import Status
from cgplus.problem import Plan


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("api")
    scene, goal, plan = documents("motivation")
    return write(d / "scene.json", scene), write(d / "goal.json", goal), write(d / "plan.json", plan)


def test_plan_accepts_file_paths_and_documents(files):
    scene, goal, _ = files
    assert cgplus.plan(str(scene), goal, seed=0).status is Status.SOLVED
    s_doc, g_doc, _ = documents("motivation")
    assert cgplus.plan(s_doc, g_doc, seed=np.int64(0)).status is Status.SOLVED


@pytest.mark.parametrize(
    "kw, error, words",
    [
        ({"scene": 42}, TypeError, "scene must be"),
        ({"goal": ["box in cabinet"]}, TypeError, "goal must be"),
        ({"time_limit": -1}, ValueError, "time_limit"),
        ({"time_limit": 0}, ValueError, "time_limit"),
        ({"time_limit": math.nan}, ValueError, "time_limit"),
        ({"time_limit": "10"}, TypeError, "time_limit"),
        ({"time_limit": True}, TypeError, "time_limit"),
        ({"seed": -3}, ValueError, "seed"),
        ({"seed": 1.5}, TypeError, "seed"),
        ({"seed": None}, TypeError, "seed"),
        ({"progress": "yes"}, TypeError, "progress"),
        ({"ga": {"population": 3}}, TypeError, "ga"),
    ],
)
def test_plan_refuses_bad_arguments_by_name(files, kw, error, words):
    scene, goal = cgplus.load_example("motivation")
    args = {"scene": scene, "goal": goal, **kw}
    with pytest.raises(error, match=words):
        cgplus.plan(args.pop("scene"), args.pop("goal"), **args)


def test_no_time_limit_is_none_or_infinity():
    scene, goal = cgplus.load_example("motivation")
    assert cgplus.plan(scene, goal, time_limit=math.inf).status is Status.SOLVED


def test_a_missing_scene_file_is_an_input_error(tmp_path):
    with pytest.raises(cgplus.InputError, match="cannot read file"):
        cgplus.plan(str(tmp_path / "nope.json"), {})


def test_save_plan_to_a_directory_says_so(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a directory"):
        cgplus.save_plan(Plan(Status.TIMEOUT, reason="r"), tmp_path)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        cgplus.save_plan(Plan(Status.TIMEOUT, reason="r"), tmp_path / "no" / "plan.json")
    with pytest.raises(TypeError, match="plan must be"):
        cgplus.save_plan({"status": "solved"}, tmp_path / "plan.json")
    assert list(tmp_path.iterdir()) == []


def test_check_and_simulate_name_an_argument_of_the_wrong_type(files):
    scene_file, goal_file, plan_file = files
    scene = cgplus.load_scene(scene_file)
    goal = cgplus.load_goal(goal_file, scene)
    plan = cgplus.load_plan(plan_file, scene)
    with pytest.raises(TypeError, match="scene must be a ContactGraph"):
        cgplus.check(str(scene_file), plan, goal)
    with pytest.raises(TypeError, match="goal must be a Goal"):
        cgplus.check(scene, plan, None)
    with pytest.raises(TypeError, match="plan must be a Plan"):
        cgplus.simulate(scene, plan_file)
    with pytest.raises(ValueError, match="settle_steps"):
        cgplus.simulate(scene, plan, settle_steps=2.5)
