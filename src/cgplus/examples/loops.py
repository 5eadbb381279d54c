"""Problems that need the levels to talk, seeded and solvable by construction.

Each generator returns a scene and a goal document (formats.md, motion.md)
with one of the shapes that a single pass of goal synthesis then task
planning gets wrong:

- :func:`nested_lunchbox`: a container that must end opened stands in a
  closed cabinet that must end closed (R3), so it has to leave the cabinet;
- :func:`blocked_door`: an object stands where a door that must end opened
  comes to rest, so it has to move to a new spot (not aside and back);
- :func:`swing_spot`: the only free spot on a table lies in the swing of a
  door the plan opens and closes, so the place is ordered after the close.

Every size and position is drawn from ``seed`` within ranges that keep the
property and a plan (written in each docstring); the tests prove the
property from the geometry.
"""

from __future__ import annotations

import copy

from ..utils import rng as make_rng
from ._docs import GOAL_FORMAT, SCENE_FORMAT
from .articulated import CABINET, TABLE, _panel, cube, cylinder

_CAB_Z = 0.4
"""Height of the table top where the cabinets stand (m)."""


def _closed_box(oid: str, xyz, inner, status: str | None, wall: float = 0.01) -> dict:
    """A movable open-top box of interior ``inner`` (x, y, z) with a contain surface; a status makes it a lunchbox."""
    ix, iy, iz = inner
    sx, sy, sz = ix + 2 * wall, iy + 2 * wall, iz + wall
    geom = [
        _panel([sx, sy, wall], [0, 0, -sz / 2 + wall / 2]),
        _panel([wall, sy, sz - wall], [-sx / 2 + wall / 2, 0, wall / 2]),
        _panel([wall, sy, sz - wall], [sx / 2 - wall / 2, 0, wall / 2]),
        _panel([ix, wall, sz - wall], [0, -sy / 2 + wall / 2, wall / 2]),
        _panel([ix, wall, sz - wall], [0, sy / 2 - wall / 2, wall / 2]),
    ]
    box = {"min": [-ix / 2, -iy / 2, -sz / 2 + wall], "max": [ix / 2, iy / 2, sz / 2]}
    out = {
        "id": oid,
        "pose": {"xyz": list(xyz)},
        "geometry": geom,
        "surfaces": [{"name": "in", "type": "contain", "box": box}],
    }
    if status is not None:
        out["status"] = status
    return out, sz


def nested_lunchbox(seed: int = 0) -> tuple[dict, dict]:
    """A plate goes in a lunchbox that must end opened; the lunchbox stands in a closed cabinet that ends closed.

    Solvable by construction: the table has room for the lunchbox beside the
    cabinet (the cabinet takes at most 0.45 m of a 1.4 m table), the plate
    fits the lunchbox's interior, and the plan opens the cabinet and the
    lunchbox, takes the lunchbox out onto the table, puts the plate in it and
    closes the cabinet. Impossible in the cabinet: closing it needs the
    lunchbox closed (R3), opening the lunchbox needs the cabinet opened.
    """
    g = make_rng(seed)
    side = float(g.uniform(0.36, 0.45))
    half = side / 2
    wall = 0.02
    cx = float(g.uniform(0.05, 0.4))
    cab = {
        "id": "cab45",
        "movable": False,
        "status": "closed",
        "pose": {"xyz": [cx, 0.0, _CAB_Z]},
        "geometry": [
            _panel([side, side, wall], [0, 0, wall / 2]),
            _panel([side, wall, 0.4], [0, half - wall / 2, 0.2]),
            _panel([wall, side, 0.4], [-half + wall / 2, 0, 0.2]),
            _panel([side, wall, 0.4], [0, -half + wall / 2, 0.2]),
            _panel([side, side, wall], [0, 0, 0.4 - wall / 2]),
            _panel([wall, side, 0.4], [half - wall / 2, 0, 0.2]),
        ],
        "surfaces": [
            {
                "name": "inside",
                "type": "contain",
                "box": {"min": [-half + wall, -half + wall, wall], "max": [half - wall, half - wall, 0.4 - wall]},
            }
        ],
    }
    inner = (float(g.uniform(0.16, 0.22)), float(g.uniform(0.12, 0.16)), float(g.uniform(0.06, 0.09)))
    lunch, h = _closed_box("lunchbox", [cx, 0.0, 0.0], inner, "closed")
    lunch["pose"]["xyz"][2] = _CAB_Z + wall + h / 2
    r = float(g.uniform(0.03, min(inner[:2]) / 2 - 0.01))
    plate = cylinder("plate", (float(g.uniform(-0.6, -0.3)), float(g.uniform(-0.3, 0.3)), _CAB_Z + 0.01), r=r, h=0.02)
    scene = {
        "format": SCENE_FORMAT,
        "name": f"nested-lunchbox-{seed}",
        "objects": [copy.deepcopy(TABLE), cab, lunch, plate],
    }
    goal = {
        "format": GOAL_FORMAT,
        "relations": [{"object": "plate", "in": "lunchbox"}],
        "status": {"lunchbox": "opened"},
    }
    return scene, goal


def blocked_door(seed: int = 0) -> tuple[dict, dict]:
    """A cup goes in a cabinet whose door must end opened; a kettle stands where the opened door comes to rest.

    The cabinet's door (on its +x face, hinged at its -y edge) opens a
    quarter turn onto the line ``y = -0.2`` from ``x = 0.22`` to ``0.62``;
    the kettle stands on that line. Solvable by construction: the 1.4 x 1.0 m
    table has free room away from the cabinet (which takes its middle 0.4 m),
    so the plan moves the kettle to a new spot, opens the door and puts the
    cup in (5 actions). Putting the kettle back where it was is impossible
    (the opened door is there).
    """
    g = make_rng(seed)
    cab = copy.deepcopy(CABINET)
    r = float(g.uniform(0.03, 0.05))
    kx = float(g.uniform(0.3, 0.55))
    kettle = cylinder("kettle", (kx, -0.2 + float(g.uniform(-0.01, 0.01)), 0.45), r=r, h=0.1)
    cup = cylinder("cup", (float(g.uniform(-0.6, -0.3)), float(g.uniform(-0.3, 0.3)), 0.45))
    scene = {
        "format": SCENE_FORMAT,
        "name": f"blocked-door-{seed}",
        "objects": [copy.deepcopy(TABLE), cab, cup, kettle],
    }
    goal = {"format": GOAL_FORMAT, "relations": [{"object": "cup", "in": "cabinet"}], "status": {"cabinet": "opened"}}
    return scene, goal


def swing_spot(seed: int = 0) -> tuple[dict, dict]:
    """A box must go on a table whose only free spot lies in the swing of a door that is opened and closed.

    The table (0.65 x 0.4 m) holds the cabinet on its -x part; what is left,
    ``x`` from 0.23 to 0.45, lies within 0.4 m of the door's hinge, inside its
    swing (also for a box that overhangs the table's edges). The cup inside the cabinet must go to a side table, which holds
    the box: the plan opens the cabinet, takes the cup out, closes the
    cabinet and only then puts the box into the swing (the side table's
    box makes room for the cup first, or waits aside). Solvable by
    construction: the box (0.12 - 0.15 m) fits the free part of the table
    and the cup fits on the side table beside the box.
    """
    g = make_rng(seed)
    cab = copy.deepcopy(CABINET)
    table = copy.deepcopy(TABLE)
    table["geometry"] = [{"type": "box", "size": [0.65, 0.4, 0.4]}]
    table["pose"] = {"xyz": [0.125, 0.0, 0.2]}
    s = float(g.uniform(0.12, 0.15))
    side = {
        "id": "side",
        "movable": False,
        "pose": {"xyz": [-1.0, 0, 0.2]},
        "geometry": [{"type": "box", "size": [0.4, 0.4, 0.4]}],
    }
    objs = [table, cab, cylinder("cup", (float(g.uniform(-0.1, 0.1)), float(g.uniform(-0.1, 0.1)), 0.47)), side]
    objs.append(cube("box", (-1.0 + float(g.uniform(-0.05, 0.05)), float(g.uniform(-0.05, 0.05)), 0.4 + s / 2), s=s))
    scene = {"format": SCENE_FORMAT, "name": f"swing-spot-{seed}", "swap": ["side"], "objects": objs}
    goal = {"format": GOAL_FORMAT, "relations": [{"object": "box", "on": "table"}, {"object": "cup", "on": "side"}]}
    return scene, goal
