"""Small shared helpers: the one place a seed becomes a generator, deadlines."""

from __future__ import annotations

import contextlib
import gc
import time

import numpy as np

from .errors import PlanningTimeout


def rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    """Turn ``seed`` into a numpy Generator (a Generator passes through)."""
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(0 if seed is None else seed)


@contextlib.contextmanager
def gc_paused():
    """No cyclic garbage collection inside (the previous state restored after).

    Loading a scene makes hundreds of thousands of small objects that all stay
    alive; the collector would walk them again and again while they are made
    (half the time of reading a 10,000-object file) and free none of them.
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


class Deadline:
    """A wall-clock budget; ``check()`` raises :class:`PlanningTimeout` once it is spent.

    One deadline is made where the clock starts (``cgplus plan`` makes it
    before reading the files) and handed down, so loading, the initial check
    and every phase watch the same clock. ``phase`` names what is
    running, for the timeout's reason.
    """

    def __init__(self, seconds: float | None, start: float | None = None):
        self.start = time.perf_counter() if start is None else start
        self.seconds = seconds
        self.phase = ""

    @classmethod
    def of(cls, limit: float | Deadline | None) -> Deadline:
        """``limit`` itself when it is a Deadline, else a new one of ``limit`` seconds."""
        return limit if isinstance(limit, Deadline) else cls(limit)

    def __format__(self, spec: str) -> str:  # "time limit of {deadline:g} s": the budget in seconds
        return format(float("inf") if self.seconds is None else self.seconds, spec)

    def remaining(self) -> float:
        if self.seconds is None:
            return float("inf")
        return self.seconds - (time.perf_counter() - self.start)

    def expired(self) -> bool:
        return self.remaining() <= 0.0

    def check(self) -> None:
        if self.expired():
            during = f" during {self.phase}" if self.phase else ""
            raise PlanningTimeout(f"time limit of {self.seconds:g} s reached{during}")
