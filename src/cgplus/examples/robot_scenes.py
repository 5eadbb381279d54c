"""Robot-scale examples (scenarios.md, "Articulated and robot-scale scenarios").

The paper's scenes are sized for its kitchen, not for a gripper: plates
24-40 cm across, a wardrobe task spanning 1.7 m. These are sized for a
Franka Panda (0.855 m reach, 8 cm between the fingers):

- ``tabletop-panda``: a Panda on a table; three 4 cm blocks to stack, a can
  to put into an open shelf;
- ``stacking-panda``: the stacking generator's task with blocks the gripper
  takes (N blocks from 7 cm down to 3 cm into one tower);
- ``wardrobe-mobile``: the wardrobe task with gripper-sized objects, a
  mobile base with two stations in front of the two tables.
"""

from __future__ import annotations

import numpy as np

from ..utils import rng as make_rng
from ._docs import (
    GOAL_FORMAT,
    SCENE_FORMAT,
    box,
    box_top,
    contain,
    cylinder,
    cylinder_top,
    num,
    panel_container,
    table_object,
)
from ._docs import scene_object as obj

PANDA_HOME = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
TABLE_TOP = 0.4
LIFT = 0.001
"""The robot's base stands this far above its support (touching, not sinking into it)."""


def panda(bases: list[tuple[float, float, float, float]]) -> dict:
    """A Franka Panda from ``pybullet_data`` at stations ``(x, y, z, yaw)``."""
    out = []
    for x, y, z, yaw in bases:
        b = {"xyz": [num(x), num(y), num(z + LIFT)]}
        if yaw:
            b["quat"] = [0.0, 0.0, num(np.sin(yaw / 2)), num(np.cos(yaw / 2))]
        out.append(b)
    return {
        "urdf": "franka_panda/panda.urdf",
        "bases": out,
        "tool_link": "panda_hand",
        "gripper": {"max_width": 0.08, "depth": 0.11},
        "home": list(PANDA_HOME),
    }


def _block(oid: str, s: float, xy, parent: str = "table", z0: float = TABLE_TOP, yaw: float = 0.0) -> dict:
    return obj(
        oid,
        "block",
        parent=parent,
        surface="top",
        xyz=(xy[0], xy[1], z0 + s / 2),
        yaw=yaw,
        geometry=[box((s, s, s))],
        surfaces=[box_top((s, s, s))],
    )


def _fixed_container(oid: str, cls: str, xy, yaw: float, size, geom, lo, hi, **extra) -> dict:
    """A fixture standing on the table: an interior ``inside`` and a top to put things on."""
    return obj(
        oid,
        cls,
        parent="table",
        surface="top",
        xyz=(xy[0], xy[1], TABLE_TOP + size[2] / 2),
        yaw=yaw,
        geometry=geom,
        surfaces=[contain("inside", lo, hi), box_top(size)],
        movable=False,
        **extra,
    )


def _shelf(oid: str, xy, yaw: float) -> dict:
    size = (0.34, 0.2, 0.26)
    geom, lo, hi = panel_container(size, wall=0.015, back=0.015, bottom=0.02, top=0.02)
    return _fixed_container(oid, "shelf", xy, yaw, size, geom, lo, hi)


def _cabinet(oid: str, xy, yaw: float) -> dict:
    """A small cabinet with a hinged door on its front (-y face), opening outwards by 0.9 rad."""
    size = (0.3, 0.26, 0.3)
    wall, front = 0.015, 0.015
    geom, lo, hi = panel_container(size, wall=wall, back=0.015, bottom=0.02, top=0.02, front=front)
    door = len(geom) - 1  # the front panel
    inner_x = size[0] - 2 * wall
    return _fixed_container(
        oid,
        "cabinet",
        xy,
        yaw,
        size,
        geom,
        lo,
        hi,
        status="closed",
        joint={
            "type": "revolute",
            "part": [door],
            "axis": [0.0, 0.0, 1.0],
            "origin": [num(-inner_x / 2), num(-size[1] / 2), 0.0],
            "opened": -0.9,
            "handle": {"xyz": [num(inner_x / 2 - 0.03), num(-size[1] / 2 - 0.012), 0.0]},
        },
    )


def tabletop_panda() -> tuple[dict, dict]:
    """A Panda at a table: stack three blocks, put the can into the shelf, open the cabinet's hinged door."""
    table = (1.1, 1.2, TABLE_TOP)
    objects = [
        table_object(table, "table", (0.3, 0.0)),
        _block("red", 0.045, (0.52, -0.15)),
        _block("green", 0.04, (0.28, 0.05), yaw=0.4),
        _block("blue", 0.035, (0.4, -0.05)),
        obj(
            "can",
            "can",
            parent="table",
            surface="top",
            xyz=(0.12, 0.25, TABLE_TOP + 0.05),
            geometry=[cylinder(0.03, 0.1)],
            surfaces=[cylinder_top(0.03, 0.1)],
        ),
        # open fronts turned towards the robot's base
        _shelf("shelf", (0.42, 0.3), np.arctan2(0.3, 0.57) - np.pi / 2),
        _cabinet("cabinet", (0.35, -0.45), np.arctan2(-0.45, 0.5) - np.pi / 2),
    ]
    scene = {
        "format": SCENE_FORMAT,
        "name": "tabletop-panda",
        "description": "A Franka Panda at a table: stack the blocks, put the can into the shelf, open the cabinet door.",
        "swap": ["table"],
        "objects": objects,
        "robot": panda([(-0.15, 0.0, TABLE_TOP, 0.0)]),
    }
    goal = {
        "format": GOAL_FORMAT,
        "relations": [
            {"object": "green", "on": "red"},
            {"object": "blue", "on": "green"},
            {"object": "can", "in": "shelf"},
        ],
        "status": {"cabinet": "opened"},
    }
    return scene, goal


def stacking_panda(n: int = 4, seed: int = 0) -> tuple[dict, dict]:
    """``n`` blocks (7 cm down to 3 cm) scattered on a table in front of a Panda, to stack largest first."""
    if n < 1 or n > 12:
        raise ValueError(f"n must be between 1 and 12 for stacking-panda, got {n}")
    rng = make_rng(seed)
    sizes = np.linspace(0.07, 0.03, n) if n > 1 else np.array([0.05])
    table = (1.1, 1.2, TABLE_TOP)
    objects = [table_object(table, "table", (0.3, 0.0))]
    placed: list[tuple[float, float, float]] = []
    order = rng.permutation(n)
    for k in order:
        s = float(sizes[k])
        for _ in range(500):
            r, th = rng.uniform(0.35, 0.65), rng.uniform(-1.0, 1.0)
            x, y = -0.15 + r * np.cos(th), r * np.sin(th)
            if all(np.hypot(x - px, y - py) > (s + ps) * 0.75 + 0.07 for px, py, ps in placed):
                break
        placed.append((x, y, s))
        objects.append(_block(f"b{k}", s, (x, y), yaw=float(rng.uniform(-0.5, 0.5))))
    scene = {
        "format": SCENE_FORMAT,
        "name": f"stacking-panda-{n}",
        "description": f"{n} blocks in front of a Franka Panda, to stack in one tower, largest at the bottom.",
        "swap": ["table"],
        "objects": objects,
        "robot": panda([(-0.15, 0.0, TABLE_TOP, 0.0)]),
    }
    goal = {"format": GOAL_FORMAT, "relations": [{"object": f"b{k}", "on": f"b{k - 1}"} for k in range(1, n)]}
    return scene, goal


def wardrobe_mobile() -> tuple[dict, dict]:
    """The wardrobe task at gripper scale with a mobile Panda (two base stations).

    A cup, a bottle and a box stand on a table; a low wardrobe (a closed
    container, its door symbolic) stands on a second table 1.1 m away, too far
    for one station: the robot picks at the first station and carries each
    object over to the second, going home in between (motion.md: moving
    between stations is not planned). Goal: everything in the wardrobe, the
    wardrobe closed.
    """
    table = (0.6, 0.8, TABLE_TOP)
    size = (0.62, 0.26, 0.4)
    geom, lo, hi = panel_container(size, wall=0.015, back=0.015, bottom=0.02, top=0.02)
    objects = [
        table_object(table, "table", (0.45, 0.0)),
        table_object(table, "side_table", (0.45, 1.1)),
        obj(
            "wardrobe",
            "wardrobe",
            parent="side_table",
            surface="top",
            xyz=(0.5, 1.1, TABLE_TOP + size[2] / 2),
            # its open front (-y face) turned towards the second station at x = 0: yaw -90 degrees
            yaw=-np.pi / 2,
            geometry=geom,
            surfaces=[contain("inside", lo, hi), box_top(size)],
            movable=False,
            status="closed",
        ),
        obj(
            "cup",
            "cup",
            parent="table",
            surface="top",
            xyz=(0.4, -0.15, TABLE_TOP + 0.06),
            geometry=[cylinder(0.03, 0.12)],
            surfaces=[],
        ),
        obj(
            "bottle",
            "bottle",
            parent="table",
            surface="top",
            xyz=(0.45, 0.1, TABLE_TOP + 0.08),
            geometry=[cylinder(0.025, 0.16)],
            surfaces=[],
        ),
        obj(
            "purple_box",
            "box",
            parent="table",
            surface="top",
            xyz=(0.35, 0.25, TABLE_TOP + 0.06),
            geometry=[box((0.05, 0.05, 0.12))],
            surfaces=[box_top((0.05, 0.05, 0.12))],
        ),
    ]
    scene = {
        "format": SCENE_FORMAT,
        "name": "wardrobe-mobile",
        "description": "The wardrobe task for a mobile Panda: three objects from one table into a wardrobe on another.",
        "swap": ["table", "side_table"],
        "objects": objects,
        "robot": panda([(0.0, 0.0, TABLE_TOP - 0.0, 0.0), (0.0, 1.1, TABLE_TOP, 0.0)]),
    }
    goal = {
        "format": GOAL_FORMAT,
        "relations": [{"object": o, "in": "wardrobe"} for o in ("cup", "bottle", "purple_box")],
        "status": {"wardrobe": "closed"},
    }
    return scene, goal
