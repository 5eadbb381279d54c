"""Joint trajectories of the arm (``cgplus-trajectory/1``, motion.md "Trajectory file").

Plain values: the executor (:mod:`cgplus.motion.executor`) writes them,
:mod:`cgplus.io.trajectory` reads and saves them, :mod:`cgplus.rules.motion`
judges them (M1-M5).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class SegmentKind(enum.StrEnum):
    """What the arm does along a segment."""

    TRANSIT = "transit"
    APPROACH = "approach"
    RETREAT = "retreat"
    TRANSFER = "transfer"
    OPEN = "open"
    CLOSE = "close"


class MotionStatus(enum.StrEnum):
    """Outcome of execution: every action has a trajectory, or one could not get one."""

    SOLVED = "solved"
    UNREACHABLE = "unreachable"
    TIMEOUT = "timeout"


@dataclass(frozen=True)
class Holding:
    """The held ``object`` and its pose ``grasp`` ``(4, 4)`` in the tool frame."""

    object: str
    grasp: np.ndarray


@dataclass
class Segment:
    """A piece of trajectory serving plan action ``action``.

    ``path`` is ``(m, n)`` joint values (straight lines in joint space between
    rows), ``time`` ``(m,)`` seconds or ``None``; ``gripper`` the finger
    opening (m); ``base`` the index of the base station.
    """

    action: int
    kind: SegmentKind
    path: np.ndarray
    base: int = 0
    holding: Holding | None = None
    gripper: float | None = None
    time: np.ndarray | None = None
    timing: str | None = None
    """How ``time`` was found: ``toppra``, ``toppra-relaxed``, ``toppra-velocity`` or ``constant-speed`` (optional)."""

    @property
    def start(self) -> np.ndarray:
        return self.path[0]

    @property
    def end(self) -> np.ndarray:
        return self.path[-1]

    def length(self) -> float:
        """Path length in joint space (rad)."""
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum()) if len(self.path) > 1 else 0.0


@dataclass
class Trajectory:
    """The arm's motion for a whole plan, or the part found before an action failed."""

    status: MotionStatus
    joints: tuple[str, ...]
    segments: list[Segment] = field(default_factory=list)
    reason: str | None = None
    timings: dict = field(default_factory=dict)
    failures: list[tuple[int, str]] = field(default_factory=list)
    """``(action index, cause)`` of each action that could not be executed (not written to the file)."""
    causes: list = field(default_factory=list)
    """The typed :class:`cgplus.constraints.Failure` of each entry of ``failures`` (not written to the file)."""
    place_poses: dict = field(default_factory=dict)
    """Action index to the place pose ``(4, 4)`` used instead of the plan's (symmetric turns; not in the file)."""

    @property
    def solved(self) -> bool:
        return self.status is MotionStatus.SOLVED

    def duration(self) -> float:
        """Seconds from the first to the last waypoint (0 without times)."""
        return float(sum(s.time[-1] - s.time[0] for s in self.segments if s.time is not None))

    def length(self) -> float:
        return float(sum(s.length() for s in self.segments))
