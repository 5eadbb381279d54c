"""``get_example`` and the stored data files."""

from __future__ import annotations

import json

import pytest

from cgplus.examples import EXAMPLES, get_example
from cgplus.examples.random_scenes import random_problem
from cgplus.examples.scenarios import BUILDERS, DATA_DIR, dumps
from cgplus.examples.stacking import stacking


def test_names():
    assert EXAMPLES == (
        "stacking",
        "wardrobe",
        "two-boxes-cabinet",
        "motivation",
        "four-objects",
        "door-blocked",
        "random",
        "tabletop-panda",
        "stacking-panda",
        "blocksworld",
        "wardrobe-mobile",
        "blocksworld-ipc",
        "nested-lunchbox",
        "blocked-door",
        "swing-spot",
    )
    generated = {"stacking", "random", "tabletop-panda", "stacking-panda", "blocksworld", "wardrobe-mobile"}
    generated |= {"blocksworld-ipc", "nested-lunchbox", "blocked-door", "swing-spot"}
    assert set(BUILDERS) == set(EXAMPLES) - generated


@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_loads(name):
    scene, goal = get_example(name)
    assert scene["format"] == "cgplus-scene/1" and goal["format"] == "cgplus-goal/1"
    json.dumps(scene), json.dumps(goal)  # plain JSON values


@pytest.mark.parametrize("name", list(BUILDERS))
def test_stored_files_match_their_builders(name):
    """``python -m cgplus.examples.scenarios`` rewrites the files after a change."""
    scene, goal = BUILDERS[name]()
    assert (DATA_DIR / f"{name}.scene.json").read_text(encoding="utf-8") == dumps(scene)
    assert (DATA_DIR / f"{name}.goal.json").read_text(encoding="utf-8") == dumps(goal)
    assert get_example(name) == (scene, goal)


def test_returned_documents_are_copies():
    scene, goal = get_example("wardrobe")
    scene["objects"].clear()
    goal["relations"][0]["in"] = "nowhere"
    again, goal_again = get_example("wardrobe")
    assert again["objects"] and goal_again["relations"][0]["in"] == "drawer"


def test_generators_take_size_and_seed():
    assert get_example("stacking") == stacking(4, 0)
    assert get_example("stacking", n=7, seed=5) == stacking(7, 5)
    assert get_example("random") == random_problem(4, 0)
    assert get_example("random", n=9, seed=2) == random_problem(9, 2)


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(KeyError) as err:
        get_example("kitchen")
    message = str(err.value)
    assert "kitchen" in message and all(name in message for name in EXAMPLES)
