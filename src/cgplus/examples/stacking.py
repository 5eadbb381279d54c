"""The plate-stacking generator of the scaling benchmark (paper V-A, Fig. 4).

N plates (short cylinders) of distinct radii start at random, non-overlapping
places on a table; the goal asks every smaller plate to end ``above`` every
larger one, the paper's pair-wise size constraint, which admits one supporting
structure only: a single stack with the largest plate on the table.

Sizes follow the authors' demo for N <= 10 (radius 0.20 - 0.02 (i - 1) m,
height 0.02 m, a 1.5 x 1.5 m table). Beyond that:

- radii are spread evenly from 0.20 down to 0.03 m, so they stay distinct;
- the height stays 0.02 m while the stack is at most 1 m tall (N <= 50) and
  shrinks to 1 / N m beyond, so that 100 plates still stack within 1 m;
- the table grows, keeping the plates' total area at most a quarter of its top
  (for N <= 10 that is always the demo's 1.5 m; 20 plates need 2 m, 100
  plates 4.44 m), so that random placement stays easy.
"""

from __future__ import annotations

import math

import numpy as np

from ..utils import rng
from ._docs import GOAL_FORMAT, SCENE_FORMAT, cylinder, cylinder_top, scene_object, table_object

DEMO_MAX_N = 10
"""Up to this many plates, the radii and table are the authors' demo ones."""
TABLE_SIDE = 1.5
TABLE_HEIGHT = 0.75
PLATE_HEIGHT = 0.02
MAX_STACK = 1.0
"""Tallest stack (m) before plates get thinner than :data:`PLATE_HEIGHT`."""
R_LARGEST, R_SMALLEST = 0.20, 0.03
COVERAGE = 0.25
"""Largest fraction of the table top that the plates may cover."""
GAP = 0.005
"""Clearance (m) between plates, and between a plate and the table's edge."""
_TRIES = 4000
PAIRWISE_MAX_N = 100
"""Up to this many plates the goal lists every pair, as the paper states it; beyond, the chain."""
MAX_N = 10_000
"""Most plates generated: the scene file (16 MB) stays under the 50 MB that cgplus reads."""


def plate_radii(n: int) -> np.ndarray:
    """Radii of plates 1..n, largest first (m).

    Parameters
    ----------
    n : int
        Number of plates, at least 1.

    Returns
    -------
    (n,) float
        ``0.20 - 0.02 (i - 1)`` for ``n <= 10`` (the demo); evenly spaced from
        0.20 to 0.03 for larger ``n``.
    """
    if n <= DEMO_MAX_N:
        return R_LARGEST - 0.02 * np.arange(n)
    return np.linspace(R_LARGEST, R_SMALLEST, n)


def plate_height(n: int) -> float:
    """Plate thickness (m): 0.02, or thinner so that ``n`` plates stack within 1 m."""
    return min(PLATE_HEIGHT, MAX_STACK / n)


def table_side(radii: np.ndarray) -> float:
    """Side of the square table (m): the demo's 1.5, or more (rounded up to the
    centimetre) so that the plates cover at most 25 % of it."""
    area = math.pi * float(np.sum(radii**2))
    return max(TABLE_SIDE, math.ceil(100.0 * math.sqrt(area / COVERAGE)) / 100.0)


def _place(radii: np.ndarray, side: float, g: np.random.Generator) -> np.ndarray | None:
    """Random non-overlapping centres, largest plate first; ``None`` if one does not fit."""
    centres = np.empty((len(radii), 2))
    for k, r in enumerate(radii):
        half = side / 2.0 - r - GAP
        for _ in range(_TRIES):
            c = g.uniform(-half, half, size=2)
            d = np.hypot(*(centres[:k] - c).T)
            if np.all(d >= radii[:k] + r + GAP):
                centres[k] = c
                break
        else:
            return None
    return centres


def stacking(n: int, seed: int = 0) -> tuple[dict, dict]:
    """Generate the plate-stacking problem with ``n`` plates (paper V-A).

    Parameters
    ----------
    n : int
        Number of plates, at least 1. The benchmark uses 2, 4, 6, 8, 10 (the
        paper) and 20, 50, 100.
    seed : int, default 0
        Seed of the random placement; the same seed gives the same documents.

    Returns
    -------
    scene : dict
        A ``cgplus-scene/1`` document: a fixture ``table`` and plates
        ``plate_1`` (largest) ... ``plate_n`` standing on it, each offering
        its top cap as support surface ``top``.
    goal : dict
        A ``cgplus-goal/1`` document with ``{"object": plate_j, "above":
        plate_i}`` for every ``i < j``: n (n - 1) / 2 relations, for up to
        :data:`PAIRWISE_MAX_N` plates; beyond, the equivalent chain (``above``
        is transitive) ``plate_j above plate_{j-1}``: n - 1 relations, so the
        goal stays linear in n (2,000 plates made a 2-million-line
        goal that ``cgplus plan`` would not read).

    Raises
    ------
    ValueError
        If ``n`` is not a positive integer, or more than :data:`MAX_N`.

    Examples
    --------
    >>> scene, goal = stacking(3, seed=1)
    >>> [o["id"] for o in scene["objects"]]
    ['table', 'plate_1', 'plate_2', 'plate_3']
    >>> len(goal["relations"])
    3
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected a positive integer, got {n!r}")
    if n > MAX_N:
        raise ValueError(f"n: at most {MAX_N} plates (the scene file must stay readable), got {n}")
    n = int(n)
    g = rng(seed)
    radii = plate_radii(n)
    h = plate_height(n)
    side = table_side(radii)
    centres = _place(radii, side, g)
    while centres is None:  # practically never at 25 % coverage; grow and redraw
        side = round(side * 1.1, 2)
        centres = _place(radii, side, g)

    size = (side, side, TABLE_HEIGHT)
    objects = [table_object(size)]
    for i, (r, (x, y)) in enumerate(zip(radii, centres), start=1):
        objects.append(
            scene_object(
                f"plate_{i}",
                "plate",
                parent="table",
                surface="top",
                xyz=(x, y, TABLE_HEIGHT + h / 2.0),
                geometry=[cylinder(r, h)],
                surfaces=[cylinder_top(r, h)],
            )
        )
    scene = {
        "format": SCENE_FORMAT,
        "name": f"stacking-{n}",
        "description": (
            f"Paper V-A: stack {n} plates from large to small (seed {seed}); every smaller "
            "plate must end above every larger one, which leaves one structure: a single stack."
        ),
        "swap": ["table"],
        "objects": objects,
    }
    if n <= PAIRWISE_MAX_N:
        pairs = ((i, j) for i in range(1, n + 1) for j in range(i + 1, n + 1))
    else:
        pairs = ((j - 1, j) for j in range(2, n + 1))
    goal = {"format": GOAL_FORMAT, "relations": [{"object": f"plate_{j}", "above": f"plate_{i}"} for i, j in pairs]}
    return scene, goal
