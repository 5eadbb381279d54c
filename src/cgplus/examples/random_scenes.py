"""Seeded generator of random, solvable rearrangement problems.

For tests that run hundreds of small problems and for benchmarks that grow to
hundreds of objects (scenarios.md, "random scenes"). A problem has a fixture
table holding ``size`` movable boxes and cylinders of modest random sizes,
and beside it on the ground one or more of: an open bin (a container without
status), a closed cabinet with a hinged door, and a chest whose closed drawer
slides out (motion.md, articulated containers); the goal puts a few objects
``in`` the containers and a few ``on`` boxes, sometimes with a final status
for the cabinet and the drawer. Doors and drawers open away from the table,
so their sweep is free by construction.

Solvable by construction:

- each container is sized from what the goal puts in it: the objects'
  footprint rectangles cover at most 40 % of its floor, the widest one fits
  with 2 cm to spare on each side, and every object fits upright under its
  ceiling with 4 cm to spare;
- an ``on`` relation puts an object on a box whose top contains the object's
  footprint with 1 cm to spare all round; every object takes part in one
  relation at most, and a box that receives an object is not itself moved by
  the goal;
- the table (the swap surface, paper IV) is large: every object has its own
  grid cell, and half the cells are empty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..utils import rng
from ._docs import (
    GOAL_FORMAT,
    SCENE_FORMAT,
    box,
    box_top,
    contain,
    cylinder,
    cylinder_top,
    hinged_door,
    num,
    panel_container,
    scene_object,
    sliding_drawer,
    table_object,
)

TABLE_HEIGHT = 0.75
WALL = 0.02
"""Panel thickness of the generated containers (m)."""
GAP = 0.005
"""Smallest clearance between two objects on the table (m)."""
FILL = 0.40
"""Largest fraction of a container's floor that the goal's objects may cover."""
ON_MARGIN = 0.01
"""Clearance all round an object's footprint on the box that receives it (m)."""
MAX_SIZE = 40_000
"""Most movable objects generated: the scene file (about 1.1 kB per object) stays under the 50 MB cgplus reads."""


@dataclass(frozen=True)
class _Item:
    """A movable object before placement: a box ``(sx, sy, sz)`` or a cylinder ``(r, h)``."""

    id: str
    kind: str
    dims: tuple[float, ...]

    @property
    def height(self) -> float:
        return self.dims[-1]

    @property
    def extents(self) -> tuple[float, float]:
        """Footprint rectangle standing upright, shorter side first."""
        if self.kind == "box":
            return tuple(sorted(self.dims[:2]))  # type: ignore[return-value]
        return (2.0 * self.dims[0], 2.0 * self.dims[0])

    @property
    def circumradius(self) -> float:
        """Radius of the smallest disc around the footprint's centre (any yaw)."""
        a, b = self.extents
        return math.hypot(a, b) / 2.0 if self.kind == "box" else a / 2.0

    def primitive(self) -> dict:
        if self.kind == "box":
            return box(self.dims)
        return cylinder(*self.dims)

    def top_surface(self) -> dict:
        if self.kind == "box":
            return box_top(self.dims)
        return cylinder_top(*self.dims)

    def fits_on(self, base: _Item) -> bool:
        """Whether this footprint fits on the top of box ``base`` with :data:`ON_MARGIN`."""
        if base.kind != "box":
            return False
        (a, b), (p, q) = self.extents, base.extents
        return a + 2 * ON_MARGIN <= p and b + 2 * ON_MARGIN <= q


def _draw_item(g: np.random.Generator, index: int) -> _Item:
    """One random box or cylinder, dimensions rounded to the millimetre."""
    if g.random() < 0.5:
        dims = (g.uniform(0.05, 0.16), g.uniform(0.05, 0.16), g.uniform(0.04, 0.15))
        kind = "box"
    else:
        dims = (g.uniform(0.025, 0.07), g.uniform(0.04, 0.16))
        kind = "cylinder"
    return _Item(f"{kind}_{index}", kind, tuple(round(float(d), 3) for d in dims))


def _interior(items: list[_Item]) -> tuple[float, float, float]:
    """Interior (width, depth, height) roomy enough for ``items`` (see module notes)."""
    if not items:
        return (0.3, 0.3, 0.25)
    area = sum(a * b for a, b in (it.extents for it in items))
    widest = max(math.hypot(*it.extents) for it in items)
    side = max(math.sqrt(area / FILL), widest + 0.04, 0.25)
    height = max(max(it.height for it in items) + 0.04, 0.2)
    side = math.ceil(side * 100.0 - 1e-9) / 100.0
    height = math.ceil(height * 100.0 - 1e-9) / 100.0
    return (side, side, height)


def random_problem(size: int, seed: int, movers: int | None = None) -> tuple[dict, dict]:
    """Generate a random solvable problem with ``size`` movable objects.

    Parameters
    ----------
    size : int
        Number of movable boxes and cylinders, at least 1.
    seed : int
        Seed of every random choice; the same seed gives the same documents.
    movers : int, optional
        At most this many objects take part in the goal (at least one does):
        large scenes where only a few objects move, for the scaling benchmark
        (the time must grow with what moves, not with the scene).
        Default: one to ``size // 3`` objects go ``in`` a container and up to
        two go ``on`` a box.

    Returns
    -------
    scene : dict
        A ``cgplus-scene/1`` document: a fixture ``table`` with the objects
        on it, and a fixture ``bin`` (open) and/or ``cabinet`` (closed) on the
        ground beside it.
    goal : dict
        A ``cgplus-goal/1`` document: one to ``size // 3`` objects ``in`` a
        container, up to two objects ``on`` a box, sometimes a ``status`` for
        the cabinet.

    Raises
    ------
    ValueError
        If ``size`` is not a positive integer or exceeds :data:`MAX_SIZE`.

    Examples
    --------
    >>> scene, goal = random_problem(5, seed=3)
    >>> sum(o.get("movable", True) for o in scene["objects"])
    5
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise ValueError(f"size: expected a positive integer, got {size!r}")
    if size > MAX_SIZE:
        raise ValueError(f"size: at most {MAX_SIZE} objects (the scene file must stay readable), got {size}")
    if movers is not None and (isinstance(movers, bool) or not isinstance(movers, (int, np.integer)) or movers < 1):
        raise ValueError(f"movers: expected a positive integer, got {movers!r}")
    size = int(size)
    g = rng(seed)
    items = [_draw_item(g, i) for i in range(1, size + 1)]

    containers = [name for name in ("bin", "cabinet", "drawer") if g.random() < 0.5]
    if not containers:
        containers = [("bin", "cabinet", "drawer")[int(g.integers(3))]]

    # Goal: a few objects into the containers, a few onto boxes.
    order = [int(i) for i in g.permutation(size)]
    k_in = int(g.integers(1, max(1, size // 3) + 1))
    if movers is not None:
        k_in = max(1, min(k_in, int(movers) - min(2, int(movers) // 2)))  # 3 movers: 2 in, 1 on
    inside = {c: [] for c in containers}
    relations = []
    for i in order[:k_in]:
        c = containers[int(g.integers(len(containers)))]
        inside[c].append(items[i])
        relations.append({"object": items[i].id, "in": c})
    free = order[k_in:]
    k_on = int(g.integers(0, 3))
    if movers is not None:
        k_on = int(movers) - k_in  # the object moves, the box that receives it does not
    used: set[int] = set()
    for b in free:
        if k_on == 0:
            break
        if b in used or items[b].kind != "box":
            continue
        for a in free:
            if a != b and a not in used and items[a].fits_on(items[b]):
                relations.append({"object": items[a].id, "on": items[b].id})
                used.update((a, b))
                k_on -= 1
                break
    status = {}
    for c in ("cabinet", "drawer"):
        if c in containers:
            pick = int(g.integers(3))
            if pick:
                status[c] = "closed" if pick == 1 else "opened"

    # Table: one grid cell per object in a grid of at least 2 * size cells.
    cell = 2.0 * max(it.circumradius for it in items) + 0.06
    m = math.ceil(math.sqrt(2 * size))
    side = max(m * cell + 0.1, 0.8)
    table_size = (side, side, TABLE_HEIGHT)
    objects = [table_object(table_size)]
    cells = g.choice(m * m, size=size, replace=False)
    for it, c in zip(items, cells):
        centre = (np.array([c % m, c // m]) + 0.5) * cell - m * cell / 2.0
        # Jitter keeps the disc around the footprint GAP / 2 inside its cell.
        slack = cell / 2.0 - it.circumradius - GAP / 2.0
        x, y = centre + g.uniform(-slack, slack, size=2)
        yaw = float(g.uniform(-np.pi, np.pi)) if it.kind == "box" else 0.0
        objects.append(
            scene_object(
                it.id,
                it.kind,
                parent="table",
                surface="top",
                xyz=(x, y, TABLE_HEIGHT + it.height / 2.0),
                geometry=[it.primitive()],
                surfaces=[it.top_surface()],
                yaw=yaw,
            )
        )

    # Containers on the ground, 30 cm from the table's sides.
    for name in containers:
        w, d, h = _interior(inside[name])
        if name == "drawer":
            objects.extend(_chest(w, d, h, side))
            continue
        joint = None
        if name == "bin":
            outer = (w + 2 * WALL, d + 2 * WALL, h + WALL)
            geom, lo, hi = panel_container(outer, wall=WALL, back=WALL, bottom=WALL, front=WALL)
            x = side / 2.0 + 0.3 + outer[0] / 2.0
            state = None
        else:
            outer = (w + 2 * WALL, d + WALL, h + 2 * WALL)
            geom, lo, hi = panel_container(outer, wall=WALL, back=WALL, bottom=WALL, top=WALL)
            # its door swings out over the ground in front (-y), clear of the table on its +x side
            door, joint = hinged_door(outer, WALL, hinge="+x")
            joint = {**joint, "part": [len(geom)]}
            geom = [*geom, door]
            x = -(side / 2.0 + 0.3 + outer[0] / 2.0)
            state = "closed"
        objects.append(
            scene_object(
                name,
                name,
                parent="scene",
                surface="ground",
                xyz=(x, 0.0, outer[2] / 2.0),
                geometry=geom,
                surfaces=[contain("inside", lo, hi)],
                movable=False,
                status=state,
                joint=joint,
            )
        )

    scene = {
        "format": SCENE_FORMAT,
        "name": f"random-{size}-{seed}",
        "description": (
            f"Random solvable problem: {size} objects on a {num(side)} m table, "
            f"containers {', '.join(containers)} (seed {seed})."
        ),
        "swap": ["table"],
        "objects": objects,
    }
    goal: dict = {"format": GOAL_FORMAT, "relations": relations}
    if status:
        goal["status"] = status
    return scene, goal


def _chest(w: float, d: float, h: float, table_side: float) -> list[dict]:
    """A carcass on the ground behind the table (+y), its front turned away, and its closed drawer.

    The drawer (interior ``w x d x h``, open top) rests in the carcass's
    ``contain`` surface and slides out 80 % of its depth, away from the table,
    with its load (``part: "all"``).
    """
    d_outer = (w + 2 * WALL, d + 2 * WALL, h + WALL)
    d_geom, d_lo, d_hi = panel_container(d_outer, wall=WALL, back=WALL, bottom=WALL, front=WALL)
    c_outer = (d_outer[0] + 2 * WALL + 0.01, d_outer[1] + WALL + 0.01, d_outer[2] + 2 * WALL + 0.01)
    c_geom, c_lo, c_hi = panel_container(c_outer, wall=WALL, back=WALL, bottom=WALL, top=WALL)
    y = table_side / 2.0 + 0.3 + c_outer[1] / 2.0
    # turned half a turn: the open fronts (object -y) face +y, away from the table
    drawer_y = y - (c_lo[1] + GAP + d_outer[1] / 2.0)
    return [
        scene_object(
            "chest",
            "chest",
            parent="scene",
            surface="ground",
            xyz=(0.0, y, c_outer[2] / 2.0),
            yaw=math.pi,
            geometry=c_geom,
            surfaces=[contain("inside", c_lo, c_hi)],
            movable=False,
        ),
        scene_object(
            "drawer",
            "drawer",
            parent="chest",
            surface="inside",
            xyz=(0.0, drawer_y, c_lo[2] + c_outer[2] / 2.0 + d_outer[2] / 2.0),
            yaw=math.pi,
            geometry=d_geom,
            surfaces=[contain("inside", d_lo, d_hi)],
            movable=False,
            status="closed",
            joint=sliding_drawer(num(0.8 * d_outer[1]), (0.0, -d_outer[1] / 2.0 - 0.01, 0.0)),
        ),
    ]
