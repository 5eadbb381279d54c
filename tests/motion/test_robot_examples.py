"""The robot-scale examples load, are valid, fit the gripper; reachable supports are inside the real ones."""

from __future__ import annotations

import pytest

from cgplus.examples import EXAMPLES, get_example
from cgplus.io import load_goal, load_scene
from cgplus.motion.grasps import candidate_grasps
from cgplus.rules import check_scene

ROBOT_EXAMPLES = ("tabletop-panda", "stacking-panda", "wardrobe-mobile")


@pytest.mark.parametrize("name", ROBOT_EXAMPLES)
def test_robot_example_is_valid_and_graspable(name):
    assert name in EXAMPLES
    scene_doc, goal_doc = get_example(name)
    g = load_scene(scene_doc)
    load_goal(goal_doc, g)
    assert g.robot is not None and g.robot.tool_link == "panda_hand"
    assert check_scene(g) == []
    for o, node in g.nodes.items():
        if node.movable:
            assert candidate_grasps(node, g.robot.max_width, g.robot.depth), o


def test_wardrobe_mobile_has_two_stations():
    g = load_scene(get_example("wardrobe-mobile")[0])
    assert len(g.robot.bases) == 2


@pytest.mark.parametrize("n, seed", [(3, 0), (6, 1)])
def test_stacking_panda_sizes(n, seed):
    scene_doc, goal_doc = get_example("stacking-panda", n=n, seed=seed)
    g = load_scene(scene_doc)
    assert sum(node.movable for node in g.nodes.values()) == n
    assert len(goal_doc["relations"]) == n - 1
    assert check_scene(g) == []


def test_reachable_supports_lie_inside_the_real_ones():
    from cgplus.motion.reach import reachable_scene

    g = load_scene(get_example("tabletop-panda")[0])
    h = reachable_scene(g, g.robot)
    real = g.nodes["table"].surface("top").region.polygon
    reach = h.nodes["table"].surface("top").region.polygon
    assert 0.1 < reach.area < real.area
    assert reach.buffer(-1e-6).within(real)
    # the far corner of the table, 1.2 m from the base, is out of reach
    assert not reach.contains(type(reach.centroid)(0.5, 0.55))
    assert h.nodes["red"] is g.nodes["red"]  # movable objects keep their own surfaces
