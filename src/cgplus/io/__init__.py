"""Reading and writing the scene, goal and plan files of formats.md.

Bad input raises :class:`cgplus.errors.InputError`, whose ``str()`` is the one
line the command line prints: the file, the JSON path of the field, and what
is wrong.
"""

from .files import atomic_write_bytes, atomic_write_text
from .goal import goal_to_doc, load_goal, save_goal
from .plan import load_plan, plan_to_doc, save_plan
from .scene import load_scene, save_scene, scene_to_doc

_LAZY = {"load_trajectory", "save_trajectory", "trajectory_to_doc"}
"""Names imported on first use: trajectories bring the robot model, which ``plan`` and ``check`` need not load."""


def __getattr__(name: str):
    if name in _LAZY:
        from . import trajectory

        return getattr(trajectory, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "load_scene",
    "save_scene",
    "scene_to_doc",
    "load_goal",
    "save_goal",
    "goal_to_doc",
    "load_plan",
    "save_plan",
    "plan_to_doc",
    "load_trajectory",
    "save_trajectory",
    "trajectory_to_doc",
    "atomic_write_text",
    "atomic_write_bytes",
]
