"""The motion level's two failures: a path that cannot be had, an action that cannot be carried out.

Kept apart from the modules that raise them so that :mod:`.executor` and
:mod:`.articulated` import each other's vocabulary without importing each other.
"""

from __future__ import annotations


class MotionFailure(Exception):
    """No path: ``reason`` says why (invalid start, invalid goal, no path in time)."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


class ActionFailure(Exception):
    """A plan action the arm cannot carry out: ``reason`` for people, ``failure`` the typed cause when known
    (a :class:`cgplus.constraints.Failure`)."""

    def __init__(self, reason: str, failure=None):
        self.reason = reason
        self.failure = failure
        super().__init__(reason)


class OutOfTime(MotionFailure):
    """The outer wall-clock limit ran out during a query (the executor reports ``timeout``)."""
