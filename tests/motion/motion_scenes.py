"""Small robot scenes shared by the motion tests: a Panda at a table with one or two blocks."""

from __future__ import annotations

import copy

import numpy as np

from cgplus.examples.robot_scenes import PANDA_HOME, TABLE_TOP, panda

ROBOT = panda([(-0.15, 0.0, TABLE_TOP, 0.0)])


def block(oid: str, xy, s: float = 0.04, parent: str = "table", z0: float = TABLE_TOP) -> dict:
    return {
        "id": oid,
        "parent": parent,
        "surface": "top",
        "pose": {"xyz": [xy[0], xy[1], z0 + s / 2]},
        "geometry": [{"type": "box", "size": [s, s, s]}],
        "surfaces": [{"name": "top", "type": "support", "z": s / 2, "polygon": _square(s)}],
    }


def _square(s: float) -> list:
    h = s / 2
    return [[-h, -h], [h, -h], [h, h], [-h, h]]


def table_scene(*objects: dict, robot: dict | None = None) -> dict:
    table = {
        "id": "table",
        "movable": False,
        "parent": "scene",
        "surface": "ground",
        "pose": {"xyz": [0.3, 0.0, TABLE_TOP / 2]},
        "geometry": [{"type": "box", "size": [1.1, 1.2, TABLE_TOP]}],
        "surfaces": [{"name": "top", "type": "support", "z": TABLE_TOP / 2, "polygon": _rect(1.1, 1.2)}],
    }
    return {
        "format": "cgplus-scene/1",
        "swap": ["table"],
        "objects": [table, *objects],
        "robot": copy.deepcopy(ROBOT if robot is None else robot),
    }


def _rect(sx: float, sy: float) -> list:
    return [[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]]


def move_plan(oid: str, xy, s: float = 0.04, z0: float = TABLE_TOP) -> dict:
    """A plan moving block ``oid`` from the table to ``xy`` on the table."""
    return {
        "format": "cgplus-plan/1",
        "status": "solved",
        "actions": [
            {"type": "pick", "object": oid, "from": "table"},
            {
                "type": "place",
                "object": oid,
                "on": "table",
                "surface": "top",
                "pose": {"xyz": [xy[0], xy[1], z0 + s / 2]},
            },
        ],
    }


HOME = np.array(PANDA_HOME)
