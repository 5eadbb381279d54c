"""Two cans side by side in a drawer: the packing must leave room beside the first (regression, seed 191)."""

from __future__ import annotations

import numpy as np

import cgplus
from cgplus.errors import Status
from cgplus.geometry.collision import DistanceQuery
from cgplus.goal import synthesize_goal
from cgplus.goal.poses import PoseParams, SurfaceProblem
from cgplus.io import load_goal, load_scene

HALF_TURN = [0.0, 0.0, 1.0, 0.0]


def _panel(size, xyz):
    return {"type": "box", "size": size, "pose": {"xyz": xyz}}


def _can(oid, xyz, r, h):
    return {
        "id": oid,
        "class": "cylinder",
        "parent": "table",
        "surface": "top",
        "pose": {"xyz": xyz},
        "geometry": [{"type": "cylinder", "radius": r, "height": h}],
    }


def drawer_doc() -> dict:
    """A table, and beside it a fixed chest turned half a turn holding a closed ``part: "all"`` drawer.

    The drawer's box is 0.27 x 0.27; the cans (diameters 0.12 and 0.114)
    only fit side by side, not with either in the middle.
    """
    return {
        "format": "cgplus-scene/1",
        "objects": [
            {
                "id": "table",
                "class": "table",
                "movable": False,
                "parent": "scene",
                "surface": "ground",
                "pose": {"xyz": [0.0, 0.0, 0.375]},
                "geometry": [{"type": "box", "size": [1.2, 1.2, 0.75]}],
                "surfaces": [
                    {
                        "name": "top",
                        "type": "support",
                        "z": 0.375,
                        "polygon": [[-0.6, -0.6], [0.6, -0.6], [0.6, 0.6], [-0.6, 0.6]],
                    }
                ],
            },
            {
                "id": "chest",
                "class": "chest",
                "movable": False,
                "parent": "scene",
                "surface": "ground",
                "pose": {"xyz": [0.0, 1.0, 0.135], "quat": HALF_TURN},
                "geometry": [
                    _panel([0.36, 0.34, 0.02], [0.0, 0.0, -0.125]),
                    _panel([0.36, 0.34, 0.02], [0.0, 0.0, 0.125]),
                    _panel([0.02, 0.34, 0.23], [-0.17, 0.0, 0.0]),
                    _panel([0.02, 0.34, 0.23], [0.17, 0.0, 0.0]),
                    _panel([0.32, 0.02, 0.23], [0.0, 0.16, 0.0]),
                ],
                "surfaces": [
                    {
                        "name": "inside",
                        "type": "contain",
                        "box": {"min": [-0.16, -0.17, -0.115], "max": [0.16, 0.15, 0.115]},
                    }
                ],
            },
            {
                "id": "drawer",
                "class": "drawer",
                "movable": False,
                "parent": "chest",
                "surface": "inside",
                "status": "closed",
                "pose": {"xyz": [0.0, 1.01, 0.13], "quat": HALF_TURN},
                "geometry": [
                    _panel([0.31, 0.31, 0.02], [0.0, 0.0, -0.1]),
                    _panel([0.02, 0.31, 0.2], [-0.145, 0.0, 0.01]),
                    _panel([0.02, 0.31, 0.2], [0.145, 0.0, 0.01]),
                    _panel([0.27, 0.02, 0.2], [0.0, 0.145, 0.01]),
                    _panel([0.27, 0.02, 0.2], [0.0, -0.145, 0.01]),
                ],
                "surfaces": [
                    {
                        "name": "inside",
                        "type": "contain",
                        "box": {"min": [-0.135, -0.135, -0.09], "max": [0.135, 0.135, 0.11]},
                    }
                ],
                "joint": {
                    "type": "prismatic",
                    "part": "all",
                    "axis": [0.0, -1.0, 0.0],
                    "opened": 0.248,
                    "handle": {"xyz": [0.0, -0.165, 0.0]},
                },
            },
            _can("can_a", [0.3, 0.0, 0.8065], 0.06, 0.113),
            _can("can_b", [-0.3, 0.0, 0.8095], 0.057, 0.119),
        ],
    }


GOAL = {
    "format": "cgplus-goal/1",
    "relations": [{"object": "can_a", "in": "drawer"}, {"object": "can_b", "in": "drawer"}],
}


def test_centre_out_packing_that_blocks_falls_back_to_bottom_left():
    g = load_scene(drawer_doc())
    cans = ["can_a", "can_b"]
    faces = {o: g.nodes[o].resting_faces[0] for o in cans}
    fixtures = [o for o in g.nodes if not g.nodes[o].movable]
    prob = SurfaceProblem(g, "drawer", "inside", cans, [], fixtures, faces, PoseParams(), DistanceQuery())
    x = prob.pack(np.random.default_rng(0), cans, {}, random_yaw=False)
    assert not prob.pack_failed
    a, b = (prob.outline_at(o, x[o]) for o in cans)
    assert a.distance(b) > 0
    assert all(prob.allowed_inner.contains(p) for p in (a, b))


def test_two_cans_into_a_turned_drawer_are_planned_and_checked():
    scene = load_scene(drawer_doc())
    goal = load_goal(GOAL, scene)
    res = synthesize_goal(scene, goal, seed=191, time_limit=10)
    assert res.status is Status.SOLVED, res.reason
    assert {res.goal_scene.parent[o] for o in ("can_a", "can_b")} == {"drawer"}
    plan = cgplus.plan(scene, goal, seed=191, time_limit=30)
    assert plan.status == "solved", plan.reason
    assert cgplus.check(scene, plan, goal) == []
