"""R6's solid ground (formats.md): no object reaches more than 1 mm below z = 0."""

from __future__ import annotations

import pytest

from cgplus.io import load_goal, load_scene
from cgplus.rules import check_plan, check_scene


def _scene(z: float, *, movable: bool = False, quat=None):
    pose = {"xyz": [0.0, 0.0, z]}
    if quat is not None:
        pose["quat"] = quat
    return load_scene(
        {
            "format": "cgplus-scene/1",
            "objects": [
                {"id": "slab", "movable": movable, "pose": pose, "geometry": [{"type": "box", "size": [1, 1, 0.2]}]}
            ],
        }
    )


@pytest.mark.parametrize(("z", "bad"), [(0.1, False), (0.0995, False), (0.0985, True), (-0.53, True)])
def test_a_fixture_below_the_ground_is_an_r6_violation(z, bad):
    v = check_scene(_scene(z))
    assert [(x.rule, x.objects) for x in v] == ([("R6", ("slab", "scene"))] if bad else [])
    if bad:
        assert f"{(0.1 - z) * 1000:.1f} mm below the ground" in v[0].message


def test_a_tilted_cylinder_is_judged_by_its_lowest_point():
    # a cylinder lying on its side, axis along x: its lowest point is one radius below its centre
    doc = {
        "format": "cgplus-scene/1",
        "objects": [
            {
                "id": "log",
                "movable": False,
                "pose": {"xyz": [0, 0, 0.05], "rpy": [0, 1.5707963267948966, 0]},
                "geometry": [{"type": "cylinder", "radius": 0.05, "height": 0.5}],
            }
        ],
    }
    assert check_scene(load_scene(doc)) == []
    doc["objects"][0]["pose"]["xyz"][2] = 0.045
    assert [v.rule for v in check_scene(load_scene(doc))] == ["R6"]


def test_a_plan_that_places_below_the_ground_is_rejected():
    from cgplus.io.plan import load_plan

    scene = load_scene(
        {
            "format": "cgplus-scene/1",
            "objects": [
                {
                    "id": "table",
                    "movable": False,
                    "pose": {"xyz": [0, 0, 0.2]},
                    "geometry": [{"type": "box", "size": [1, 1, 0.4]}],
                },
                {"id": "cube", "pose": {"xyz": [0, 0, 0.45]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]},
            ],
        }
    )
    goal = load_goal({"format": "cgplus-goal/1", "relations": [{"object": "cube", "on": "scene"}]}, scene)

    def plan_to(z):
        return load_plan(
            {
                "format": "cgplus-plan/1",
                "status": "solved",
                "actions": [
                    {"type": "pick", "object": "cube", "from": "table"},
                    {
                        "type": "place",
                        "object": "cube",
                        "on": "scene",
                        "surface": "ground",
                        "pose": {"xyz": [1.0, 0, z], "quat": [0, 0, 0, 1]},
                    },
                ],
            },
            scene,
        )

    assert check_plan(scene, plan_to(0.05), goal) == []
    rules = {v.rule for v in check_plan(scene, plan_to(-0.2), goal)}
    assert "R6" in rules
