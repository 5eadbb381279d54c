"""The fixed scenarios: the paper's four and ``door-blocked``, built from their dimensions.

These functions are the source of the stored files ``data/NAME.scene.json``
and ``data/NAME.goal.json`` that :func:`cgplus.examples.get_example` reads;
run ``python -m cgplus.examples.scenarios`` to write them again after a
change (a test checks that the files and the builders agree).

Conventions shared by all: metres, z up; every container's object frame
is the centre of its outer box and its front is the -y face, closed by a
hinged door (motion.md, ``joint``) that swings out, or slid out of, for the
wardrobe's drawer; every object names its ``parent`` and ``surface``; fixtures are
``movable: false``; the swap surface (paper IV) is the table.

What makes each scenario hard is stated in its docstring and in the scene's
``description``, and proven from the document geometry in
``tests/examples/test_scenarios.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._docs import (
    GOAL_FORMAT,
    SCENE_FORMAT,
    box,
    box_top,
    cone,
    contain,
    cylinder,
    cylinder_top,
    hinged_door,
    panel_container,
    rect_polygon,
    scene_object,
    sliding_drawer,
    support,
    table_object,
    to_json,
)

GAP = 0.005
"""Smallest clearance (m) left between separate objects in the initial scenes."""


def _scene(name: str, description: str, objects: list[dict]) -> dict:
    return {
        "format": SCENE_FORMAT,
        "name": name,
        "description": description,
        "swap": ["table"],
        "objects": objects,
    }


def _goal(relations: list[tuple[str, str, str]], status: dict[str, str]) -> dict:
    doc: dict = {
        "format": GOAL_FORMAT,
        "relations": [{"object": o, kind: t} for o, kind, t in relations],
    }
    if status:
        doc["status"] = dict(status)
    return doc


# --------------------------------------------------------------------------
# wardrobe (paper V-B, Fig. 5)

WARDROBE_DESCRIPTION = (
    "Paper V-B (Fig. 5). Put cup, bottle and purple_box from the table into the drawer, "
    "which stands in the cabinet, which stands in the wardrobe; all three start and end "
    "closed. brown_box and cylinder already stand in the drawer and must stay in it. "
    "Drawer interior 0.42 x 0.42 x 0.28 (walls: sides 0.065, front 0.05, back 0.03, floor "
    "0.02; the cabinet's shelf 1 cm above the rim keeps contents below the rim). "
    "(1) The bottle (r 0.05, h 0.40) is taller than the interior (0.40 > 0.28) but lying "
    "flat it fits (0.10 < 0.28, 0.40 < 0.42): it must be laid flat. "
    "(2) The purple box (0.1 x 0.3 x 0.3) fits only lying on a 0.3 x 0.3 face (0.3 > 0.28). "
    "(3) Lying flat, the purple box's inscribed disc (r 0.15) covers the point 0.16, 0.21 "
    "of the floor (from its front left corner) wherever it is put, and the brown box "
    "stands over that point: the brown box must be moved aside. "
    "(4) The smallest footprints of the five objects (0.09 + 0.02 + 0.02 + 0.04 + 0.0113 "
    "= 0.1813 m2) exceed the floor (0.1764 m2): something must stand on something; the "
    "paper's plan puts the cup and the cylinder on the lying purple box, whose top holds "
    "both side by side under the rim (0.1 + 0.12 < 0.28)."
)

# Demo sizes (scenarios.md).
WARDROBE_OUTER = (1.5, 0.7, 1.9)
CABINET_OUTER = (0.66, 0.62, 0.91)
DRAWER_OUTER = (0.55, 0.5, 0.3)
PURPLE_BOX = (0.1, 0.3, 0.3)
BROWN_BOX = (0.1, 0.2, 0.2)
CYLINDER_R, CYLINDER_H = 0.1, 0.1
WARDROBE_TABLE = (0.8, 1.2, 0.8)
# Our choices: thick drawer walls make the floor 0.42 x 0.42, a large cup and a
# long bottle make the five footprints exceed it (see the description).
DRAWER_WALL, DRAWER_FRONT, DRAWER_BACK, DRAWER_FLOOR = 0.065, 0.05, 0.03, 0.02
CUP_R, CUP_H = 0.06, 0.12
BOTTLE_R, BOTTLE_H = 0.05, 0.40
PANEL = 0.02  # wardrobe and cabinet panels
DRAWER_TRAVEL = 0.45  # the authors' demo slides the drawer out this far


def wardrobe() -> tuple[dict, dict]:
    """The nested-container rearrangement of paper section V-B (Fig. 5).

    The drawer stands in the cabinet's lower compartment, the cabinet in the
    wardrobe; all three are closed, so the plan must open wardrobe, cabinet,
    drawer in that order and close them in the reverse order (paper IV-B,
    accessibility). The drawer's dimensions force the rearrangement of the
    paper's plan; the scene's ``description`` gives the arithmetic.

    Returns
    -------
    scene, goal : dict
        ``cgplus-scene/1`` and ``cgplus-goal/1`` documents.
    """
    # Wardrobe on the ground, centred at the origin; its door is hinged on the left.
    w_geom, w_lo, w_hi = panel_container(WARDROBE_OUTER, wall=PANEL, back=PANEL, bottom=PANEL, top=PANEL)
    w_door, w_joint = hinged_door(WARDROBE_OUTER, PANEL, hinge="-x")
    w_joint = {**w_joint, "part": [len(w_geom)]}
    w_geom = [*w_geom, w_door]
    w_pos = np.array([0.0, 0.0, WARDROBE_OUTER[2] / 2.0])

    # Cabinet on the wardrobe floor against its left wall (1 cm away), turned a
    # quarter turn so that its front faces +x, into the wardrobe's free side:
    # its door (hinged at the back) and its drawer (sliding out 0.45 m) then
    # stay inside the wardrobe when opened. A shelf 1 cm above the drawer's rim
    # closes its lower compartment.
    c_geom, c_lo, c_hi = panel_container(
        CABINET_OUTER,
        wall=PANEL,
        back=PANEL,
        bottom=PANEL,
        top=PANEL,
        interior_height=DRAWER_OUTER[2] + 0.01,
    )
    turn = np.pi / 2.0
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # the quarter turn about z
    c_pos = w_pos + np.array(
        [
            w_lo[0] + 0.01 + CABINET_OUTER[1] / 2.0,
            (w_lo[1] + w_hi[1]) / 2.0,
            w_lo[2] + CABINET_OUTER[2] / 2.0,
        ]
    )
    c_door, c_joint = hinged_door(CABINET_OUTER, PANEL, hinge="+x")
    c_joint = {**c_joint, "part": [len(c_geom)]}
    c_geom = [*c_geom, c_door]

    # Drawer (open top) on the cabinet floor, centred left-right, its front
    # 5 mm behind the cabinet's opening; it slides out 0.45 m with its load.
    d_geom, d_lo, d_hi = panel_container(
        DRAWER_OUTER,
        wall=DRAWER_WALL,
        back=DRAWER_BACK,
        bottom=DRAWER_FLOOR,
        front=DRAWER_FRONT,
    )
    d_pos = c_pos + R @ np.array([0.0, c_lo[1] + GAP + DRAWER_OUTER[1] / 2.0, c_lo[2] + DRAWER_OUTER[2] / 2.0])

    def in_drawer(x: float, y: float, z: float) -> np.ndarray:
        """World point at ``(x, y, z)`` from the drawer's free interior corner (its front left, on the floor)."""
        return d_pos + R @ (d_lo + np.array([x, y, z]))

    table_xy = (1.35, 0.0)
    top_z = WARDROBE_TABLE[2]

    objects = [
        scene_object(
            "wardrobe",
            "wardrobe",
            parent="scene",
            surface="ground",
            xyz=w_pos,
            geometry=w_geom,
            surfaces=[contain("inside", w_lo, w_hi)],
            movable=False,
            status="closed",
            joint=w_joint,
        ),
        scene_object(
            "cabinet",
            "cabinet",
            parent="wardrobe",
            surface="inside",
            xyz=c_pos,
            yaw=turn,
            geometry=c_geom,
            surfaces=[contain("inside", c_lo, c_hi)],
            movable=False,
            status="closed",
            joint=c_joint,
        ),
        scene_object(
            "drawer",
            "drawer",
            parent="cabinet",
            surface="inside",
            xyz=d_pos,
            yaw=turn,
            geometry=d_geom,
            surfaces=[contain("inside", d_lo, d_hi)],
            movable=False,
            status="closed",
            joint=sliding_drawer(DRAWER_TRAVEL, (0.0, -DRAWER_OUTER[1] / 2.0 - 0.01, 0.0)),
        ),
        # Standing upright in the middle of the floor: in the way of the purple box.
        scene_object(
            "brown_box",
            "box",
            parent="drawer",
            surface="inside",
            xyz=in_drawer(0.13, 0.21, BROWN_BOX[2] / 2.0),
            yaw=turn,
            geometry=[box(BROWN_BOX)],
            surfaces=[box_top(BROWN_BOX)],
        ),
        scene_object(
            "cylinder",
            "cylinder",
            parent="drawer",
            surface="inside",
            xyz=in_drawer(0.31, 0.305, CYLINDER_H / 2.0),
            yaw=turn,
            geometry=[cylinder(CYLINDER_R, CYLINDER_H)],
            surfaces=[cylinder_top(CYLINDER_R, CYLINDER_H)],
        ),
        table_object(WARDROBE_TABLE, "table", table_xy),
        scene_object(
            "cup",
            "cup",
            parent="table",
            surface="top",
            xyz=(1.2, -0.35, top_z + CUP_H / 2.0),
            geometry=[cylinder(CUP_R, CUP_H)],
            surfaces=[],  # a cup is hollow: nothing stands on it
        ),
        scene_object(
            "bottle",
            "bottle",
            parent="table",
            surface="top",
            xyz=(1.2, 0.0, top_z + BOTTLE_H / 2.0),
            geometry=[cylinder(BOTTLE_R, BOTTLE_H)],
            surfaces=[],
        ),
        # "auto": once laid on its side, the face that supports the cup and the
        # cylinder is one of the box's side faces, which only "auto" offers (an
        # explicit support surface is always the object's own +z face).
        scene_object(
            "purple_box",
            "box",
            parent="table",
            surface="top",
            xyz=(1.5, 0.25, top_z + PURPLE_BOX[2] / 2.0),
            geometry=[box(PURPLE_BOX)],
            surfaces="auto",
        ),
    ]
    goal = _goal(
        [(o, "in", "drawer") for o in ("cup", "bottle", "purple_box", "brown_box", "cylinder")],
        {"drawer": "closed", "cabinet": "closed", "wardrobe": "closed"},
    )
    return _scene("wardrobe", WARDROBE_DESCRIPTION, objects), goal


# --------------------------------------------------------------------------
# two-boxes-cabinet (paper V-C, Fig. 6)

TWO_BOXES_DESCRIPTION = (
    "Paper V-C (Fig. 6), the physical experiment. Put large_box and small_box in "
    "cabinet_2, which starts and ends closed. Interior 0.27 x 0.28 x 0.19. Standing on a "
    "side face neither box fits in height (0.24 and 0.20 > 0.19), so both lie flat: "
    "footprints 0.24 x 0.24 and 0.20 x 0.20, whose areas (0.0976 m2) exceed the floor "
    "(0.0756 m2): they cannot stand side by side. Stacked they fit (0.09 + 0.07 = "
    "0.16 <= 0.19): open, place the large box, the small one on it, close."
)

TB_TABLE = (1.2, 0.8, 0.75)
TB_CABINET = (0.31, 0.30, 0.23)  # panels 0.02: interior 0.27 x 0.28 x 0.19
TB_LARGE = (0.24, 0.24, 0.09)
TB_SMALL = (0.20, 0.20, 0.07)


def _closed_cabinet(obj_id: str, outer: tuple, xy: tuple, table_top: float, status: str = "closed") -> dict:
    """A fixture cabinet standing on the table, its door hinged on the right (closed).

    It offers its interior only: ``in`` means "has the cabinet as an
    ancestor" (formats.md), so a support surface on its roof would let a goal
    be met by putting things on the cabinet instead of in it.
    """
    geom, lo, hi = panel_container(outer, wall=PANEL, back=PANEL, bottom=PANEL, top=PANEL)
    door, joint = hinged_door(outer, PANEL, hinge="+x")
    joint = {**joint, "part": [len(geom)]}
    geom = [*geom, door]
    return scene_object(
        obj_id,
        "cabinet",
        parent="table",
        surface="top",
        xyz=(xy[0], xy[1], table_top + outer[2] / 2.0),
        geometry=geom,
        surfaces=[contain("inside", lo, hi)],
        movable=False,
        status=status,
        joint=joint,
    )


def two_boxes_cabinet() -> tuple[dict, dict]:
    """Two boxes into the second of two closed cabinets (paper V-C, Fig. 6).

    The second cabinet's interior holds one box footprint only; the plan
    must stack the smaller box on the larger one between ``open`` and
    ``close`` (paper IV-B).

    Returns
    -------
    scene, goal : dict
        ``cgplus-scene/1`` and ``cgplus-goal/1`` documents.
    """
    top = TB_TABLE[2]
    objects = [
        table_object(TB_TABLE, "table", (0.0, 0.0)),
        _closed_cabinet("cabinet_1", TB_CABINET, (-0.05, 0.2), top),
        _closed_cabinet("cabinet_2", TB_CABINET, (0.33, 0.2), top),
        scene_object(
            "large_box",
            "box",
            parent="table",
            surface="top",
            xyz=(-0.4, -0.15, top + TB_LARGE[2] / 2.0),
            geometry=[box(TB_LARGE)],
            surfaces=[box_top(TB_LARGE)],
        ),
        scene_object(
            "small_box",
            "box",
            parent="table",
            surface="top",
            xyz=(-0.05, -0.2, top + TB_SMALL[2] / 2.0),
            geometry=[box(TB_SMALL)],
            surfaces=[box_top(TB_SMALL)],
        ),
    ]
    goal = _goal(
        [("large_box", "in", "cabinet_2"), ("small_box", "in", "cabinet_2")],
        {"cabinet_2": "closed"},
    )
    return _scene("two-boxes-cabinet", TWO_BOXES_DESCRIPTION, objects), goal


# --------------------------------------------------------------------------
# motivation (paper Fig. 1)

MOTIVATION_DESCRIPTION = (
    "Paper Fig. 1. Put the box and the cylinder in the cabinet, whose door is closed and "
    "must be closed at the end. Interior 0.25 x 0.30 x 0.195. The box (0.22 x 0.22 x 0.08) "
    "fits only lying flat (0.22 > 0.195) and the cylinder (r 0.1, h 0.1) only upright "
    "(lying it is 0.2 > 0.195 tall). Side by side their footprints (0.0484 + 0.0314 = "
    "0.0798 m2) exceed the floor (0.075 m2); stacked they fit (0.08 + 0.10 = 0.18 <= 0.195)."
)

MOT_TABLE = (1.2, 0.8, 0.75)
MOT_CABINET = (0.29, 0.32, 0.235)  # panels 0.02: interior 0.25 x 0.30 x 0.195
MOT_BOX = (0.22, 0.22, 0.08)
MOT_CYL_R, MOT_CYL_H = 0.1, 0.1


def motivation() -> tuple[dict, dict]:
    """A box and a cylinder into a narrow closed cabinet (paper Fig. 1).

    The only valid goal configurations put one object on the other, and the
    door must be opened before and closed after (paper I, the two problems of
    goal configuration and temporal dependency).

    Returns
    -------
    scene, goal : dict
        ``cgplus-scene/1`` and ``cgplus-goal/1`` documents.
    """
    top = MOT_TABLE[2]
    objects = [
        table_object(MOT_TABLE, "table", (0.0, 0.0)),
        _closed_cabinet("cabinet", MOT_CABINET, (0.3, 0.18), top),
        scene_object(
            "box",
            "box",
            parent="table",
            surface="top",
            xyz=(-0.35, -0.1, top + MOT_BOX[2] / 2.0),
            geometry=[box(MOT_BOX)],
            surfaces=[box_top(MOT_BOX)],
        ),
        scene_object(
            "cylinder",
            "cylinder",
            parent="table",
            surface="top",
            xyz=(-0.05, -0.15, top + MOT_CYL_H / 2.0),
            geometry=[cylinder(MOT_CYL_R, MOT_CYL_H)],
            surfaces=[cylinder_top(MOT_CYL_R, MOT_CYL_H)],
        ),
    ]
    goal = _goal([("box", "in", "cabinet"), ("cylinder", "in", "cabinet")], {"cabinet": "closed"})
    return _scene("motivation", MOTIVATION_DESCRIPTION, objects), goal


# --------------------------------------------------------------------------
# four-objects (paper Fig. 3)

FOUR_OBJECTS_DESCRIPTION = (
    "Paper Fig. 3. Put the box, the disk and the two cones above the pedestal. The box and "
    "the disk offer every planar face ('auto': the box's six faces, the disk's two caps), "
    "the cones nothing. The pedestal's top is 0.05 x 0.05 (diagonal 0.0707), so it holds "
    "one object at a time: two objects standing on it have their centres of mass over it "
    "(R4), at most 0.0727 apart, but 1.5 cm above the top a cone's section holds a disc "
    "of radius 0.0525 around its centre, the box's 0.06, the disk's 0.03 even on its rim, "
    "so they would need 0.0825 - 0.001 (R6): the others must be stacked. The disk (r 0.17) "
    "holds the box and one cone side by side and the box holds the other cone: the tower "
    "of the figure. The top is smaller than the disk on purpose: the disk overhangs it "
    "like a cake stand; a top large enough to contain the disk would also hold the box and "
    "a cone side by side, since the disk does. (The argument is about objects carrying "
    "nothing; a heavy load far off an object's centre can counterweight an overhang.)"
)

FO_TABLE = (1.2, 0.8, 0.75)
FO_BOX = (0.14, 0.12, 0.12)
FO_DISK_R, FO_DISK_H = 0.17, 0.06
FO_CONE_R, FO_CONE_H = 0.06, 0.12
FO_PEDESTAL_TOP = 0.05  # side of the square top
FO_PEDESTAL_H = 0.15
FO_PEDESTAL_BASE = (0.16, 0.16, 0.02)


def four_objects() -> tuple[dict, dict]:
    """Four objects above a pedestal that holds one footprint (paper Fig. 3).

    The genetic structure search (paper III-A) must find the tower of the
    figure and the pose optimiser (III-B, Alg. 1) must separate the box and
    the cone that share the disk.

    Returns
    -------
    scene, goal : dict
        ``cgplus-scene/1`` and ``cgplus-goal/1`` documents.
    """
    top = FO_TABLE[2]
    column_h = FO_PEDESTAL_H - FO_PEDESTAL_BASE[2]
    # The pedestal's frame is at the centre of its foot, on the table.
    pedestal = scene_object(
        "pedestal",
        "pedestal",
        parent="table",
        surface="top",
        xyz=(0.3, 0.0, top),
        geometry=[
            box(FO_PEDESTAL_BASE, (0.0, 0.0, FO_PEDESTAL_BASE[2] / 2.0)),
            box(
                (FO_PEDESTAL_TOP, FO_PEDESTAL_TOP, column_h),
                (0.0, 0.0, FO_PEDESTAL_BASE[2] + column_h / 2.0),
            ),
        ],
        surfaces=[support("top", FO_PEDESTAL_H, rect_polygon(FO_PEDESTAL_TOP, FO_PEDESTAL_TOP))],
        movable=False,
    )
    objects = [
        table_object(FO_TABLE, "table", (0.0, 0.0)),
        pedestal,
        scene_object(
            "box",
            "box",
            parent="table",
            surface="top",
            xyz=(-0.4, -0.2, top + FO_BOX[2] / 2.0),
            geometry=[box(FO_BOX)],
            surfaces="auto",
        ),
        scene_object(
            "disk",
            "disk",
            parent="table",
            surface="top",
            xyz=(-0.35, 0.18, top + FO_DISK_H / 2.0),
            geometry=[cylinder(FO_DISK_R, FO_DISK_H)],
            surfaces="auto",
        ),
        scene_object(
            "cone_1",
            "cone",
            parent="table",
            surface="top",
            xyz=(-0.1, -0.22, top + FO_CONE_H / 2.0),
            geometry=[cone(FO_CONE_R, FO_CONE_H)],
            surfaces=[],
        ),
        scene_object(
            "cone_2",
            "cone",
            parent="table",
            surface="top",
            xyz=(-0.05, 0.15, top + FO_CONE_H / 2.0),
            geometry=[cone(FO_CONE_R, FO_CONE_H)],
            surfaces=[],
        ),
    ]
    goal = _goal([(o, "above", "pedestal") for o in ("box", "disk", "cone_1", "cone_2")], {})
    return _scene("four-objects", FOUR_OBJECTS_DESCRIPTION, objects), goal


# --------------------------------------------------------------------------
# door-blocked (motion.md, articulated containers)

DOOR_BLOCKED_DESCRIPTION = (
    "A cabinet with a hinged door stands on a table; put the cup in it, door closed at the "
    "end. The door (0.30 wide, hinged on the right edge of the front, on a vertical axis) "
    "swings out over a quarter disc of radius 0.30 in front of the cabinet, and the box "
    "stands inside that disc (its far corner 0.24 from the hinge): opening the door would "
    "push it, so the box must be moved out of the swing first and may come back only once "
    "the door is shut."
)

DB_TABLE = (1.2, 0.8, 0.75)
DB_CABINET = (0.30, 0.30, 0.25)  # panels 0.02: interior 0.26 x 0.28 x 0.21
DB_BOX = (0.1, 0.1, 0.1)
DB_CUP_R, DB_CUP_H = 0.04, 0.1


def door_blocked() -> tuple[dict, dict]:
    """A box standing in the swing of the cabinet's door (motion.md, ``joint``; R6 over the sweep).

    The task planner must clear the door's sweep before ``open`` (paper IV-B's
    spatial feasibility, extended to the sweep): the box goes to the swap
    surface first, and returns once the door is closed.

    Returns
    -------
    scene, goal : dict
        ``cgplus-scene/1`` and ``cgplus-goal/1`` documents.
    """
    top = DB_TABLE[2]
    objects = [
        table_object(DB_TABLE, "table", (0.0, 0.0)),
        _closed_cabinet("cabinet", DB_CABINET, (0.1, 0.2), top),
        scene_object(
            "box",
            "box",
            parent="table",
            surface="top",
            xyz=(0.12, -0.08, top + DB_BOX[2] / 2.0),
            geometry=[box(DB_BOX)],
            surfaces=[box_top(DB_BOX)],
        ),
        scene_object(
            "cup",
            "cup",
            parent="table",
            surface="top",
            xyz=(-0.35, -0.1, top + DB_CUP_H / 2.0),
            geometry=[cylinder(DB_CUP_R, DB_CUP_H)],
            surfaces=[],
        ),
    ]
    goal = _goal([("cup", "in", "cabinet")], {"cabinet": "closed"})
    return _scene("door-blocked", DOOR_BLOCKED_DESCRIPTION, objects), goal


# --------------------------------------------------------------------------

BUILDERS = {
    "wardrobe": wardrobe,
    "two-boxes-cabinet": two_boxes_cabinet,
    "motivation": motivation,
    "four-objects": four_objects,
    "door-blocked": door_blocked,
}
"""Builder of each fixed scenario, by example name."""

DATA_DIR = Path(__file__).with_name("data")


def dumps(doc: dict) -> str:
    """The stored text of a document: indented JSON, numeric lists on one line."""
    return to_json(doc) + "\n"


def write_data(directory: Path = DATA_DIR) -> list[Path]:
    """Write ``NAME.scene.json`` and ``NAME.goal.json`` of every fixed scenario.

    Parameters
    ----------
    directory : pathlib.Path
        Target folder (default: the package's ``data`` folder).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, build in BUILDERS.items():
        scene, goal = build()
        for kind, doc in (("scene", scene), ("goal", goal)):
            path = directory / f"{name}.{kind}.json"
            path.write_text(dumps(doc), encoding="utf-8")
            written.append(path)
    return written


if __name__ == "__main__":  # pragma: no cover - maintenance entry point
    for p in write_data():
        print(p)
