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

    One vocabulary for the Python API, the plan file, ``cgplus batch``'s rows
    and ``cgplus plan``'s exit status (0 solved; 1 infeasible, gave-up or
    timeout; 3 error). formats.md's ``status`` has three words, so
    :attr:`file_status` writes ``GAVE_UP`` and ``ERROR`` as ``timeout`` (no
    answer, no proof) and the plan file's optional ``outcome`` keeps the
    word itself; the ``reason`` says what was tried.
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
