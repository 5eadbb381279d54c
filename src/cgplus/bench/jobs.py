"""What a benchmark sweep runs and what it records: :class:`Job` and :class:`Row` (one CSV row each)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Row:
    n: int
    seed: int
    method: str
    success: bool
    structure_s: float
    poses_s: float
    planning_s: float
    total_s: float
    actions: int
    scenario: str = "stacking"
    checked: bool | None = None
    generations: int | None = None

    def csv(self) -> dict:
        return {
            "n": self.n,
            "seed": self.seed,
            "method": self.method,
            "success": "true" if self.success else "false",
            "structure_s": f"{self.structure_s:.6f}",
            "poses_s": f"{self.poses_s:.6f}",
            "planning_s": f"{self.planning_s:.6f}",
            "total_s": f"{self.total_s:.6f}",
            "actions": self.actions,
            "generations": "" if self.generations is None else self.generations,
        }


@dataclass(frozen=True)
class Job:
    """One benchmark run: an instance (``stacking`` or ``blocksworld`` of size ``n``, or a scenario by name), a seed
    and a method."""

    scenario: str
    n: int | None
    seed: int
    method: str
    time_limit: float
