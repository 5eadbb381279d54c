"""What a lower level learned from a failure, handed back to the levels above it.

The method has three levels: goal synthesis (paper III), task planning (IV)
and the arm's motion (the executor). When a lower level fails on what an
upper one gave it, the failure becomes a constraint here and the upper level
tries again honouring every constraint gathered so far:

- task planning fails on a goal configuration -> :class:`ExcludedStructure`
  (goal synthesis yields another structure from its stream);
- the arm cannot reach a place pose -> :class:`ExcludedRegion` (goal and swap
  poses avoid it);
- the arm's path to an object is blocked by another -> :class:`MoveFirst`
  (an ordering edge for the task planner);
- no grasp of a family, or no station, works for an action ->
  :attr:`Constraints.grasp_families` / :attr:`Constraints.stations`.

This module only holds the records; each level reads the fields it can honour.
It imports nothing of cgplus, so every layer may use it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field


class Cause(enum.StrEnum):
    """Why an action of the arm failed (a typed reason, not only a message)."""

    NO_GRASP = "no-grasp"
    """no grasp of the object fits the gripper"""
    NO_IK_PICK = "no-ik-pick"
    """no inverse kinematics at the pick"""
    NO_IK_PLACE = "no-ik-place"
    """no inverse kinematics at the place"""
    PATH_BLOCKED = "path-blocked"
    """no collision-free path; :attr:`Failure.blocker` names the object in the way when known"""
    OUT_OF_REACH = "out-of-reach"
    """out of reach of every base station"""
    NO_HANDLE = "no-handle"
    """a door or drawer cannot be taken by its handle"""
    TIMEOUT = "timeout"
    """the time limit ran out"""
    CHECK = "check"
    """the trajectory found breaks a rule of its own check (M1-M5): another seed may do better"""


@dataclass(frozen=True)
class Failure:
    """One failed action of a plan, with its typed cause."""

    action: int
    cause: Cause
    object: str
    reason: str
    blocker: str | None = None
    """the object found in the way (``PATH_BLOCKED``, or the neighbour that stops every grasp)"""
    pose: tuple | None = None
    """the world xyz of the pick or place that failed, when there is one"""


@dataclass(frozen=True)
class ExcludedStructure:
    """A goal structure the task planner could not order: a set of (child, parent, surface)."""

    edges: frozenset
    reason: str = ""


@dataclass(frozen=True)
class ExcludedRegion:
    """No goal or intermediate pose of ``object`` within ``radius`` of ``center`` (world xyz)."""

    object: str
    center: tuple[float, float, float]
    radius: float
    reason: str = ""


@dataclass(frozen=True)
class MoveFirst:
    """``blocker`` must be moved away before ``object`` is picked or placed."""

    blocker: str
    object: str
    reason: str = ""


@dataclass
class Constraints:
    """Every constraint learned so far; :attr:`version` changes on each addition."""

    structures: list[ExcludedStructure] = field(default_factory=list)
    regions: list[ExcludedRegion] = field(default_factory=list)
    move_first: list[MoveFirst] = field(default_factory=list)
    grasp_families: dict[str, set[str]] = field(default_factory=dict)
    """object -> grasp families ruled out for it"""
    stations: dict[str, set[int]] = field(default_factory=dict)
    """object -> base stations ruled out for its actions"""
    version: int = 0

    def __bool__(self) -> bool:
        return bool(self.structures or self.regions or self.move_first or self.grasp_families or self.stations)

    def add(self, item: ExcludedStructure | ExcludedRegion | MoveFirst) -> bool:
        """Add one constraint; False when it was known already (nothing new was learned)."""
        bucket = {ExcludedStructure: self.structures, ExcludedRegion: self.regions, MoveFirst: self.move_first}[
            type(item)
        ]
        if item in bucket:
            return False
        bucket.append(item)
        self.version += 1
        return True

    def exclude_grasp_family(self, obj: str, family: str) -> bool:
        """Rule out one grasp family for ``obj``; False when it was ruled out already."""
        have = self.grasp_families.setdefault(obj, set())
        if family in have:
            return False
        have.add(family)
        self.version += 1
        return True

    def exclude_station(self, obj: str, base: int) -> bool:
        """Rule out one base station for the actions on ``obj``; False when it was ruled out already."""
        have = self.stations.setdefault(obj, set())
        if base in have:
            return False
        have.add(base)
        self.version += 1
        return True

    def regions_of(self, obj: str) -> list[ExcludedRegion]:
        """The excluded regions of one object."""
        return [r for r in self.regions if r.object == obj]
