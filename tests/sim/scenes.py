"""Hand-built contact graphs for the simulation and drawing tests.

``table_scene``: a table (fixture, support surface ``top``) with two boxes on
it, ``a`` and ``b``, and a smaller box ``c`` stacked on ``b``.
``wardrobe_scene``: a wardrobe (fixture with a closed ``inside`` volume) with a
drawer (fixture, contain) in it, a cup and a cone in the drawer, a book on
the shelf, and a box on the wardrobe's top.
"""

from __future__ import annotations

import numpy as np

from cgplus.errors import Status
from cgplus.geometry import primitives as prim
from cgplus.geometry import transforms as tf
from cgplus.graph import ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, contain_surface, support_surface
from cgplus.problem import Action, Plan

DENSITY = 500.0


def movable(id, primitives, cls=None, surfaces="auto", com=None):
    primitives = tuple(primitives)
    mass = DENSITY * sum(p.volume for p in primitives)
    if com is None:
        com = sum(p.volume * tf.apply(p.frame, p.centroid[None])[0] for p in primitives) / sum(
            p.volume for p in primitives
        )
    surf = auto_surfaces(primitives) if surfaces == "auto" else surfaces
    return ObjectNode(id, cls or id, primitives, True, mass, np.asarray(com, float), tuple(surf))


def fixture(id, primitives, surfaces, cls=None, has_status=False):
    return ObjectNode(id, cls or id, tuple(primitives), False, 0.0, np.zeros(3), tuple(surfaces), has_status)


def at(x, y, z, yaw=0.0):
    return tf.translation([x, y, z]) @ tf.planar(0.0, 0.0, yaw)


TABLE_TOP = 0.75


def table_scene() -> ContactGraph:
    table = fixture(
        "table",
        [prim.box([1.2, 0.8, 0.75])],
        [support_surface("top", 0.375, [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]])],
    )
    a = movable("a", [prim.box([0.1, 0.1, 0.1])], cls="box")
    b = movable("b", [prim.box([0.12, 0.12, 0.1])], cls="box")
    c = movable("c", [prim.box([0.08, 0.08, 0.08])], cls="box")
    nodes = {n.id: n for n in (table, a, b, c)}
    parent = {"table": "scene", "a": "table", "b": "table", "c": "b"}
    surface = {"table": "ground", "a": "top", "b": "top", "c": "0:+z"}
    pose = {
        "table": at(0, 0, 0.375),
        "a": at(-0.3, 0, TABLE_TOP + 0.05),
        "b": at(0.3, 0, TABLE_TOP + 0.05),
        "c": at(0.3, 0, TABLE_TOP + 0.1 + 0.04),
    }
    return ContactGraph(nodes, parent, surface, pose, name="table")


def restack_plan(offset=0.0) -> Plan:
    """Pick ``c`` off ``b`` and put it on ``a``, its centre ``offset`` m along x from ``a``'s."""
    pose = at(-0.3 + offset, 0, TABLE_TOP + 0.1 + 0.04)
    return Plan(
        Status.SOLVED, [Action("pick", "c", source="b"), Action("place", "c", target="a", surface="0:+z", pose=pose)]
    )


def wardrobe_scene() -> ContactGraph:
    # a wardrobe open at the front (-y): back, sides, bottom, top and a shelf
    W, D, H, t = 0.8, 0.5, 1.4, 0.02
    wardrobe = fixture(
        "wardrobe",
        [
            prim.box([W, t, H], at(0, D / 2 - t / 2, H / 2)),  # back
            prim.box([t, D, H], at(-W / 2 + t / 2, 0, H / 2)),  # left
            prim.box([t, D, H], at(W / 2 - t / 2, 0, H / 2)),  # right
            prim.box([W, D, t], at(0, 0, t / 2)),  # bottom
            prim.box([W, D, t], at(0, 0, H - t / 2)),  # top
            prim.box([W - 2 * t, D - t, t], at(0, -t / 2, 0.9)),  # shelf
        ],
        [
            contain_surface("inside", [-W / 2 + t, -D / 2, t], [W / 2 - t, D / 2 - t, 0.9 - t / 2]),
            contain_surface("shelf", [-W / 2 + t, -D / 2, 0.9 + t / 2], [W / 2 - t, D / 2 - t, H - t]),
            support_surface("top", H, [[-W / 2, -D / 2], [W / 2, -D / 2], [W / 2, D / 2], [-W / 2, D / 2]]),
        ],
        has_status=True,
    )
    # a drawer (open box) standing on the wardrobe's floor
    dw, dd, dh = 0.5, 0.4, 0.2
    drawer = fixture(
        "drawer",
        [
            prim.box([dw, dd, t], at(0, 0, t / 2)),
            prim.box([dw, t, dh], at(0, -dd / 2 + t / 2, dh / 2)),
            prim.box([dw, t, dh], at(0, dd / 2 - t / 2, dh / 2)),
            prim.box([t, dd, dh], at(-dw / 2 + t / 2, 0, dh / 2)),
            prim.box([t, dd, dh], at(dw / 2 - t / 2, 0, dh / 2)),
        ],
        [contain_surface("inside", [-dw / 2 + t, -dd / 2 + t, t], [dw / 2 - t, dd / 2 - t, dh])],
        has_status=True,
    )
    cup = movable("cup", [prim.cylinder(0.04, 0.1)])
    cone = movable("cone", [prim.cone(0.05, 0.12)], surfaces=[])
    book = movable("book", [prim.box([0.2, 0.15, 0.04])])
    box = movable("box", [prim.box([0.25, 0.2, 0.15])])
    nodes = {n.id: n for n in (wardrobe, drawer, cup, cone, book, box)}
    parent = {
        "wardrobe": "scene",
        "drawer": "wardrobe",
        "cup": "drawer",
        "cone": "drawer",
        "book": "wardrobe",
        "box": "wardrobe",
    }
    surface = {
        "wardrobe": "ground",
        "drawer": "inside",
        "cup": "inside",
        "cone": "inside",
        "book": "shelf",
        "box": "top",
    }
    pose = {
        "wardrobe": at(0, 0, 0),
        "drawer": at(0, -0.02, t),
        "cup": at(-0.1, -0.02, 2 * t + 0.05),
        "cone": at(0.1, -0.02, 2 * t + 0.06),
        "book": at(0.1, -0.05, 0.9 + t / 2 + 0.02, 0.3),
        "box": at(-0.1, 0, H + 0.075),
    }
    return ContactGraph(
        nodes, parent, surface, pose, status={"wardrobe": "opened", "drawer": "closed"}, name="wardrobe"
    )


def wardrobe_plan() -> Plan:
    """Open the drawer, move the cup from it onto the shelf next to the book, close the drawer."""
    return Plan(
        Status.SOLVED,
        [
            Action("open", "drawer"),
            Action("pick", "cup", source="drawer"),
            Action("place", "cup", target="wardrobe", surface="shelf", pose=at(-0.2, -0.05, 0.9 + 0.01 + 0.05)),
            Action("close", "drawer"),
        ],
    )


def cabinet_scene() -> ContactGraph:
    """A closed cabinet (six panels, door at the front -y) on the floor with ``purple_box`` inside,
    and two plain cups (same class) on the floor beside it."""
    W, D, H, t = 0.6, 0.5, 0.6, 0.02
    cabinet = fixture(
        "cabinet",
        [
            prim.box([W, D, t], at(0, 0, t / 2)),  # bottom
            prim.box([W, D, t], at(0, 0, H - t / 2)),  # roof
            prim.box([t, D, H], at(-W / 2 + t / 2, 0, H / 2)),  # left
            prim.box([t, D, H], at(W / 2 - t / 2, 0, H / 2)),  # right
            prim.box([W, t, H], at(0, D / 2 - t / 2, H / 2)),  # back
            prim.box([W, t, H], at(0, -D / 2 + t / 2, H / 2)),  # door
        ],
        [contain_surface("inside", [-W / 2 + t, -D / 2 + t, t], [W / 2 - t, D / 2 - t, H - t])],
        has_status=True,
    )
    floor = fixture(
        "floor",
        [prim.box([3.0, 2.0, 0.02])],
        [support_surface("top", 0.01, [[-1.5, -1.0], [1.5, -1.0], [1.5, 1.0], [-1.5, 1.0]])],
    )
    box = movable("purple_box", [prim.box([0.3, 0.2, 0.15])], cls="box")
    cup1 = movable("cup1", [prim.cylinder(0.05, 0.12)], cls="cup")
    cup2 = movable("cup2", [prim.cylinder(0.05, 0.12)], cls="cup")
    nodes = {n.id: n for n in (floor, cabinet, box, cup1, cup2)}
    parent = {"floor": "scene", "cabinet": "floor", "purple_box": "cabinet", "cup1": "floor", "cup2": "floor"}
    surface = {"floor": "ground", "cabinet": "top", "purple_box": "inside", "cup1": "top", "cup2": "top"}
    pose = {
        "floor": at(0, 0, 0.01),
        "cabinet": at(0, 0, 0.02),
        "purple_box": at(0, 0, 0.02 + t + 0.075),
        "cup1": at(0.6, -0.1, 0.02 + 0.06),
        "cup2": at(0.75, -0.1, 0.02 + 0.06),
    }
    return ContactGraph(nodes, parent, surface, pose, status={"cabinet": "closed"}, name="cabinet")
