"""Hand-built scenes and goal configurations for the task-planning tests.

Each builder returns ``(g0, gg, goal)``: the initial scene, a goal
configuration made from a copy of it with ``move_subtree`` and
``placement``, and the rough goal (relations and statuses).
"""

from __future__ import annotations

import numpy as np

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT, ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, contain_surface, support_surface
from cgplus.problem import Goal, Relation

DENSITY = 500.0


def rect(sx: float, sy: float) -> list[list[float]]:
    return [[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]]


def block(oid: str, size, surfaces="top") -> ObjectNode:
    """A movable box centred on its frame; ``top`` support surface, or ``auto`` surfaces."""
    prims = (P.box(size),)
    if surfaces == "top":
        surfs = (support_surface("top", size[2] / 2, rect(size[0], size[1])),)
    elif surfaces == "auto":
        surfs = tuple(auto_surfaces(prims))
    else:
        surfs = tuple(surfaces)
    return ObjectNode(oid, oid, prims, True, DENSITY * float(np.prod(size)), np.zeros(3), surfs)


def slab(oid: str, size, top=None) -> ObjectNode:
    """A fixture box (a table, a shelf) with its frame at its centre and a ``top`` surface."""
    top = rect(size[0], size[1]) if top is None else top
    return ObjectNode(oid, oid, (P.box(size),), False, 0.0, np.zeros(3), (support_surface("top", size[2] / 2, top),))


def container(oid: str, outer, wall: float = 0.02, status: str | None = "closed") -> ObjectNode:
    """A closed box of six walls (a cabinet, a drawer) with a ``contain`` surface ``inside``.

    Its frame is at the centre of the bottom of the floor slab.
    """
    sx, sy, sz = outer
    ih = sz - 2 * wall
    prims = (
        P.box([sx, sy, wall], tf.translation([0, 0, wall / 2])),
        P.box([sx, sy, wall], tf.translation([0, 0, sz - wall / 2])),
        P.box([wall, sy, ih], tf.translation([(sx - wall) / 2, 0, sz / 2])),
        P.box([wall, sy, ih], tf.translation([-(sx - wall) / 2, 0, sz / 2])),
        P.box([sx - 2 * wall, wall, ih], tf.translation([0, (sy - wall) / 2, sz / 2])),
        P.box([sx - 2 * wall, wall, ih], tf.translation([0, -(sy - wall) / 2, sz / 2])),
    )
    inside = contain_surface(
        "inside", [-sx / 2 + wall, -sy / 2 + wall, wall], [sx / 2 - wall, sy / 2 - wall, sz - wall]
    )
    return ObjectNode(oid, oid, prims, False, 0.0, np.zeros(3), (inside,), has_status=status is not None)


class Builder:
    """Adds objects one by one, each posed by ``placement`` on its parent's surface."""

    def __init__(self, swap=None):
        self.nodes: dict[str, ObjectNode] = {}
        self.parent: dict[str, str] = {}
        self.surface: dict[str, str] = {}
        self.pose: dict[str, np.ndarray] = {}
        self.status: dict[str, str] = {}
        self.swap = swap

    def fixture_at(self, n: ObjectNode, T: np.ndarray, parent: str = ROOT, surface: str = "ground", status=None):
        self.nodes[n.id] = n
        self.parent[n.id], self.surface[n.id], self.pose[n.id] = parent, surface, np.asarray(T, float)
        if status is not None:
            self.status[n.id] = status
        return self

    def on(self, n: ObjectNode, parent: str, surface: str, x=0.0, y=0.0, yaw=0.0, face: int = 0, status=None):
        g = self.graph()
        self.nodes[n.id] = n
        T = g.placement(parent, surface, n.resting_faces[face], x, y, yaw)
        return self.fixture_at(n, T, parent, surface, status)

    def graph(self) -> ContactGraph:
        return ContactGraph(
            dict(self.nodes), dict(self.parent), dict(self.surface), dict(self.pose), dict(self.status), swap=self.swap
        )


def move(gg: ContactGraph, obj: str, parent: str, surface: str, x=0.0, y=0.0, yaw=0.0, face=None) -> None:
    """Move ``obj`` in the goal graph to ``(x, y, yaw)`` on ``parent:surface`` with resting face ``face``."""
    f = gg.nodes[obj].resting_faces[0] if face is None else face
    gg.move_subtree(obj, parent, surface, gg.placement(parent, surface, f, x, y, yaw))


def face_down(node: ObjectNode, down) -> object:
    """The resting face of ``node`` whose ``down`` is the given object-frame direction."""
    down = np.asarray(down, float)
    return next(f for f in node.resting_faces if np.allclose(f.down, down, atol=1e-9))


def table_builder(swap=None) -> Builder:
    b = Builder(swap)
    b.fixture_at(slab("table", [1.2, 0.8, 0.75]), tf.translation([0, 0, 0.375]))
    return b


# -- scenes ---------------------------------------------------------------------
def two_boxes():
    """(a) Boxes ``a`` and ``b`` on a table; goal: ``b`` on ``a``."""
    b = table_builder()
    b.on(block("a", [0.2, 0.2, 0.2]), "table", "top", -0.3, 0.0)
    b.on(block("b", [0.1, 0.1, 0.1]), "table", "top", 0.3, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "b", "a", "top", 0.0, 0.0, 0.3)
    return g0, gg, Goal((Relation("b", "on", "a"),))


def cabinet():
    """(b) A closed cabinet on the ground beside a table; goal: the box inside, cabinet closed."""
    b = table_builder()
    b.fixture_at(container("cabinet", [0.5, 0.4, 0.5]), tf.translation([1.0, 0, 0]), status="closed")
    b.on(block("box", [0.1, 0.1, 0.1]), "table", "top", 0.2, 0.1)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "box", "cabinet", "inside", 0.0, 0.0, 0.0)
    return g0, gg, Goal((Relation("box", "in", "cabinet"),), {"cabinet": "closed"})


def nested(status_goal: str | None = "closed"):
    """(c) A drawer in a cabinet in a wardrobe, all closed; goal: the box in the drawer."""
    b = table_builder()
    b.fixture_at(container("wardrobe", [1.0, 0.7, 1.2]), tf.translation([1.5, 0, 0]), status="closed")
    b.on(container("cabinet", [0.66, 0.6, 0.8]), "wardrobe", "inside", 0.0, 0.0, status="closed")
    b.on(container("drawer", [0.55, 0.5, 0.3]), "cabinet", "inside", 0.0, 0.0, status="closed")
    b.on(block("box", [0.1, 0.1, 0.1]), "table", "top", 0.2, 0.1)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "box", "drawer", "inside", 0.05, 0.0, 0.0)
    st = {} if status_goal is None else {"drawer": status_goal}
    return g0, gg, Goal((Relation("box", "in", "drawer"),), st)


def stack_swap():
    """(d) ``A`` on ``B`` on the table; goal: ``B`` on ``A``."""
    b = table_builder()
    b.on(block("B", [0.3, 0.3, 0.1]), "table", "top", 0.0, 0.0)
    b.on(block("A", [0.15, 0.15, 0.1]), "B", "top", 0.0, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "A", "table", "top", 0.35, 0.0)
    move(gg, "B", "A", "top", 0.0, 0.0)
    return g0, gg, Goal((Relation("B", "on", "A"),))


def occupied_goal():
    """(e) ``a``'s goal spot holds ``b``, which must itself go elsewhere."""
    b = table_builder()
    b.on(block("a", [0.2, 0.2, 0.1]), "table", "top", -0.3, 0.0)
    b.on(block("b", [0.2, 0.2, 0.1]), "table", "top", 0.0, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "a", "table", "top", 0.0, 0.0)
    move(gg, "b", "table", "top", 0.35, 0.0)
    return g0, gg, Goal()


def reorient():
    """(f) A child on a flat box; goal: the box stood on its end, the child back on its new top."""
    b = table_builder()
    b.on(block("P", [0.4, 0.2, 0.1], surfaces="auto"), "table", "top", -0.2, 0.0)
    b.on(block("C", [0.06, 0.06, 0.06]), "P", "0:+z", 0.1, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    P_node = g0.nodes["P"]
    move(gg, "P", "table", "top", 0.3, 0.0, 0.0, face=face_down(P_node, [-1, 0, 0]))
    move(gg, "C", "P", "0:+x", 0.0, 0.0, 0.0)
    return g0, gg, Goal((Relation("C", "on", "P"),))


def shelf_swap():
    """(g) ``A`` (wide) and ``B`` trade places on a narrow shelf where the two goals block each other."""
    b = table_builder(swap=("table",))
    b.fixture_at(slab("shelf", [0.5, 0.2, 0.5]), tf.translation([1.2, 0, 0.25]))
    b.on(block("A", [0.3, 0.15, 0.1]), "shelf", "top", -0.1, 0.0)
    b.on(block("B", [0.15, 0.15, 0.1]), "shelf", "top", 0.15, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "A", "shelf", "top", 0.09, 0.0)
    move(gg, "B", "shelf", "top", -0.16, 0.0)
    return g0, gg, Goal()


def ride_along():
    """A child on a box; goal: the box slid elsewhere (same face), the child at another spot on it."""
    b = table_builder()
    b.on(block("P", [0.4, 0.3, 0.05]), "table", "top", -0.3, 0.0)
    b.on(block("C", [0.08, 0.08, 0.08]), "P", "top", -0.1, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "P", "table", "top", 0.3, 0.1, 0.5)
    move(gg, "C", "P", "top", 0.12, 0.05, 0.0)
    return g0, gg, Goal((Relation("C", "on", "P"),))


def carried_subtree():
    """``A`` on ``B``; goal: ``B`` elsewhere with ``A`` still on it (unchanged relation)."""
    g0, _, _ = stack_swap()
    gg = g0.copy()
    move(gg, "B", "table", "top", 0.3, 0.1, 1.0)
    return g0, gg, Goal()


def wardrobe_drawer():
    """A wardrobe-like task: drawer in cabinet in wardrobe, all closed.

    The brown box and the cylinder are in the drawer. Goal: the purple box
    lies on its side where the brown box and the cylinder stand, the
    cylinder on it, the brown box at the far end, where the cylinder is now.
    """
    b = table_builder()
    b.fixture_at(container("wardrobe", [1.0, 0.7, 1.2]), tf.translation([1.5, 0, 0]), status="closed")
    b.on(container("cabinet", [0.66, 0.62, 0.8]), "wardrobe", "inside", 0.0, 0.0, status="closed")
    b.on(container("drawer", [0.55, 0.5, 0.3]), "cabinet", "inside", 0.0, 0.0, status="closed")
    b.on(block("brown_box", [0.1, 0.2, 0.2]), "drawer", "inside", -0.05, 0.0)
    b.on(
        ObjectNode(
            "cylinder",
            "cylinder",
            (P.cylinder(0.1, 0.1),),
            True,
            1.0,
            np.zeros(3),
            (support_surface("top", 0.05, rect(0.14, 0.14)),),
        ),
        "drawer",
        "inside",
        0.13,
        0.0,
    )
    b.on(block("purple_box", [0.1, 0.3, 0.3], surfaces="auto"), "table", "top", -0.3, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "brown_box", "drawer", "inside", 0.2, 0.0)
    move(gg, "purple_box", "drawer", "inside", -0.08, 0.0, face=face_down(g0.nodes["purple_box"], [-1, 0, 0]))
    move(gg, "cylinder", "purple_box", "0:+x", 0.0, 0.0)
    rel = (Relation("purple_box", "in", "drawer"), Relation("cylinder", "in", "drawer"))
    return g0, gg, Goal(rel, {"drawer": "closed"})


def ride_blocked():
    """Like :func:`ride_along`, but at the box's goal a low bridge would hit the child at its old spot."""
    b = table_builder(swap=("table",))
    b.fixture_at(slab("bridge", [0.1, 0.8, 0.02]), tf.translation([0.2, 0.0, 0.75 + 0.1 + 0.01]), "table", "top")
    b.on(block("P", [0.4, 0.3, 0.05]), "table", "top", -0.3, 0.0)
    b.on(block("C", [0.08, 0.08, 0.15]), "P", "top", -0.1, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "P", "table", "top", 0.3, 0.0)
    move(gg, "C", "P", "top", 0.12, 0.0)
    return g0, gg, Goal((Relation("C", "on", "P"),))


def random_rearrangement(seed: int, n: int = 5):
    """Random boxes on a table (some stacked) and a closed cabinet; goal: some moved, stacked or put inside.

    Returns ``None`` when the draw gives an invalid initial or goal scene.
    """
    from cgplus.rules import check_scene

    rng = np.random.default_rng(seed)
    b = table_builder()
    b.fixture_at(container("cab", [0.5, 0.4, 0.5]), tf.translation([1.0, 0, 0]), status="closed")
    slots = [(-0.45 + 0.22 * i, y) for i in range(5) for y in (-0.25, -0.05, 0.15)]
    order = rng.permutation(len(slots))
    for i in range(n):
        s, h = float(rng.uniform(0.08, 0.16)), float(rng.uniform(0.05, 0.1))
        x, y = slots[order[i]]
        b.on(
            block(f"b{i}", [s, s, h], surfaces="auto" if rng.random() < 0.3 else "top"),
            "table",
            "top",
            x,
            y,
            float(rng.uniform(-0.3, 0.3)),
        )
    g0 = b.graph()

    def top(g, p):
        return "top" if any(s.name == "top" for s in g.nodes[p].surfaces) else "0:+z"

    for i in range(n):
        o, p = f"b{i}", f"b{int(rng.integers(0, n))}"
        if rng.random() < 0.3 and p not in g0.subtree(o) and not g0.children(p):
            move(g0, o, p, top(g0, p))
    if check_scene(g0):
        return None
    gg = g0.copy()
    order = rng.permutation(len(slots))
    for i in range(n):
        o, r = f"b{i}", rng.random()
        if r < 0.3:
            move(gg, o, "table", "top", *slots[order[i]])
        elif r < 0.55:
            p = f"b{int(rng.integers(0, n))}"
            if p not in gg.subtree(o) and not gg.children_on(p, top(gg, p)):
                move(gg, o, p, top(gg, p), 0.0, 0.0, float(rng.uniform(-1, 1)))
        elif r < 0.7 and not gg.children("cab"):
            move(gg, o, "cab", "inside")
    if check_scene(gg):
        return None
    return g0, gg, Goal(status={"cab": "closed"})


def counterweight(b_goal: str = "table", swap=("table",)):
    """``B`` overhangs a pedestal, stable only with ``C`` on it as a counterweight; goal: ``C`` on the table.

    Picking ``C`` first tips ``B`` (R4), so ``B`` leaves the pedestal with
    ``C`` on it. ``B``'s goal (alone it cannot stay where it is): on the
    table (``b_goal="table"``: ``C`` can ride there), or centred on the
    pedestal (``"pedestal"``: ``C`` riding there would tip it, so the two go
    to the swap surface first).
    """
    b = table_builder(swap=swap)
    b.fixture_at(slab("pedestal", [0.1, 0.1, 0.1]), tf.translation([-0.3, 0.0, 0.8]), "table", "top")
    b.on(block("B", [0.3, 0.1, 0.02]), "pedestal", "top", 0.08, 0.0)
    b.on(block("C", [0.1, 0.1, 0.1]), "B", "top", -0.1, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "C", "table", "top", 0.3, 0.2)
    if b_goal == "table":
        move(gg, "B", "table", "top", 0.2, -0.2)
    else:
        move(gg, "B", "pedestal", "top", 0.0, 0.0, np.pi / 2)
    return g0, gg, Goal((Relation("C", "on", "table"),))


# -- movable containers ------------------------------------------
def lunchbox_node(oid: str = "lunchbox", outer=(0.22, 0.17, 0.1), wall: float = 0.01) -> ObjectNode:
    """A movable closed box of six walls with a status: :func:`container`, but movable and with a mass."""
    n = container(oid, outer, wall, status="closed")
    return ObjectNode(
        oid, oid, n.primitives, True, 0.3, np.array([0.0, 0.0, outer[2] / 2]), n.surfaces, has_status=True
    )


def lunchbox(direction: str = "out"):
    """A closed lunchbox in a closed cabinet on the floor, an apple on the table.

    ``direction="out"``: goal: the apple in the lunchbox, the lunchbox on the
    table (it leaves the cabinet, which ends closed; the lunchbox too).
    ``"in"``: the lunchbox starts on the table with the apple in it and goes
    into the cabinet with its content (the content rides along, no move of
    its own).
    """
    b = table_builder(swap=("table",))
    b.fixture_at(container("cabinet", [0.5, 0.4, 0.3]), tf.translation([1.0, 0, 0]), status="closed")
    if direction == "out":
        b.on(lunchbox_node(), "cabinet", "inside", 0.0, 0.0, status="closed")
        b.on(block("apple", [0.06, 0.06, 0.06]), "table", "top", -0.3, 0.1)
    else:
        b.on(lunchbox_node(), "table", "top", 0.2, 0.0, status="closed")
        b.on(block("apple", [0.06, 0.06, 0.06]), "lunchbox", "inside", 0.03, 0.0)
    g0 = b.graph()
    gg = g0.copy()
    if direction == "out":
        move(gg, "lunchbox", "table", "top", 0.3, -0.1)
        move(gg, "apple", "lunchbox", "inside", 0.0, 0.0)
        rel = (Relation("apple", "in", "lunchbox"), Relation("lunchbox", "on", "table"))
    else:
        move(gg, "lunchbox", "cabinet", "inside", 0.05, 0.0, 0.3)
        rel = (Relation("apple", "in", "cabinet"),)
    return g0, gg, Goal(rel, {"cabinet": "closed", "lunchbox": "closed"})


# -- tight space -------------------------------------------------
def cube(oid: str) -> ObjectNode:
    """A 5 cm block with its ``top``."""
    return block(oid, [0.05, 0.05, 0.05])


def tight_table(cells: int, swap=("table",)) -> Builder:
    """A table one 6 cm cell deep with room for ``cells`` cubes side by side (1 cm between them)."""
    b = Builder(swap)
    b.fixture_at(slab("table", [0.06 * cells, 0.06, 0.75]), tf.translation([0, 0, 0.375]))
    return b


def cell(k: int, cells: int) -> float:
    return (k - (cells - 1) / 2) * 0.06


def occupied_swap(cells: int = 3):
    """``a`` and ``b`` trade places on a tight table, ``c`` stands on the third cell.

    Each goal pose is occupied at the start by the other block; the table has
    no free cell, so one of them waits on ``c``'s top.
    """
    b = tight_table(cells)
    b.on(cube("a"), "table", "top", cell(0, cells))
    b.on(cube("b"), "table", "top", cell(1, cells))
    b.on(cube("c"), "table", "top", cell(2, cells))
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "a", "table", "top", cell(1, cells))
    move(gg, "b", "table", "top", cell(0, cells))
    return g0, gg, Goal((Relation("a", "on", "table"), Relation("b", "on", "table")))


def two_cell_swap():
    """``a`` and ``b`` trade places on a table with room for exactly the two: no temporary space at all."""
    b = tight_table(2)
    b.on(cube("a"), "table", "top", cell(0, 2))
    b.on(cube("b"), "table", "top", cell(1, 2))
    g0 = b.graph()
    gg = g0.copy()
    move(gg, "a", "table", "top", cell(1, 2))
    move(gg, "b", "table", "top", cell(0, 2))
    return g0, gg, Goal((Relation("a", "on", "table"), Relation("b", "on", "table")))


def pocket(gap: float = 0.0535):
    """A 0.6 x 0.06 table lined with cubes but for one pocket ``gap`` wide at x = 0.1; cube ``p`` is in the hand.

    The pocket is 4.5 mm wider than the cube: 200 uniform samples (x, y, yaw)
    miss it for most seeds.
    """
    b = Builder(("table",))
    b.fixture_at(slab("table", [0.6, 0.06, 0.75]), tf.translation([0, 0, 0.375]))
    xs = []
    x = 0.1 - gap / 2 - 0.0255
    while x - 0.025 >= -0.3:
        xs.append(x)
        x -= 0.0505
    x = 0.1 + gap / 2 + 0.0255
    while x + 0.025 <= 0.3:
        xs.append(x)
        x += 0.0505
    for k, x in enumerate(xs):
        b.on(cube(f"w{k}"), "table", "top", x)
    b.on(cube("p"), "table", "top", 1.0)  # off the table; it is picked up below
    g = b.graph()
    g.detach("p")
    return g
