"""Access rules R2 and R3 of formats.md, written once for ``cgplus check`` and the planner.

R2: only movable objects are picked, from their current parent. R3: a pick,
a place, an open or a close needs the containers around it opened (and a
close needs the containers inside closed). Each function lists what stands
in the way as :class:`Blocked` records; an empty list means the action is
allowed. The checker turns them into violations, the topological sort
(paper IV-C) into the reason a step fails.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..graph import ROOT, ContactGraph, ContainerStatus
from ..problem import ActionType


@dataclass(frozen=True)
class Blocked:
    """Why an action is not allowed: ``rule`` (``R2`` or ``R3``), the objects in the way, and a message."""

    rule: str
    objects: tuple[str, ...]
    message: str

    def __str__(self) -> str:
        return self.message


def closed(g: ContactGraph, objs) -> list[str]:
    """The objects of ``objs`` whose status is ``closed``, in order."""
    return [c for c in objs if g.status.get(c) == ContainerStatus.CLOSED]


def closed_around(g: ContactGraph, obj: str) -> list[str]:
    """The closed containers that ``obj`` is inside (formats.md), nearest first."""
    return closed(g, g.containers_of(obj))


def pick_blocked(g: ContactGraph, obj: str, source: str | None = None) -> list[Blocked]:
    """What forbids picking ``obj`` (R2, R3); ``source`` is the ``from`` of the action, when it names one."""
    out = []
    if not g.nodes[obj].movable:
        out.append(Blocked("R2", (obj,), f"{obj} is a fixture and cannot be picked"))
    if source is not None and g.parent.get(obj) != source:
        out.append(Blocked("R2", (obj,), f"{obj} rests on {g.parent.get(obj)}, not on {source}"))
    shut = closed_around(g, obj) if g.parent.get(obj) is not None else []
    if shut:
        out.append(Blocked("R3", tuple(shut), f"{obj} is inside closed {', '.join(shut)}"))
    return out


def place_blocked(g: ContactGraph, target: str, surface: str) -> list[Blocked]:
    """What forbids placing onto surface ``surface`` of ``target`` (R3).

    A ``contain`` surface needs ``target`` opened; any surface needs every
    container ``target`` is inside opened (the top of a closed cabinet is
    reachable, its shelf is not). An unknown surface is not an access matter.
    """
    if target == ROOT:
        return []
    shut = closed_around(g, target)
    try:
        if g.node_surface(target, surface).is_contain and g.status.get(target) == ContainerStatus.CLOSED:
            shut = [target, *shut]
    except KeyError:
        pass
    if not shut:
        return []
    return [Blocked("R3", tuple(shut), f"placing on {target}:{surface} needs {', '.join(shut)} opened")]


def status_blocked(g: ContactGraph, kind: ActionType, c: str) -> list[Blocked]:
    """What forbids ``kind`` (open or close) of ``c`` (R3)."""
    if not g.nodes[c].has_status:
        return [Blocked("R3", (), f"{c} has no status to open or close")]
    out = []
    want = ContainerStatus.CLOSED if kind == ActionType.OPEN else ContainerStatus.OPENED
    if g.status.get(c) != want:
        out.append(Blocked("R3", (), f"{c} is {g.status.get(c)}, cannot {kind}"))
    shut = closed_around(g, c) if g.parent.get(c) is not None else []
    if shut:
        out.append(Blocked("R3", tuple(shut), f"{c} is inside closed {', '.join(shut)}"))
    if kind == ActionType.CLOSE:
        inner = [o for o in g.descendants(c) if g.status.get(o) == ContainerStatus.OPENED and c in g.containers_of(o)]
        if inner:
            out.append(Blocked("R3", tuple(inner), f"{', '.join(inner)} inside {c} must be closed first"))
    return out
