"""Plan files (``cgplus-plan/1``, formats.md) to and from :class:`cgplus.problem.Plan`.

A plan carries its status (``solved``, ``infeasible`` with a reason, or
``timeout``; the optional ``outcome`` adds the planner's own word, one of
:class:`cgplus.errors.Status`: ``gave-up`` and ``error`` are written as
``timeout``), the actions of a solved plan (``pick``, ``place``, ``open``,
``close``), the goal scene as a complete scene document, and timings.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import InputError, Status
from ..graph import ROOT, ContactGraph
from ..problem import Action, ActionType, Plan
from ..utils import gc_paused
from .files import jsonable, source, write_document
from .models import PLAN_FORMAT, PickDoc, PlaceDoc, PlanDoc, dump, validate
from .scene import pose_doc, scene_from_model, scene_to_doc


def load_plan(path_or_doc: Any, scene: ContactGraph | None = None, file: str | None = None, *, base_dir=None) -> Plan:
    """Read a plan file or document.

    Parameters
    ----------
    path_or_doc : str, path-like or dict
        A plan file (JSON, or YAML by its suffix) or a parsed document.
    scene : ContactGraph, optional
        The scene the plan is for. When given, every object an action names
        must be in it (otherwise it is a plan for another scene), and a
        ``place`` must name a surface its ``on`` object has.
    file : str, optional
        File name to put in error messages.
    base_dir : str or path-like, optional
        Where the mesh paths of ``goal_scene`` start; default the plan's directory.

    Raises
    ------
    InputError
        Bad input, naming the field's JSON path (``$.actions[4].object``).
    """
    with gc_paused():  # a plan's goal scene is a whole scene: read it as load_scene does
        return _load_plan(path_or_doc, scene, file, base_dir)


def _load_plan(path_or_doc: Any, scene: ContactGraph | None, file: str | None, base_dir) -> Plan:
    doc, file, base = source(path_or_doc, PLAN_FORMAT, base_dir, file)
    model = validate(PlanDoc, doc, file)
    actions = []
    for i, a in enumerate(model.actions):
        where = f"$.actions[{i}]"
        if scene is not None:
            _check_ids(a, scene, where, file)
        if isinstance(a, PickDoc):
            actions.append(Action(ActionType.PICK, a.object, source=a.from_))
        elif isinstance(a, PlaceDoc):
            actions.append(Action(ActionType.PLACE, a.object, target=a.on, surface=a.surface, pose=a.pose.matrix()))
        else:
            actions.append(Action(ActionType(a.type), a.object))
    goal_scene = None
    if model.goal_scene is not None:
        goal_scene = scene_from_model(model.goal_scene, base_dir=base, file=file, prefix="$.goal_scene")
    return Plan(
        status=Status(model.outcome or model.status),
        actions=actions,
        reason=model.reason,
        seed=model.seed,
        goal_scene=goal_scene,
        timings=dict(model.timings),
        stats=dict(model.stats),
        execution=None if model.execution is None else dump(model.execution, exclude_none=True),
    )


def _check_ids(a, scene: ContactGraph, where: str, file: str | None) -> None:
    """Every id an action names is an object of ``scene``."""

    def unknown(oid: str, field: str) -> InputError:
        return InputError(
            f"unknown object {oid!r} (not in the scene: is this a plan for another scene?)",
            path=f"{where}.{field}",
            file=file,
        )

    if a.object not in scene.nodes:
        raise unknown(a.object, "object")
    if isinstance(a, PickDoc) and a.from_ != ROOT and a.from_ not in scene.nodes:
        raise unknown(a.from_, "from")
    if isinstance(a, PlaceDoc):
        if a.on != ROOT and a.on not in scene.nodes:
            raise unknown(a.on, "on")
        names = [s.name for s in scene.surfaces_of(a.on)]
        if a.surface not in names:
            raise InputError(f"{a.on!r} has no surface {a.surface!r}", path=f"{where}.surface", file=file)


def action_to_doc(a: Action) -> dict:
    """The record of one action."""
    match a.type:
        case ActionType.PICK:
            return {"type": "pick", "object": a.object, "from": a.source}
        case ActionType.PLACE:
            return {"type": "place", "object": a.object, "on": a.target, "surface": a.surface, "pose": pose_doc(a.pose)}
        case ActionType.OPEN | ActionType.CLOSE:
            return {"type": str(a.type), "object": a.object}
    raise ValueError(f"unknown action type {a.type!r}")


def plan_to_doc(plan: Plan, base_dir=None) -> dict:
    """The ``cgplus-plan/1`` document of ``plan``.

    ``base_dir`` is where the document will live; mesh paths of the goal
    scene are written relative to it (see :func:`cgplus.io.scene.scene_to_doc`).
    """
    doc: dict[str, Any] = {
        "format": PLAN_FORMAT,
        "status": Status(plan.status).file_status,
        "outcome": Status(plan.status).value,
        "reason": plan.reason,
        "seed": None if plan.seed is None else int(plan.seed),
        "actions": [action_to_doc(a) for a in plan.actions],
        "goal_scene": None if plan.goal_scene is None else scene_to_doc(plan.goal_scene, base_dir=base_dir),
        "timings": {str(k): float(v) for k, v in plan.timings.items()},
    }
    if plan.stats:
        doc["stats"] = jsonable(plan.stats)
    if plan.execution is not None:
        doc["execution"] = jsonable(plan.execution)
    return doc


def save_plan(plan: Plan, path) -> None:
    """Write ``plan`` to ``path`` atomically (JSON, or YAML by the suffix).

    Raises
    ------
    TypeError
        When ``plan`` is not a :class:`~cgplus.problem.Plan`.
    IsADirectoryError, FileNotFoundError
        When ``path`` is a directory or its directory does not exist.
    """
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a cgplus Plan, not {type(plan).__name__}")
    write_document(path, plan_to_doc(plan, base_dir=Path(os.fspath(path)).resolve().parent))
