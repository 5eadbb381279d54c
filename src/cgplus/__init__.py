"""cgplus: sequential manipulation planning on a 3D scene graph (contact graph+).

Implements Jiao et al., *Sequential Manipulation Planning on Scene Graph*:
the cg+ representation (section II), goal configuration synthesis by a genetic
algorithm and a stochastic pose optimiser (section III), and task planning by
graph edit operations, temporal dependencies and a topological sort
(section IV).

>>> import cgplus
>>> scene, goal = cgplus.load_example("motivation")          # doctest: +SKIP
>>> plan = cgplus.plan(scene, goal, seed=0)                    # doctest: +SKIP
>>> cgplus.check(scene, plan, goal)                            # doctest: +SKIP
[]
"""

from .errors import CgplusError, InfeasibleGoal, InputError, PlanningTimeout, Status

__version__ = "0.1.0"

__all__ = [
    "load_scene",
    "load_goal",
    "load_plan",
    "save_scene",
    "save_goal",
    "save_plan",
    "load_example",
    "synthesize_goal",
    "plan",
    "replan",
    "check",
    "check_scene",
    "simulate",
    "execute",
    "check_trajectory",
    "load_trajectory",
    "save_trajectory",
    "infer",
    "import_urdf",
    "compose",
    "Action",
    "Goal",
    "Plan",
    "Relation",
    "Status",
    "CgplusError",
    "InputError",
    "InfeasibleGoal",
    "PlanningTimeout",
]


def __getattr__(name):  # heavy modules (numpy first) load on first use, so Ctrl-C at start-up reaches the CLI
    if name in ("Action", "Goal", "Plan", "Relation"):
        from . import problem

        return getattr(problem, name)
    if name in ("load_scene", "load_goal", "load_plan", "save_scene", "save_goal", "save_plan"):
        from . import io

        return getattr(io, name)
    if name == "synthesize_goal":
        from .goal import synthesize_goal

        return synthesize_goal
    if name == "plan":
        from .pipeline import plan

        return plan
    if name == "replan":  # the module is cgplus.replanning, so that this name stays the function
        from .replanning import replan

        return replan
    if name == "check":
        from .rules import check_plan

        return check_plan
    if name == "check_scene":
        from .rules import check_scene

        return check_scene
    if name == "simulate":
        from .sim import simulate

        return simulate
    if name == "execute":
        from .motion.executor import execute

        return execute
    if name == "check_trajectory":
        from .rules.motion import check_trajectory

        return check_trajectory
    if name in ("load_trajectory", "save_trajectory"):
        from . import io

        return getattr(io, name)
    if name == "import_urdf":  # the asset imported, placed, and its joints that the rules reject frozen
        from .compose import import_asset

        return import_asset
    if name == "compose":
        from .compose import compose

        return compose
    if name == "load_example":
        return load_example
    raise AttributeError(f"module 'cgplus' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))


def infer(scene, snap: float | None = None):
    """Supports from geometry (``cgplus infer``), snapped onto them with ``snap=TOL`` (metres).

    ``scene`` is a :class:`~cgplus.graph.ContactGraph`, a scene file path or a scene document. Returns a
    :class:`~cgplus.graph.snap.SnapReport`: ``.scene`` (the scene, snapped when asked), ``.corrections``
    and ``.lines()`` (what snapping changed), ``.unassigned`` (objects resting on nothing, with their
    nearest surface).
    """
    from ._args import scene_arg
    from .graph.snap import infer_scene

    return infer_scene(scene_arg(scene), snap)


def load_example(name: str, n: int | None = None, seed: int = 0):
    """A built-in example as ``(ContactGraph, Goal)``; see :mod:`cgplus.examples`."""
    from .examples import get_example
    from .io import load_goal, load_scene

    scene_doc, goal_doc = get_example(name, n=n, seed=seed)
    scene = load_scene(scene_doc)
    return scene, load_goal(goal_doc, scene)
