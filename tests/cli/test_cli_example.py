"""``cgplus example``: every built-in example is written as two loadable documents."""

from __future__ import annotations

import pytest
from cli_support import assert_bad_input, read_json, run

from cgplus.examples import EXAMPLES, get_example
from cgplus.io import load_goal, load_scene


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_writes_scene_and_goal(capsys, tmp_path, name):
    r = run(capsys, "example", name, "-o", tmp_path / "ex")
    assert r.rc == 0, r.err
    scene_doc = read_json(tmp_path / "ex" / "scene.json")
    goal_doc = read_json(tmp_path / "ex" / "goal.json")
    assert scene_doc["format"] == "cgplus-scene/1" and goal_doc["format"] == "cgplus-goal/1"
    # the files are the example itself, and they load
    assert (scene_doc, goal_doc) == get_example(name)
    scene = load_scene(tmp_path / "ex" / "scene.json")
    load_goal(tmp_path / "ex" / "goal.json", scene)


def test_example_n_and_seed_reach_the_generator(capsys, tmp_path):
    assert run(capsys, "example", "stacking", "--n", 7, "--seed", 3, "-o", tmp_path).rc == 0
    doc = read_json(tmp_path / "scene.json")
    assert doc == get_example("stacking", n=7, seed=3)[0]
    assert sum(o.get("movable", True) for o in doc["objects"]) == 7


def test_unknown_example_exits_2(capsys, tmp_path):
    r = run(capsys, "example", "no-such-example", "-o", tmp_path / "ex")
    assert r.rc == 2
    assert len(r.err_lines) == 1 and "no-such-example" in r.err and "motivation" in r.err
    assert not (tmp_path / "ex").exists()


@pytest.mark.parametrize("args", [("--n", "0"), ("--n", "-3"), ("--n", "two"), ("--seed", "-1")])
def test_bad_example_options_exit_2(capsys, tmp_path, args):
    r = run(capsys, "example", "stacking", *args, "-o", tmp_path / "ex")
    assert r.rc == 2 and len(r.err_lines) == 1 and "Traceback" not in r.err, r.err
    assert not (tmp_path / "ex").exists()


def test_example_output_that_is_a_file_exits_2(capsys, tmp_path):
    f = tmp_path / "taken"
    f.write_text("keep me")
    assert_bad_input(run(capsys, "example", "motivation", "-o", f), file=f)
    assert f.read_text() == "keep me"
