"""Blocksworld on a tight table: task planning when free space is scarce.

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


def blocksworld(
    n: int | None = None,
    seed: int = 0,
    *,
    initial: list[list[str]] | None = None,
    goal: list[list[str]] | None = None,
    cells: int | None = None,
    goal_on_table: bool = True,
) -> tuple[dict, dict]:
    """Generate a blocksworld problem with ``n`` blocks on a tight table.

    Parameters
    ----------
    n : int, optional
        Number of blocks, at least 1 (with ``initial``: their number, which it may omit).
    seed : int, default 0
        Seed of the towers and their cells; the same seed gives the same documents.
    initial, goal : list of list of str, optional
        IPC-style states as towers of block names, bottom first (``[["a", "b"], ["c"]]``: ``b`` on
        ``a``, ``a`` and ``c`` on the table); a goal may leave blocks out (it names only the ``on``
        relations of its towers, as IPC-2000 goals do). Random partitions when not given.
    cells : int, optional
        Cells of the table (default ``max(3, ceil(n / 2))``, and at least the initial towers).
    goal_on_table : bool, default True
        Whether the goal also puts each goal tower's bottom block ``on`` the table
        (IPC-2000 goals leave it free: ``False``).

    Returns
    -------
    scene : dict
        A ``cgplus-scene/1`` document: fixture ``table`` (swap surface) and
        the blocks (``b1`` ... ``bn`` unless named) in towers on its cells.
    goal : dict
        A ``cgplus-goal/1`` document of ``on`` relations that name the goal towers.

    Raises
    ------
    ValueError
        If ``n`` is not a positive integer, or the towers are not a partition of the blocks.

    Examples
    --------
    >>> scene, goal = blocksworld(4, seed=1)
    >>> [o["id"] for o in scene["objects"]]
    ['table', 'b1', 'b2', 'b3', 'b4']
    >>> len(goal["relations"])
    4
    >>> _, goal = blocksworld(initial=[["a", "b"], ["c"]], goal=[["c", "b", "a"]], goal_on_table=False)
    >>> [(r["object"], r["on"]) for r in goal["relations"]]
    [('a', 'b'), ('b', 'c')]
    """
    g = rng(seed)
    if initial is not None:
        names = [b for t in initial for b in t]
        if len(set(names)) != len(names) or any(not t for t in initial):
            raise ValueError("initial: towers must be non-empty and name each block once")
        if n is not None and n != len(names):
            raise ValueError(f"n: {n} blocks, but the initial towers hold {len(names)}")
        n = len(names)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected a positive integer, got {n!r}")
    n = int(n)
    names = [b for t in initial for b in t] if initial is not None else [f"b{i}" for i in range(1, n + 1)]
    if goal is not None:
        used = [b for t in goal for b in t]
        if len(set(used)) != len(used) or not set(used) <= set(names) or any(not t for t in goal):
            raise ValueError("goal: towers must be non-empty and name each block of the scene at most once")
    k = max(3, math.ceil(n / 2)) if cells is None else int(cells)
    if initial is not None:
        k = max(k, len(initial))
    rows, cols = table_cells(2 * k)  # the cells of 2k blocks: room for k
    start = [list(t) for t in initial] if initial is not None else _towers(names, rows * cols - 1, g)
    cells_xy = [((c - (cols - 1) / 2) * PITCH, (r - (rows - 1) / 2) * PITCH) for r in range(rows) for c in range(cols)]
    goal_towers = [list(t) for t in goal] if goal is not None else _towers(names, len(cells_xy) - 1, g)
    where = g.permutation(len(cells_xy))[: len(start)]
    size = (cols * PITCH, rows * PITCH, TABLE_HEIGHT)
    placed: dict[str, dict] = {}
    for tower, cell in zip(start, where):
        x, y = cells_xy[cell]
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
        if goal_on_table:
            relations.append({"object": tower[0], "on": "table"})
        relations.extend({"object": b, "on": below} for below, b in zip(tower, tower[1:]))
    order = {b: i for i, b in enumerate(names)}
    relations.sort(key=lambda r: order[r["object"]])
    return scene, {"format": GOAL_FORMAT, "relations": relations}


def ipc_like(n: int, seed: int = 0, *, goal_on_table: bool = False) -> tuple[dict, dict]:
    """An IPC-2000-style instance of ``n`` blocks on a table that holds about half of them.

    The initial and the goal state are random partitions into at most
    ``max(3, ceil(n / 2))`` towers (the table's cells); the goal names the
    ``on`` relations of its towers (IPC-2000 goals leave the bottoms free;
    ``goal_on_table`` puts them on the table, which every cell may then be
    needed for). Solvable by construction: both states stand on the cells,
    and there are at least three; a full table frees a cell by taking one
    tower apart onto the others' tops, and with a free cell and two others
    any towers can be rebuilt in any order (the Towers of Hanoi without
    their size rule), so a plan exists between any two such states.

    Examples
    --------
    >>> scene, goal = ipc_like(6, seed=2)
    >>> len([o for o in scene["objects"] if o["class"] == "block"])
    6
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected a positive integer, got {n!r}")
    g = rng(seed)
    names = [f"b{i}" for i in range(1, int(n) + 1)]
    k = max(3, math.ceil(n / 2))
    initial = _towers(names, k, g)
    goal = _towers(names, k, g)
    return blocksworld(initial=initial, goal=goal, cells=k, seed=seed, goal_on_table=goal_on_table)


def parse_ipc(text: str) -> tuple[list[list[str]], list[list[str]]]:
    """The initial and goal towers (bottom first) of an IPC blocksworld problem in PDDL.

    Reads the ``:init`` facts ``(on x y)`` and ``(ontable x)`` and the ``:goal``
    facts ``(on x y)`` (and ``(ontable x)``, if any); names are lower-cased.
    A goal tower is a maximal chain of ``on`` facts; blocks the goal does not
    name are left out.

    Raises
    ------
    ValueError
        When the text has no ``:init`` or ``:goal``, or its ``on`` facts do not form towers.

    Examples
    --------
    >>> parse_ipc("(define (problem p) (:init (ontable a) (on b a) (ontable c)) (:goal (and (on a c))))")
    ([['a', 'b'], ['c']], [['c', 'a']])
    """
    import re

    low = text.lower()
    i, j = low.find("(:init"), low.find("(:goal")
    if i < 0 or j < 0:
        raise ValueError("text: not an IPC problem (no :init or :goal)")
    init, goal = (low[i:j], low[j:]) if i < j else (low[i:], low[j:i])
    fact = re.compile(r"\(\s*(on|ontable)\s+([^\s()]+)(?:\s+([^\s()]+))?\s*\)")

    def towers(part: str, complete: bool) -> list[list[str]]:
        on: dict[str, str] = {}
        blocks: list[str] = []
        for kind, x, y in fact.findall(part):
            for b in (x, y) if kind == "on" else (x,):
                if b not in blocks:
                    blocks.append(b)
            if kind == "on":
                if x in on or y in on.values():
                    raise ValueError(f"text: {x} on {y} breaks a tower")
                on[x] = y
        above = {y: x for x, y in on.items()}
        out = []
        for b in blocks:
            if b in on:
                continue
            tower = [b]
            while tower[-1] in above:
                tower.append(above[tower[-1]])
            out.append(tower)
        if sum(map(len, out)) != len(blocks):
            raise ValueError("text: the on facts form a cycle")
        return out if complete else [t for t in out if len(t) > 1]

    return towers(init, True), towers(goal, False)
