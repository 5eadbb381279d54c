"""PyBullet keeps 16 shapes of a compound: a fixture of more (an imported carcass's convex parts) still holds
what rests on its last ones (issue 22)."""

from __future__ import annotations

import pytest

pytest.importorskip("pybullet")


def test_a_cube_on_the_twentieth_tile_of_a_floor_stays_put():
    import cgplus
    from cgplus.io import load_goal, load_scene
    from cgplus.sim import simulate

    tiles = [
        {"type": "box", "size": [0.1, 0.1, 0.02], "pose": {"xyz": [0.1 * i, 0.1 * j, 0.0]}}
        for i in range(5)
        for j in range(4)
    ]
    scene = load_scene(
        {
            "format": "cgplus-scene/1",
            "objects": [
                {"id": "floor", "movable": False, "pose": {"xyz": [0, 0, 0.5]}, "geometry": tiles},
                {"id": "cube", "pose": {"xyz": [0.4, 0.3, 0.535]}, "geometry": [{"type": "box", "size": [0.05] * 3}]},
                {"id": "cube2", "pose": {"xyz": [0.0, 0.0, 0.535]}, "geometry": [{"type": "box", "size": [0.05] * 3}]},
            ],
        }
    )
    assert scene.parent["cube"] == "floor"
    goal = load_goal({"format": "cgplus-goal/1", "relations": [{"object": "cube2", "on": "cube"}]}, scene)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=30)
    assert plan.solved, plan.reason
    assert simulate(scene, plan).drifts == []
