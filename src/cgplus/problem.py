"""Problem data types shared by every layer: the rough goal, actions, plans.

These are plain values; reading and writing them is :mod:`cgplus.io`, judging
them is :mod:`cgplus.rules`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from .errors import Status
from .graph import ROOT, ContactGraph, ContainerStatus


class RelationKind(enum.StrEnum):
    """A goal relation (formats.md): ``on`` (the parent is exactly) or ``in`` (an ancestor is; ``above`` reads as it)."""

    ON = "on"
    IN = "in"


class ActionType(enum.StrEnum):
    """The four robot actions of a plan (formats.md, ``actions[i].type``)."""

    PICK = "pick"
    PLACE = "place"
    OPEN = "open"
    CLOSE = "close"


@dataclass(frozen=True)
class Relation:
    """A goal relation: ``object`` is ``on`` (parent is exactly) or ``in`` (ancestor is) ``target``."""

    object: str
    kind: RelationKind
    target: str

    def holds(self, g: ContactGraph) -> bool:
        match self.kind:
            case RelationKind.ON:
                return g.parent.get(self.object) == self.target
            case RelationKind.IN:
                return g.is_ancestor(self.target, self.object)

    def __str__(self) -> str:
        return f"{self.object} {self.kind} {self.target}"


@dataclass(frozen=True)
class Goal:
    """The rough goal ``cg_g^+'`` (paper II-C): relations and final container statuses."""

    relations: tuple[Relation, ...] = ()
    status: dict = field(default_factory=dict)

    def unmet(self, g: ContactGraph) -> list[str]:
        """Human-readable list of what does not hold in ``g``."""
        above: dict[str, set] = {}  # each object's ancestors once (a stack of 100 has 4,950 "in" relations)
        out = []
        for r in self.relations:
            if r.kind == RelationKind.IN and r.target != ROOT:
                if r.object not in above:
                    above[r.object] = set(g.ancestors(r.object)) if r.object in g.parent else set()
                ok = r.target in above[r.object]
            else:
                ok = r.holds(g)
            if not ok:
                out.append(str(r))
        out += [f"{c} {s}" for c, s in self.status.items() if g.status.get(c) != s]
        return out


@dataclass(frozen=True)
class Action:
    """A robot action: ``pick`` (``source``), ``place`` (``target``, ``surface``, ``pose``), ``open``, ``close``.

    A plan file names ``source`` ``from`` and ``target`` ``on``; :attr:`from_` and :attr:`on` read them by
    those names.
    """

    type: ActionType
    object: str
    source: str | None = None
    target: str | None = None
    surface: str | None = None
    pose: np.ndarray | None = None

    @property
    def from_(self) -> str | None:
        """``source`` as a plan file names it (``from``): what a ``pick`` lifts the object off."""
        return self.source

    @property
    def on(self) -> str | None:
        """``target`` as a plan file names it (``on``): what a ``place`` puts the object on."""
        return self.target

    def __str__(self) -> str:
        match self.type:
            case ActionType.PICK:
                return f"pick {self.object} from {self.source}"
            case ActionType.PLACE:
                return f"place {self.object} on {self.target}:{self.surface}"
            case ActionType.OPEN | ActionType.CLOSE:
                return f"{self.type} {self.object}"


def apply_action(g: ContactGraph, a: Action) -> None:
    """Carry out ``a`` on ``g`` in place (no checks; :mod:`cgplus.rules` judges)."""
    match a.type:
        case ActionType.PICK:
            g.detach(a.object)
        case ActionType.PLACE:
            g.move_subtree(a.object, a.target, a.surface, a.pose)
        case ActionType.OPEN:
            g.set_status(a.object, ContainerStatus.OPENED)
        case ActionType.CLOSE:
            g.set_status(a.object, ContainerStatus.CLOSED)
        case _:
            raise ValueError(f"unknown action type {a.type!r}")


@dataclass
class Plan:
    """A planner's answer: ``status``, its ``reason``, the actions, the goal scene and timings (s)."""

    status: Status
    actions: list[Action] = field(default_factory=list)
    reason: str | None = None
    seed: int | None = None
    goal_scene: ContactGraph | None = None
    timings: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    execution: dict | None = None
    """How the arm carried the plan out, when it was executed (``status``, ``reason``, ``trajectory`` file)."""

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED
