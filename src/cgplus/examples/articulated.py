"""Scenes with a hinged door and a sliding drawer, written from motion.md (shared by the articulation tests)."""

from __future__ import annotations

import copy


def _panel(size, xyz):
    return {"type": "box", "size": list(size), "pose": {"xyz": list(xyz)}}


TABLE = {
    "id": "table",
    "movable": False,
    "pose": {"xyz": [0, 0, 0.2]},
    "geometry": [{"type": "box", "size": [1.4, 1.0, 0.4]}],
}

CABINET = {
    "id": "cabinet",
    "movable": False,
    "status": "closed",
    "pose": {"xyz": [0, 0, 0.4]},
    "geometry": [
        _panel([0.4, 0.4, 0.02], [0, 0, 0.01]),
        _panel([0.4, 0.02, 0.4], [0, 0.19, 0.2]),
        _panel([0.02, 0.4, 0.4], [-0.19, 0, 0.2]),
        _panel([0.4, 0.02, 0.4], [0, -0.19, 0.2]),
        _panel([0.4, 0.4, 0.02], [0, 0, 0.39]),
        _panel([0.02, 0.4, 0.36], [0.21, 0, 0.2]),  # the door, on the +x face
    ],
    "surfaces": [
        {"name": "inside", "type": "contain", "box": {"min": [-0.18, -0.18, 0.02], "max": [0.2, 0.18, 0.38]}},
        {"name": "top", "type": "support", "z": 0.4, "polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]},
    ],
    "joint": {
        "type": "revolute",
        "part": [5],
        "axis": [0, 0, 1],
        "origin": [0.22, -0.2, 0],
        "opened": -1.57,
        "handle": {"xyz": [0.23, 0.15, 0.2]},
    },
}


def cylinder(oid, xyz, r=0.04, h=0.1):
    return {"id": oid, "pose": {"xyz": list(xyz)}, "geometry": [{"type": "cylinder", "radius": r, "height": h}]}


def cube(oid, xyz, s=0.1):
    return {"id": oid, "pose": {"xyz": list(xyz)}, "geometry": [{"type": "box", "size": [s, s, s]}]}


def door_scene(box_xy=(0.45, 0.0), status="closed") -> dict:
    """A cabinet on a table whose door (+x face, hinge at its -y edge) swings out over ``box_xy``."""
    cab = copy.deepcopy(CABINET)
    cab["status"] = status
    objs = [copy.deepcopy(TABLE), cab, cylinder("cup", (-0.45, 0.3, 0.45))]
    if box_xy is not None:
        objs.append(cube("box", (box_xy[0], box_xy[1], 0.45)))
    return {"format": "cgplus-scene/1", "objects": objs}


CARCASS = {
    "id": "carcass",
    "movable": False,
    "pose": {"xyz": [0, 0, 0.4]},
    "geometry": [
        _panel([0.4, 0.4, 0.02], [0, 0, 0.01]),
        _panel([0.4, 0.02, 0.3], [0, 0.19, 0.15]),
        _panel([0.02, 0.4, 0.3], [-0.19, 0, 0.15]),
        _panel([0.4, 0.02, 0.3], [0, -0.19, 0.15]),
        _panel([0.4, 0.4, 0.02], [0, 0, 0.29]),
    ],
    "surfaces": [
        {"name": "inside", "type": "contain", "box": {"min": [-0.18, -0.18, 0.02], "max": [0.2, 0.18, 0.28]}},
        {"name": "top", "type": "support", "z": 0.3, "polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]},
    ],
}

DRAWER = {
    "id": "drawer",
    "movable": False,
    "status": "closed",
    "parent": "carcass",
    "surface": "inside",
    "pose": {"xyz": [0.01, 0, 0.42]},
    "geometry": [
        _panel([0.36, 0.34, 0.01], [0, 0, 0.005]),
        _panel([0.01, 0.34, 0.1], [-0.175, 0, 0.05]),
        _panel([0.36, 0.01, 0.1], [0, 0.165, 0.05]),
        _panel([0.36, 0.01, 0.1], [0, -0.165, 0.05]),
        _panel([0.01, 0.34, 0.24], [0.185, 0, 0.12]),
    ],
    "surfaces": [{"name": "tray", "type": "contain", "box": {"min": [-0.17, -0.16, 0.01], "max": [0.18, 0.16, 0.2]}}],
    "joint": {"type": "prismatic", "part": "all", "axis": [1, 0, 0], "opened": 0.3, "handle": {"xyz": [0.2, 0, 0.15]}},
}


def drawer_scene(status="closed", box_xy=(0.55, 0.3)) -> dict:
    """A drawer (``part: "all"``) in a carcass on a table, a cup in the drawer, a box on the table."""
    drawer = copy.deepcopy(DRAWER)
    drawer["status"] = status
    objs = [copy.deepcopy(TABLE), copy.deepcopy(CARCASS), drawer, cylinder("cup", (0.0, 0.0, 0.48))]
    if box_xy is not None:
        objs.append(cube("box", (box_xy[0], box_xy[1], 0.45)))
    return {"format": "cgplus-scene/1", "objects": objs}
