"""Small shared helpers: the one place a seed becomes a generator, deadlines."""

from __future__ import annotations

import time

import numpy as np

from .errors import PlanningTimeout


def rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    """Turn ``seed`` into a numpy Generator (a Generator passes through)."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(0 if seed is None else seed)


class Deadline:
    """A wall-clock budget; ``check()`` raises :class:`PlanningTimeout` once it is spent."""

    def __init__(self, seconds: float | None):
        self.start = time.perf_counter()
        self.seconds = seconds

    def remaining(self) -> float:
        if self.seconds is None:
            return float("inf")
        return self.seconds - (time.perf_counter() - self.start)

    def expired(self) -> bool:
        return self.remaining() <= 0.0

    def check(self) -> None:
        if self.expired():
            raise PlanningTimeout(f"time limit of {self.seconds:g} s reached")
