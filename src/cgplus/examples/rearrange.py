"""Seeded generator of hard, solvable rearrangement problems ("shuffles").

Where :mod:`.random_scenes` gives roomy problems, this one makes the planner
work: objects start stacked and inside nested closed containers, and the goal
asks for another arrangement of them, so stacks must be taken apart and
rebuilt, closed containers opened in order and blocked placements cleared.

Solvable by construction. Both the initial scene and a *witness* goal
configuration are produced by random valid moves (each placement is checked
against rules R4-R6 before it is kept), so a plan exists: open every
container, replay the moves from the initial scene to the witness, close what
the goal wants closed. The goal names the witness's relations for a random
subset of the objects, and statuses that rule R3 allows together.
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
    panel_container,
    rect_polygon,
    scene_object,
    support,
)

TABLE = (1.6, 1.0, 0.75)


def _fixtures(r: np.random.Generator) -> list[dict]:
    tx, ty, tz = TABLE
    objs = [
        scene_object(
            "table",
            "table",
            parent="scene",
            surface="ground",
            xyz=(0, 0, tz / 2),
            geometry=[box(TABLE)],
            surfaces=[support("top", tz / 2, rect_polygon(tx, ty))],
            movable=False,
        )
    ]
    # a cabinet on the ground beside the table, with a drawer standing inside it
    cab_size = (0.6, 0.5, 0.6)
    geom, lo, hi = panel_container(cab_size, wall=0.02, back=0.02, bottom=0.02, top=0.02)
    objs.append(
        scene_object(
            "cabinet",
            "cabinet",
            parent="scene",
            surface="ground",
            xyz=(0, ty / 2 + 0.05 + cab_size[1] / 2, cab_size[2] / 2),
            geometry=geom,
            surfaces=[contain("inside", lo, hi)],
            movable=False,
            status="closed",
        )
    )
    drawer_size = (0.5, 0.4, 0.2)
    dgeom, dlo, dhi = panel_container(drawer_size, wall=0.02, back=0.02, bottom=0.02, front=0.02)
    cab_floor = lo[2]
    objs.append(
        scene_object(
            "drawer",
            "drawer",
            parent="cabinet",
            surface="inside",
            xyz=(0, ty / 2 + 0.05 + cab_size[1] / 2 - 0.02, cab_size[2] / 2 + cab_floor + drawer_size[2] / 2 + 1e-4),
            geometry=dgeom,
            surfaces=[contain("inside", dlo, dhi)],
            movable=False,
            status="closed",
        )
    )
    bin_size = (0.4, 0.4, 0.2)
    bgeom, blo, bhi = panel_container(bin_size, wall=0.02, back=0.02, bottom=0.02, front=0.02)
    objs.append(
        scene_object(
            "bin",
            "bin",
            parent="scene",
            surface="ground",
            xyz=(tx / 2 + 0.05 + bin_size[0] / 2, 0, bin_size[2] / 2),
            geometry=bgeom,
            surfaces=[contain("inside", blo, bhi)],
            movable=False,
        )
    )
    return objs


def _movables(size: int, r: np.random.Generator) -> list[dict]:
    tx, ty, tz = TABLE
    out = []
    cols = int(np.ceil(np.sqrt(size * 2)))
    cell = min(tx / cols, ty / int(np.ceil(2 * size / cols)))
    cells = r.permutation(cols * int(np.ceil(2 * size / cols)))[:size]
    for i, c in enumerate(cells):
        cx = -tx / 2 + cell * (c % cols + 0.5)
        cy = -ty / 2 + cell * (c // cols + 0.5)
        if r.random() < 0.6:
            s = (
                float(r.uniform(0.06, min(0.16, cell - 0.02))),
                float(r.uniform(0.06, min(0.16, cell - 0.02))),
                float(r.uniform(0.03, 0.08)),
            )
            out.append(
                scene_object(
                    f"box_{i}",
                    "box",
                    parent="table",
                    surface="top",
                    xyz=(cx, cy, tz + s[2] / 2),
                    geometry=[box(s)],
                    surfaces=[box_top(s)],
                )
            )
        else:
            rad, h = float(r.uniform(0.03, min(0.07, cell / 2 - 0.01))), float(r.uniform(0.03, 0.08))
            out.append(
                scene_object(
                    f"cylinder_{i}",
                    "cylinder",
                    parent="table",
                    surface="top",
                    xyz=(cx, cy, tz + h / 2),
                    geometry=[cylinder(rad, h)],
                    surfaces=[cylinder_top(rad, h)],
                )
            )
    return out


def _shuffle(g, moves: int, r: np.random.Generator) -> list[tuple[str, str, str]]:
    """Random valid moves of whole subtrees onto random surfaces; returns what was moved where."""
    from ..errors import CgplusError
    from ..graph import ROOT
    from ..task.intermediate import find_free_pose

    done = []
    movable = [o for o, n in g.nodes.items() if n.movable]
    for _ in range(moves * 4):
        if len(done) >= moves:
            break
        o = movable[int(r.integers(len(movable)))]
        blocked = set(g.subtree(o))
        targets = [
            (p, s.name)
            for p in g.nodes
            if p not in blocked and p != "table" or p == "table"
            for s in g.surfaces_of(p)
            if p not in blocked
        ]
        targets = [t for t in targets if t[0] != ROOT]
        p, s = targets[int(r.integers(len(targets)))]
        old = (g.parent[o], g.surface[o], g.pose[o])
        try:
            g.detach(o)
            T = find_free_pose(g, o, p, s, rng=r, tries=60, free_space=False)
        except CgplusError:
            g.move_subtree(o, *old)
            continue
        g.move_subtree(o, p, s, T)
        done.append((o, p, s))
    return done


def shuffle_problem(size: int = 6, seed: int = 0, moves: int | None = None) -> tuple[dict, dict]:
    """A hard, solvable rearrangement problem as ``(scene_doc, goal_doc)``.

    Parameters
    ----------
    size : int
        Number of movable boxes and cylinders.
    seed : int
        Everything random flows from it.
    moves : int, optional
        Random moves made to build the initial scene and again for the witness
        goal (default ``size``).
    """
    from ..io import load_scene, scene_to_doc

    if size < 1:
        raise ValueError(f"size must be >= 1, got {size}")
    r = make_rng(seed)
    moves = size if moves is None else moves
    doc = {
        "format": SCENE_FORMAT,
        "name": f"shuffle-{size}-{seed}",
        "swap": ["table"],
        "objects": _fixtures(r) + _movables(size, r),
    }
    g = load_scene(doc)
    _shuffle(g, moves, r)
    initial = scene_to_doc(g)
    initial["name"] = doc["name"]
    witness = g.copy()
    _shuffle(witness, moves, r)
    movable = [o for o, n in g.nodes.items() if n.movable]
    named = [o for o in movable if r.random() < 0.6] or movable[:1]
    relations = []
    for o in named:
        p = witness.parent[o]
        kind = "on" if r.random() < 0.5 or p in ("table",) else "in"
        relations.append({"object": o, kind: p})
    goal = {"format": GOAL_FORMAT, "relations": relations}
    # statuses R3 allows: a drawer may stay open only if its cabinet ends open too
    cab = "closed" if r.random() < 0.7 else "opened"
    drawer = "closed" if cab == "closed" or r.random() < 0.5 else "opened"
    goal["status"] = {"cabinet": cab, "drawer": drawer}
    return initial, goal
