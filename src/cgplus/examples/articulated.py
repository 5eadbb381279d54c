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


def lid_chest_scene(opened: float = -1.9, vase: bool = True) -> dict:
    """A chest on a table whose lid (``part: [5]``) turns up about its back edge (axis x), past upright.

    With ``vase``, a tall vase stands behind the chest where the opened lid leans (for ``opened`` = -1.9).
    """
    chest = {
        "id": "chest",
        "movable": False,
        "status": "closed",
        "pose": {"xyz": [0.3, 0.1, 0.7]},
        "geometry": [
            _panel([0.4, 0.3, 0.02], [0, 0, 0.01]),
            _panel([0.02, 0.3, 0.2], [-0.19, 0, 0.1]),
            _panel([0.02, 0.3, 0.2], [0.19, 0, 0.1]),
            _panel([0.36, 0.02, 0.2], [0, -0.14, 0.1]),
            _panel([0.36, 0.02, 0.2], [0, 0.14, 0.1]),
            _panel([0.4, 0.3, 0.02], [0, 0, 0.21]),
        ],
        "surfaces": [
            {"name": "inside", "type": "contain", "box": {"min": [-0.18, -0.13, 0.02], "max": [0.18, 0.13, 0.2]}}
        ],
        "joint": {
            "type": "revolute",
            "part": [5],
            "axis": [1, 0, 0],
            "origin": [0, 0.15, 0.2],
            "opened": opened,
            "handle": {"xyz": [0, -0.14, 0.23]},
        },
    }
    table = {
        "id": "table",
        "movable": False,
        "pose": {"xyz": [0, 0, 0.35]},
        "geometry": [{"type": "box", "size": [1.2, 0.8, 0.7]}],
    }
    objs = [table, chest, cylinder("mug", (-0.3, -0.2, 0.75)), cube("brick", (-0.3, 0.15, 0.75))]
    if vase:
        objs.append(cylinder("vase", (0.3, 0.34, 0.9), r=0.03, h=0.4))
    return {"format": "cgplus-scene/1", "objects": objs}


def dresser_scene() -> dict:
    """Two drawers stacked in a dresser on a table: the lower closed, holding a cup; the upper opened.

    A die on the table stands where the lower drawer slides out.
    """

    def drawer(i: int, z: float, status: str) -> dict:
        return {
            "id": f"drawer{i}",
            "movable": False,
            "status": status,
            "parent": "dresser",
            "surface": f"slot{i}",
            "pose": {"xyz": [0.0, 0.195, z]},
            "geometry": [
                _panel([0.36, 0.36, 0.01], [0, 0, 0.005]),
                _panel([0.36, 0.01, 0.12], [0, -0.175, 0.06]),
                _panel([0.36, 0.01, 0.12], [0, 0.175, 0.06]),
                _panel([0.01, 0.34, 0.12], [-0.175, 0, 0.06]),
                _panel([0.01, 0.34, 0.12], [0.175, 0, 0.06]),
            ],
            "surfaces": [
                {"name": "tray", "type": "contain", "box": {"min": [-0.17, -0.17, 0.01], "max": [0.17, 0.17, 0.12]}}
            ],
            "joint": {
                "type": "prismatic",
                "part": "all",
                "axis": [0, -1, 0],
                "opened": 0.28,
                "handle": {"xyz": [0, -0.19, 0.06]},
            },
        }

    dresser = {
        "id": "dresser",
        "movable": False,
        "pose": {"xyz": [0.0, 0.2, 0.7]},
        "geometry": [
            _panel([0.4, 0.4, 0.02], [0, 0, 0.01]),
            _panel([0.02, 0.4, 0.32], [-0.19, 0, 0.17]),
            _panel([0.02, 0.4, 0.32], [0.19, 0, 0.17]),
            _panel([0.36, 0.02, 0.32], [0, 0.19, 0.17]),
            _panel([0.36, 0.38, 0.02], [0, -0.01, 0.17]),
            _panel([0.4, 0.4, 0.02], [0, 0, 0.34]),
        ],
        "surfaces": [
            {"name": "slot1", "type": "contain", "box": {"min": [-0.18, -0.2, 0.02], "max": [0.18, 0.18, 0.16]}},
            {"name": "slot2", "type": "contain", "box": {"min": [-0.18, -0.2, 0.18], "max": [0.18, 0.18, 0.33]}},
        ],
    }
    table = {
        "id": "table",
        "movable": False,
        "pose": {"xyz": [0, 0, 0.35]},
        "geometry": [{"type": "box", "size": [1.2, 1.0, 0.7]}],
    }
    objs = [table, dresser, drawer(1, 0.72, "closed"), drawer(2, 0.88, "opened")]
    objs += [cylinder("cup", (0.05, 0.195, 0.78)), cube("dice", (-0.1, -0.15, 0.74), 0.08)]
    return {"format": "cgplus-scene/1", "objects": objs}
