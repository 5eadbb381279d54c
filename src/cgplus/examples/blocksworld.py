"""Blocksworld on a tight table: task planning when free space is scarce (issue 12, item 4).

``n`` cubes of 5 cm stand in towers on a table that has room for only
about half of them side by side: ``k = max(3, ceil(n / 2))`` cells of
6 cm, in one row up to 3 cells and two rows beyond. The goal, as in the
IPC-2000 blocksworld track, names towers: the bottom block ``on`` the table,
every other block ``on`` the one below it. Goal synthesis chooses where the
towers stand; the task planner has to find the temporary space, which is
mostly the tops of other blocks, as in the classical domain.

Solvable by construction: the start and the goal each use at most ``k - 1``
cells, so the goal has a valid configuration on the cells (with a cell to
spare), and between any two such configurations a plan exists that
unstacks onto the free cell and the tops of the other towers (a free place
and two other towers suffice to put any block anywhere, the classical
blocksworld argument).
"""

from __future__ import annotations

import math

import numpy as np

from ..utils import rng
from ._docs import GOAL_FORMAT, SCENE_FORMAT, box, box_top, scene_object, table_object

CUBE = 0.05
"""Edge of a block (m)."""
PITCH = 0.06
"""Distance between neighbouring cells (m): a block and a 1 cm gap."""
TABLE_HEIGHT = 0.75


def table_cells(n: int) -> tuple[int, int]:
    """Rows and columns of the table's cells for ``n`` blocks: room for about half of them."""
    k = max(3, math.ceil(n / 2))
    rows = 1 if k <= 3 else 2
    return rows, math.ceil(k / rows)


def cell_centres(n: int) -> list[tuple[float, float]]:
    """Centres ``(x, y)`` of the table's cells (m, in the table top's frame) for ``n`` blocks."""
    rows, cols = table_cells(n)
    return [((c - (cols - 1) / 2) * PITCH, (r - (rows - 1) / 2) * PITCH) for r in range(rows) for c in range(cols)]


def _towers(names: list[str], most: int, g: np.random.Generator) -> list[list[str]]:
    """A random partition of ``names`` (shuffled) into at most ``most`` towers, bottom first."""
    order = [names[i] for i in g.permutation(len(names))]
    t = int(g.integers(1, min(most, len(order)) + 1))
    cuts = np.sort(g.choice(np.arange(1, len(order)), size=t - 1, replace=False)) if t > 1 else []
    return [list(p) for p in np.split(np.array(order, dtype=object), cuts)]


def blocksworld(n: int, seed: int = 0) -> tuple[dict, dict]:
    """Generate a blocksworld problem with ``n`` blocks on a tight table.

    Parameters
    ----------
    n : int
        Number of blocks, at least 1.
    seed : int, default 0
        Seed of the towers and their cells; the same seed gives the same documents.

    Returns
    -------
    scene : dict
        A ``cgplus-scene/1`` document: fixture ``table`` (swap surface) and
        blocks ``b1`` ... ``bn`` in towers on its cells.
    goal : dict
        A ``cgplus-goal/1`` document of ``on`` relations that name the goal
        towers (a different random partition).

    Raises
    ------
    ValueError
        If ``n`` is not a positive integer.

    Examples
    --------
    >>> scene, goal = blocksworld(4, seed=1)
    >>> [o["id"] for o in scene["objects"]]
    ['table', 'b1', 'b2', 'b3', 'b4']
    >>> len(goal["relations"])
    4
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected a positive integer, got {n!r}")
    n = int(n)
    g = rng(seed)
    rows, cols = table_cells(n)
    cells = cell_centres(n)
    names = [f"b{i}" for i in range(1, n + 1)]
    start = _towers(names, len(cells) - 1, g)
    goal_towers = _towers(names, len(cells) - 1, g)
    where = g.permutation(len(cells))[: len(start)]
    size = (cols * PITCH, rows * PITCH, TABLE_HEIGHT)
    placed: dict[str, dict] = {}
    for tower, cell in zip(start, where):
        x, y = cells[cell]
        for level, b in enumerate(tower):
            placed[b] = scene_object(
                b,
                "block",
                parent="table" if level == 0 else tower[level - 1],
                surface="top",
                xyz=(x, y, TABLE_HEIGHT + CUBE * (level + 0.5)),
                geometry=[box((CUBE, CUBE, CUBE))],
                surfaces=[box_top((CUBE, CUBE, CUBE))],
            )
    scene = {
        "format": SCENE_FORMAT,
        "name": f"blocksworld-{n}",
        "description": (
            f"Blocksworld with {n} blocks of 5 cm (seed {seed}) on a table with room for {rows * cols}: "
            "the other blocks' tops are the temporary space."
        ),
        "swap": ["table"],
        "objects": [table_object(size), *(placed[b] for b in names)],
    }
    relations = []
    for tower in goal_towers:
        relations.append({"object": tower[0], "on": "table"})
        relations.extend({"object": b, "on": below} for below, b in zip(tower, tower[1:]))
    relations.sort(key=lambda r: int(r["object"][1:]))
    return scene, {"format": GOAL_FORMAT, "relations": relations}
