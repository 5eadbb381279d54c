"""Problem specs of ``cgplus batch``: generator specs and folders of scene/goal pairs."""

from __future__ import annotations

import json

import pytest

from cgplus.batch import parse_problems
from cgplus.errors import InputError
from cgplus.examples import get_example


@pytest.mark.parametrize(
    ("spec", "count", "first"),
    [
        ("random:n=12:seeds=0-999", 1000, "random-n12-s0"),
        ("stacking:n=2,4:seeds=3-4", 4, "stacking-n2-s3"),
        ("shuffle:n=4:moves=2:seeds=7", 1, "shuffle-n4-s7-m2"),
        ("random", 1, "random-n4-s0"),
        ("random:seeds=0-2,10", 4, "random-n4-s0"),
    ],
)
def test_generator_specs(spec, count, first):
    problems = parse_problems(spec)
    assert len(problems) == count and problems[0].id == first
    assert len({p.id for p in problems}) == count
    assert all(p.seed == int(p.id.split("-s")[1].split("-")[0]) for p in problems)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("cube:n=3", "unknown generator"),
        ("random:x=3", "key=value"),
        ("random:seeds=5-2", "empty"),
        ("random:n=a", "expected integers"),
        ("random:n=0", "at least 1"),
        ("stacking:moves=3", "shuffle"),
        ("no/such/folder", "neither a folder"),
    ],
)
def test_bad_specs_are_one_line_input_errors(spec, message):
    with pytest.raises(InputError, match=message) as err:
        parse_problems(spec)
    assert "\n" not in str(err.value)


def test_generated_documents_are_the_examples():
    p = parse_problems("stacking:n=3:seeds=5")[0]
    assert p.documents() == get_example("stacking", n=3, seed=5)


def test_folder_of_pairs_and_subfolders(tmp_path):
    scene, goal = get_example("motivation")
    (tmp_path / "a.scene.json").write_text(json.dumps(scene))
    (tmp_path / "a.goal.json").write_text(json.dumps(goal))
    (tmp_path / "lonely.scene.json").write_text(json.dumps(scene))  # no goal: not a problem
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "scene.json").write_text(json.dumps(scene))
    (tmp_path / "b" / "goal.json").write_text(json.dumps(goal))
    problems = parse_problems(str(tmp_path), seed=3)
    assert [p.id for p in problems] == ["a", "b"]
    assert all(p.seed == 3 and p.generator is None for p in problems)
    assert problems[1].documents() == (str(tmp_path / "b" / "scene.json"), str(tmp_path / "b" / "goal.json"))


def test_empty_folder_is_bad_input(tmp_path):
    with pytest.raises(InputError, match="no NAME.scene.json"):
        parse_problems(str(tmp_path))
