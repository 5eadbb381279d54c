"""Checks of the public API's arguments: a wrong one is a ``TypeError`` or ``ValueError`` naming it.

The command line checks its own arguments (argparse types); these are for
callers of :func:`cgplus.plan` and friends, so that ``time_limit=-1`` or a
scene given as a file name is answered at the call, not deep in the search.
"""

from __future__ import annotations

import math
import numbers
import os
from typing import Any

import numpy as np


def scene_arg(scene: Any, name: str = "scene"):
    """A :class:`~cgplus.graph.ContactGraph`: given, or read from a path or a parsed document."""
    from .graph import ContactGraph

    if isinstance(scene, ContactGraph):
        return scene
    if isinstance(scene, (str, os.PathLike, dict)):
        from .io import load_scene

        return load_scene(scene)
    raise TypeError(f"{name} must be a ContactGraph, a scene file path or a scene document, not {type(scene).__name__}")


def goal_arg(goal: Any, scene, name: str = "goal"):
    """A :class:`~cgplus.problem.Goal`: given, or read (and checked against ``scene``) from a path or a document."""
    from .problem import Goal

    if isinstance(goal, Goal):  # made in Python: checked against the scene as a goal file would be
        from .io.goal import check_goal

        return check_goal(goal, scene)
    if isinstance(goal, (str, os.PathLike, dict)):
        from .io import load_goal

        return load_goal(goal, scene)
    raise TypeError(f"{name} must be a Goal, a goal file path or a goal document, not {type(goal).__name__}")


def seed_arg(seed: Any, name: str = "seed") -> int:
    """A non-negative integer seed (numpy integers too; not a bool)."""
    if isinstance(seed, bool) or not isinstance(seed, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be a non-negative integer, not {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {seed}")
    return int(seed)


def time_limit_arg(time_limit: Any, name: str = "time_limit") -> float | None:
    """Seconds > 0, or ``None`` (or infinity) for no limit."""
    if time_limit is None:
        return None
    if isinstance(time_limit, bool) or not isinstance(time_limit, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"{name} must be a number of seconds or None, not {type(time_limit).__name__}")
    t = float(time_limit)
    if math.isnan(t) or t <= 0:
        raise ValueError(f"{name} must be a positive number of seconds or None, got {time_limit!r}")
    return None if math.isinf(t) else t


def callable_arg(f: Any, name: str):
    """``None`` or a callable."""
    if f is not None and not callable(f):
        raise TypeError(f"{name} must be callable or None, not {type(f).__name__}")
    return f
