"""Small scenes built in code for goal-synthesis tests (no file formats involved)."""

from __future__ import annotations

import numpy as np

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, contain_surface, support_surface


def rect(a: float, b: float) -> list[list[float]]:
    return [[-a, -b], [a, -b], [a, b], [-a, b]]


def table(size=(1.5, 1.5, 0.75), name="table") -> ObjectNode:
    sx, sy, sz = size
    return ObjectNode(
        name,
        "table",
        (P.box(size),),
        movable=False,
        mass=50.0,
        surfaces=(support_surface("top", sz / 2, rect(sx / 2, sy / 2)),),
    )


def open_box(name: str, inner=(0.3, 0.3, 0.3), wall=0.02, status: str | None = None) -> ObjectNode:
    """A fixture container made of five panels, open at the front (-y side), interior ``inner``."""
    ix, iy, iz = inner
    ox, oy, oz = ix + 2 * wall, iy + wall, iz + 2 * wall
    panels = (
        P.box([ox, oy, wall], tf.translation([0, 0, -oz / 2 + wall / 2])),  # floor
        P.box([ox, oy, wall], tf.translation([0, 0, oz / 2 - wall / 2])),  # roof
        P.box([wall, oy, oz], tf.translation([-ox / 2 + wall / 2, 0, 0])),  # left
        P.box([wall, oy, oz], tf.translation([ox / 2 - wall / 2, 0, 0])),  # right
        P.box([ox, wall, oz], tf.translation([0, oy / 2 - wall / 2, 0])),  # back
    )
    lo = [-ix / 2, -oy / 2, -oz / 2 + wall]
    hi = [ix / 2, oy / 2 - wall, oz / 2 - wall]
    return ObjectNode(
        name,
        "cabinet",
        panels,
        movable=False,
        mass=20.0,
        surfaces=(contain_surface("inside", lo, hi),),
        has_status=status is not None,
    )


def movable(name: str, prim, mass=0.5, surfaces="auto", cls=None) -> ObjectNode:
    s = tuple(auto_surfaces((prim,))) if surfaces == "auto" else tuple(surfaces)
    com = prim.centroid
    return ObjectNode(name, cls or name, (prim,), movable=True, mass=mass, com=com, surfaces=s)


def build(objects: list[tuple[ObjectNode, str, str, np.ndarray]], status=None, swap=None) -> ContactGraph:
    """Scene from (node, parent, surface, world pose) rows."""
    nodes = {n.id: n for n, *_ in objects}
    parent = {n.id: p for n, p, _, _ in objects}
    surface = {n.id: s for n, _, s, _ in objects}
    pose = {n.id: T for n, _, _, T in objects}
    return ContactGraph(nodes, parent, surface, pose, status=status, swap=swap)


def on_top(g_rows, node: ObjectNode, parent_node: ObjectNode, parent_pose, surface: str, x=0.0, y=0.0, yaw=0.0):
    """World pose of ``node`` (natural face) on ``surface`` of a parent at ``parent_pose``."""
    s = parent_node.surface(surface)
    face = node.resting_faces[0]
    return parent_pose @ s.frame @ tf.planar(x, y, yaw) @ face.rest


def plates(n: int, seed: int = 0) -> ContactGraph:
    """The stacking scene: ``n`` plates scattered on a 1.5 x 1.5 m table."""
    t = table()
    Tt = tf.translation([0, 0, 0.375])
    rows = [(t, "scene", "ground", Tt)]
    rng = np.random.default_rng(seed)
    placed = []
    for i in range(1, n + 1):
        r = 0.2 - 0.02 * (i - 1)
        node = movable(f"plate_{i}", P.cylinder(r, 0.02), cls="plate")
        while True:
            xy = rng.uniform(-0.75 + r, 0.75 - r, 2)
            if all(np.linalg.norm(xy - q) > r + rq + 0.01 for q, rq in placed):
                break
        placed.append((xy, r))
        rows.append((node, "table", "top", on_top(rows, node, t, Tt, "top", *xy)))
    return build(rows)


def box_and_cylinder_in_cabinet(width: float = 0.22) -> ContactGraph:
    """The paper's Fig. 1: a box and a cylinder on a table, a closed cabinet beside them."""
    t = table((1.2, 0.8, 0.75))
    Tt = tf.translation([0, 0, 0.375])
    cab = open_box("cabinet", inner=(width, 0.25, 0.4), status="closed")
    top = Tt @ t.surface("top").frame
    Tc = top @ tf.translation([0.35, 0, -cab.primitives[0].frame[2, 3] + 0.01])
    bx = movable("box", P.box([0.15, 0.15, 0.12]))
    cy = movable("cylinder", P.cylinder(0.06, 0.15))
    rows = [(t, "scene", "ground", Tt), (cab, "table", "top", Tc)]
    rows.append((bx, "table", "top", on_top(rows, bx, t, Tt, "top", -0.4, 0.1)))
    rows.append((cy, "table", "top", on_top(rows, cy, t, Tt, "top", -0.1, -0.2)))
    return build(rows, status={"cabinet": "closed"}, swap=("table",))
