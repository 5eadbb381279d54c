"""One exception hierarchy for cgplus (networkx-style ``exception.py``)."""

from __future__ import annotations

import enum


class CgplusError(Exception):
    """Base class of every error cgplus raises on purpose."""


class InputError(CgplusError, ValueError):
    """A file or document breaks the formats of formats.md.

    ``str(err)`` is the single line the command line prints:
    ``FILE: $.json.path: what is wrong``.
    """

    def __init__(self, message: str, path: str = "$", file: str | None = None):
        self.message = message
        self.path = path
        self.file = file
        super().__init__(str(self))

    def with_file(self, file: str) -> InputError:
        """Return a copy naming ``file`` (for errors raised on parsed documents)."""
        return InputError(self.message, self.path, file if self.file is None else self.file)

    def __str__(self) -> str:
        where = f"{self.file}: " if self.file else ""
        return f"{where}{self.path}: {self.message}"


class InfeasibleGoal(CgplusError):
    """The goal admits no valid configuration or plan; ``reason`` says why."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


class PlanningTimeout(CgplusError):
    """The time limit ran out before an answer was found."""


class Interrupted(CgplusError):
    """The user stopped a search (Ctrl-C)."""


class Status(enum.StrEnum):
    """What a search found (unified-planning style: solved, proven unsolvable and out of time differ).

    ``GAVE_UP`` and ``ERROR`` exist only in memory: a plan file has no such
    status, and :attr:`file_status` writes both as ``timeout`` (no answer, no
    proof); the ``reason`` says which it was.
    """

    SOLVED = "solved"
    """A plan (or goal configuration) that passes ``cgplus check``."""
    INFEASIBLE = "infeasible"
    """Proven: no answer exists; ``reason`` gives the proof."""
    TIMEOUT = "timeout"
    """The time limit ran out first."""
    GAVE_UP = "gave-up"
    """The search spent its own budget (generations, repairs) without an answer or a proof."""
    ERROR = "error"
    """An internal error (a bug in cgplus): never reported as infeasible."""

    @property
    def file_status(self) -> str:
        """The ``status`` written in a cgplus-plan/1 file: ``solved``, ``infeasible`` or ``timeout``."""
        return self.value if self in (Status.SOLVED, Status.INFEASIBLE, Status.TIMEOUT) else Status.TIMEOUT.value
