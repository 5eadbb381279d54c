"""Built-in example problems: the paper's scenarios and scene generators.

Each example is a pair of documents in the formats of ``formats.md``: a
``cgplus-scene/1`` scene and a ``cgplus-goal/1`` goal. The fixed scenarios
are stored as JSON in ``data/`` (built by :mod:`cgplus.examples.scenarios`);
the generators build theirs from a size and a seed.

======================  ============================================  ===========
name                    what                                          paper
======================  ============================================  ===========
``stacking``            N plates into one stack, large to small       V-A, Fig. 4
``wardrobe``            table to drawer in cabinet in wardrobe        V-B, Fig. 5
``two-boxes-cabinet``   two boxes stacked in a closed cabinet         V-C, Fig. 6
``motivation``          box and cylinder in a narrow closed cabinet   Fig. 1
``four-objects``        four objects above a one-footprint pedestal   Fig. 3
``door-blocked``        a box in a cabinet door's swing               motion.md
``random``              random solvable problems (tests, benchmarks)  --
``tabletop-panda``      a Panda stacks blocks, puts a can in a shelf  --
``stacking-panda``      N gripper-sized blocks into one tower (Panda) V-A
``blocksworld``         N cubes in towers on a tight table            --
``wardrobe-mobile``     the wardrobe task for a Panda on two stations V-B
``blocksworld-ipc``     IPC-2000-style towers on a tight table        --
``nested-lunchbox``     a lunchbox must leave a closed cabinet        --
``blocked-door``        a kettle stands where an opened door rests    --
``swing-spot``          the only free spot lies in a door's swing     --
======================  ============================================  ===========
"""

from __future__ import annotations

import copy
import functools
import json
from importlib import resources

from .blocksworld import blocksworld, ipc_like
from .random_scenes import random_problem
from .robot_scenes import stacking_panda, tabletop_panda, wardrobe_mobile
from .stacking import stacking

EXAMPLES: tuple[str, ...] = (
    "stacking",
    "wardrobe",
    "two-boxes-cabinet",
    "motivation",
    "four-objects",
    "door-blocked",
    "random",
    "tabletop-panda",
    "stacking-panda",
    "blocksworld",
    "wardrobe-mobile",
    "blocksworld-ipc",
    "nested-lunchbox",
    "blocked-door",
    "swing-spot",
)
"""Names accepted by :func:`get_example` (and ``cgplus example NAME``)."""

SUMMARIES: dict[str, str] = {
    "stacking": "N plates into one stack, large to small (paper V-A, Fig. 4; --n, --seed)",
    "wardrobe": "table to drawer in cabinet in wardrobe (V-B, Fig. 5)",
    "two-boxes-cabinet": "two boxes stacked in a closed cabinet (V-C, Fig. 6)",
    "motivation": "box and cylinder in a narrow closed cabinet (Fig. 1)",
    "four-objects": "four objects above a one-footprint pedestal (Fig. 3)",
    "door-blocked": "a box stands in a cabinet door's swing (docs/motion.md, doors and drawers)",
    "random": "a random solvable problem (--n objects, --seed)",
    "tabletop-panda": "a Panda stacks blocks and puts a can in a shelf (cgplus execute; docs/motion.md)",
    "stacking-panda": "N gripper-sized blocks into one tower with a Panda (V-A; --n up to 12, --seed)",
    "blocksworld": "N 5 cm cubes rearranged into towers on a tight table (--n, --seed)",
    "wardrobe-mobile": "the wardrobe task for a Panda on two base stations (V-B; docs/motion.md)",
    "blocksworld-ipc": "N cubes, IPC-2000-style random towers, on a table with room for half (--n, --seed)",
    "nested-lunchbox": "a plate into a lunchbox that must end opened, in a cabinet that ends closed (--seed)",
    "blocked-door": "a cup into a cabinet whose door ends opened where a kettle stands (--seed)",
    "swing-spot": "a box onto a table whose only free spot lies in a door's swing (--seed)",
}
"""One line per example, for ``cgplus example --help``."""

_FIXED = ("wardrobe", "two-boxes-cabinet", "motivation", "four-objects", "door-blocked")
_DEFAULT_N = {"stacking": 4, "random": 4, "stacking-panda": 4, "blocksworld": 6, "blocksworld-ipc": 8}


@functools.cache
def _load_fixed(name: str) -> tuple[dict, dict]:
    """Read the stored documents of a fixed scenario (parsed once; callers copy them)."""
    data = resources.files(__package__).joinpath("data")
    scene = json.loads(data.joinpath(f"{name}.scene.json").read_text(encoding="utf-8"))
    goal = json.loads(data.joinpath(f"{name}.goal.json").read_text(encoding="utf-8"))
    return scene, goal


def get_example(name: str, n: int | None = None, seed: int = 0, movers: int | None = None) -> tuple[dict, dict]:
    """Return the scene and goal documents of a built-in example.

    Parameters
    ----------
    name : str
        One of :data:`EXAMPLES`.
    n : int, optional
        Size of a generated example: the number of plates for ``stacking``
        (default 4), of movable objects for ``random`` (default 4), of blocks
        for ``blocksworld`` (default 6) and ``blocksworld-ipc`` (default 8). Ignored by the fixed scenarios.
    seed : int, default 0
        Seed of a generated example. Ignored by the fixed scenarios.
    movers : int, optional
        ``random`` only: at most this many objects move (large scenes where
        few objects move, :func:`random_problem`).

    Returns
    -------
    scene, goal : dict
        Fresh ``cgplus-scene/1`` and ``cgplus-goal/1`` documents; the caller
        may change them freely.

    Raises
    ------
    KeyError
        If ``name`` is not a known example; the message lists the known ones.
    ValueError
        If ``n`` is not a positive integer.

    Examples
    --------
    >>> scene, goal = get_example("motivation")
    >>> goal["status"]
    {'cabinet': 'closed'}
    >>> scene, goal = get_example("stacking", n=6, seed=2)
    >>> len(goal["relations"])
    15
    """
    if name in _FIXED:
        scene, goal = _load_fixed(name)
        return copy.deepcopy(scene), copy.deepcopy(goal)
    size = _DEFAULT_N.get(name) if n is None else n
    if name == "stacking":
        return stacking(size, seed)
    if name == "random":
        return random_problem(size, seed, movers=movers)
    if name == "blocksworld":
        return blocksworld(size, seed)
    if name == "tabletop-panda":
        return tabletop_panda()
    if name == "stacking-panda":
        return stacking_panda(size, seed)
    if name == "wardrobe-mobile":
        return wardrobe_mobile()
    if name == "blocksworld-ipc":
        return ipc_like(size, seed)
    if name in ("nested-lunchbox", "blocked-door", "swing-spot"):
        from . import loops

        return getattr(loops, name.replace("-", "_"))(seed)
    raise KeyError(f"unknown example {name!r}; known examples: {', '.join(EXAMPLES)}")


__all__ = ["EXAMPLES", "blocksworld", "get_example", "random_problem", "stacking"]
