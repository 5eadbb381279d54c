"""Goal files (``cgplus-goal/1``, formats.md) to and from :class:`cgplus.problem.Goal`.

A goal is the rough goal of the method (paper II-C): relations ``on`` (the
parent is exactly that object) and ``in`` / ``above`` (that object is an
ancestor), and final container statuses.
"""

from __future__ import annotations

from typing import Any

from ..errors import InputError
from ..graph import ROOT, ContactGraph, ContainerStatus
from ..problem import Goal, Relation, RelationKind
from .files import source, write_document
from .models import GOAL_FORMAT, GoalDoc, validate


def load_goal(path_or_doc: Any, scene: ContactGraph | None = None, file: str | None = None) -> Goal:
    """Read a goal file or document.

    Parameters
    ----------
    path_or_doc : str, path-like or dict
        A goal file (JSON, or YAML by its suffix) or a parsed document.
    scene : ContactGraph, optional
        The scene the goal is for. When given, every id must name one of its
        objects (``scene`` is allowed as a target: "on scene" is on the
        ground), an object may not be related to itself, and ``status`` may
        only name objects that have one.
    file : str, optional
        File name to put in error messages.

    Raises
    ------
    InputError
        Bad input, naming the field's JSON path (``$.relations[3].object``).
    """
    doc, file, _ = source(path_or_doc, GOAL_FORMAT, None, file)
    model = validate(GoalDoc, doc, file)
    relations = tuple(
        Relation(r.object, RelationKind.ON if r.kind == "on" else RelationKind.IN, r.target) for r in model.relations
    )
    goal = Goal(relations=relations, status={c: ContainerStatus(s) for c, s in model.status.items()})
    check_goal(goal, scene, file, fields=[r.field for r in model.relations])
    return goal


def check_goal(goal: Goal, scene: ContactGraph | None = None, file: str | None = None, fields=None) -> Goal:
    """``goal`` itself if it makes sense (for ``scene``, when given); else the :class:`InputError` of its first fault.

    The faults are those of :func:`load_goal`, named by the JSON path the goal's document would have
    (``$.relations[2].object``, ``$.status.drawer``); ``fields`` are the names the document used for each
    relation's target (``on``, ``in`` or ``above``; default ``on`` / ``in`` by the relation's kind).
    """
    for i, r in enumerate(goal.relations):
        where = f"$.relations[{i}]"
        field = fields[i] if fields is not None else ("on" if r.kind == RelationKind.ON else "in")
        if r.object == r.target:
            raise InputError(f"{r.object!r} cannot be {field} itself", path=f"{where}.{field}", file=file)
        if scene is not None:
            if r.object not in scene.nodes:
                raise InputError(f"unknown object {r.object!r} (not in the scene)", path=f"{where}.object", file=file)
            if r.target != ROOT and r.target not in scene.nodes:
                raise InputError(f"unknown object {r.target!r} (not in the scene)", path=f"{where}.{field}", file=file)
    for oid, value in goal.status.items():
        if value not in tuple(ContainerStatus):
            raise InputError(f"must be 'opened' or 'closed', got {value!r}", path=f"$.status.{oid}", file=file)
        if scene is None:
            continue
        if oid not in scene.nodes:
            raise InputError(f"unknown object {oid!r} (not in the scene)", path=f"$.status.{oid}", file=file)
        if not scene.nodes[oid].has_status:
            raise InputError(
                f"{oid!r} has no status (only a container with a status opens and closes)",
                path=f"$.status.{oid}",
                file=file,
            )
    return goal


def goal_to_doc(goal: Goal) -> dict:
    """The ``cgplus-goal/1`` document of ``goal`` (``above`` is written as ``in``)."""
    return {
        "format": GOAL_FORMAT,
        "relations": [{"object": r.object, str(r.kind): r.target} for r in goal.relations],
        "status": {c: str(s) for c, s in goal.status.items()},
    }


def save_goal(goal: Goal, path) -> None:
    """Write ``goal`` to ``path`` atomically (JSON, or YAML by the suffix)."""
    if not isinstance(goal, Goal):
        raise TypeError(f"goal must be a cgplus Goal (cgplus.load_goal), not {type(goal).__name__}")
    write_document(path, goal_to_doc(goal))
