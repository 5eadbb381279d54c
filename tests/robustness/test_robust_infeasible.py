"""Goals that no configuration satisfies: proven INFEASIBLE (not TIMEOUT), quickly, with a reason naming the objects."""

from __future__ import annotations

import copy
import time

import pytest

import cgplus
from cgplus import InputError, Status
from cgplus.examples import get_example
from cgplus.io import load_goal, load_scene
from cgplus.rules import check_scene

TIME_LIMIT = 20.0
"""Generous: a proof must not need it; running into it gives TIMEOUT, which fails the test."""
FAST = 3.0
"""Seconds within which an infeasible goal is recognised (the proofs take well under one)."""


def _goal(relations, status=None) -> dict:
    return {"format": "cgplus-goal/1", "relations": relations, "status": status or {}}


def _obj(doc, oid):
    return next(o for o in doc["objects"] if o["id"] == oid)


def _motivation_with_huge_box() -> dict:
    """The motivation scene with a 0.4 x 0.4 x 0.3 box: larger than the cabinet's interior however it lies."""
    scene, _ = get_example("motivation")
    box = _obj(scene, "box")
    box["geometry"][0]["size"] = [0.4, 0.4, 0.3]
    box["pose"]["xyz"] = [-0.38, 0.18, 0.9]
    box["surfaces"] = [
        {"name": "top", "type": "support", "z": 0.15, "polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]}
    ]
    return scene


def _motivation_with_six_bricks() -> dict:
    """Six 0.2 x 0.12 x 0.12 bricks on the table: 17.3 L, more than the cabinet's 14.6 L interior."""
    scene, _ = get_example("motivation")
    template = _obj(scene, "box")
    k = 0
    for y in (0.28, 0.12):
        for x in (-0.5, -0.28, -0.06):
            brick = copy.deepcopy(template)
            brick.update(id=f"brick_{k}", surfaces=[], pose={"xyz": [x, y, 0.81]})
            brick["geometry"][0]["size"] = [0.2, 0.12, 0.12]
            scene["objects"].append(brick)
            k += 1
    return scene


def _example(name):
    return get_example(name)[0]


CASES = {
    # id: (scene document, goal document, objects the reason names)
    "larger-than-every-container": (
        _motivation_with_huge_box,
        _goal([{"object": "box", "in": "cabinet"}]),
        ("box", "cabinet"),
    ),
    "larger-than-container-with-a-passenger": (
        _motivation_with_huge_box,
        _goal([{"object": "cylinder", "on": "box"}, {"object": "box", "in": "cabinet"}]),
        ("box", "cabinet"),
    ),
    "cone-supports-nothing-on": (
        lambda: _example("four-objects"),
        _goal([{"object": "box", "on": "cone_1"}]),
        ("box", "cone_1"),
    ),
    "cone-supports-nothing-above": (
        lambda: _example("four-objects"),
        _goal([{"object": "disk", "above": "cone_2"}]),
        ("disk", "cone_2"),
    ),
    "on-two-objects": (
        lambda: _example("motivation"),
        _goal([{"object": "box", "on": "cylinder"}, {"object": "box", "on": "table"}]),
        ("box", "cylinder", "table"),
    ),
    "cycle-of-two": (
        lambda: _example("motivation"),
        _goal([{"object": "box", "on": "cylinder"}, {"object": "cylinder", "on": "box"}]),
        ("box", "cylinder"),
    ),
    "cycle-of-three-above": (
        lambda: get_example("stacking", n=3)[0],
        _goal(
            [
                {"object": "plate_1", "above": "plate_2"},
                {"object": "plate_2", "above": "plate_3"},
                {"object": "plate_3", "above": "plate_1"},
            ]
        ),
        ("plate_1", "plate_2", "plate_3"),
    ),
    "full-container": (
        _motivation_with_six_bricks,
        _goal([{"object": f"brick_{k}", "in": "cabinet"} for k in range(6)]),
        ("cabinet", "brick_0"),
    ),
    "opened-inside-closed-listed": (
        lambda: _example("wardrobe"),
        _goal([], {"drawer": "opened", "cabinet": "closed"}),
        ("drawer", "cabinet"),
    ),
    "opened-inside-closed-by-default": (  # the cabinet keeps its initial status, closed
        lambda: _example("wardrobe"),
        _goal([], {"drawer": "opened"}),
        ("drawer", "cabinet"),
    ),
    "opened-inside-closed-two-levels": (
        lambda: _example("wardrobe"),
        _goal([], {"cabinet": "opened"}),
        ("cabinet", "wardrobe"),
    ),
    "fixture-moved": (lambda: _example("motivation"), _goal([{"object": "cabinet", "on": "scene"}]), ("cabinet",)),
}

# Infeasible, but found only by running the whole genetic search, with a reason that names nobody.
SLOW_PROOFS = {
    "on-table-and-in-cabinet": (
        lambda: _example("motivation"),
        _goal([{"object": "box", "on": "table"}, {"object": "box", "in": "cabinet"}]),
        ("box", "table", "cabinet"),
    ),
}


def _plan(scene_doc, goal_doc, time_limit=TIME_LIMIT):
    scene = load_scene(scene_doc)
    assert check_scene(scene) == [], "the initial scene of an infeasibility case must itself be valid"
    goal = load_goal(goal_doc, scene)
    t = time.perf_counter()
    result = cgplus.plan(scene, goal, seed=0, time_limit=time_limit)
    return result, time.perf_counter() - t


def _assert_proven(result, elapsed, named):
    assert result.status is Status.INFEASIBLE, (result.status, result.reason)
    assert result.actions == []
    assert elapsed < FAST, elapsed
    missing = [o for o in named if o not in result.reason]
    assert not missing, f"reason {result.reason!r} does not name {missing}"


@pytest.mark.parametrize("case", list(CASES))
def test_infeasible_goal_is_proven(case):
    make_scene, goal, named = CASES[case]
    result, elapsed = _plan(make_scene(), goal)
    _assert_proven(result, elapsed, named)


@pytest.mark.parametrize("case", list(SLOW_PROOFS))
def test_contradiction_between_on_and_in_is_proven_with_a_reason(case):
    make_scene, goal, named = SLOW_PROOFS[case]
    result, elapsed = _plan(make_scene(), goal, time_limit=FAST)  # more time would not make it a proof
    _assert_proven(result, elapsed, named)


def test_relation_to_itself_is_bad_input():
    scene = load_scene(_example("motivation"))
    with pytest.raises(InputError, match=r"relations\[0\].*itself"):
        load_goal(_goal([{"object": "box", "on": "box"}]), scene)


@pytest.mark.parametrize(
    "make_scene, goal",
    [
        # the huge box can carry the cylinder on the table: the cases above fail for their reason only
        (_motivation_with_huge_box, _goal([{"object": "cylinder", "on": "box"}])),
        # two of the six bricks fit in the cabinet, lying side by side: the volume bound must not refuse them
        (_motivation_with_six_bricks, _goal([{"object": f"brick_{k}", "in": "cabinet"} for k in range(2)])),
        # the drawer may end opened once the cabinet and the wardrobe end opened too
        (lambda: _example("wardrobe"), _goal([], {"drawer": "opened", "cabinet": "opened", "wardrobe": "opened"})),
    ],
    ids=["huge-box-carries", "two-bricks-fit", "all-opened"],
)
def test_feasible_neighbours_are_solved(make_scene, goal):
    result, _ = _plan(make_scene(), goal)
    assert result.status is Status.SOLVED, result.reason
