"""The process around a command: exit statuses, the clock, the alarm behind ``--time-limit``, signals, the collector.

Exit statuses follow the formats (docs): 0 success, 1 a negative answer
(invalid, infeasible, timeout or gave up, something moved), 2 bad input (one
line naming the file, the JSON path and the problem), 3 an internal error (a
bug in cgplus, never reported as infeasible), 130 interrupted.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import time
from pathlib import Path

EXIT_OK, EXIT_NO, EXIT_BAD, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

EXIT_STATUS = """\
exit status:
  0    success: solved, valid, nothing moved, written
  1    a negative answer: infeasible, timeout or gave up (plan; the plan file is
       still written, with its reason), invalid (check), something moved
       (simulate), an object resting on nothing (infer)
  2    bad input: one line naming the file, the JSON path of the field and what
       is wrong; also an unusable output path or a missing optional dependency
  3    internal error: a bug in cgplus (CGPLUS_DEBUG=1 shows the traceback)
  130  interrupted (Ctrl-C)
"""


def exit_status(exc: BaseException) -> int | None:
    """Print the one line of a command's failure and return its exit status (``None``: re-raise it, a bug under
    ``CGPLUS_DEBUG=1``)."""
    from .._optional import MissingDependency
    from ..errors import CgplusError, InputError
    from .output import err

    if isinstance(exc, InputError):
        err(str(exc))
        return EXIT_BAD
    if isinstance(exc, KeyboardInterrupt):
        err("cgplus: interrupted")
        return EXIT_INTERRUPTED
    if isinstance(exc, MissingDependency):  # this command cannot run here: no answer, no traceback
        err(f"cgplus: {exc}")
        return EXIT_BAD
    if isinstance(exc, CgplusError):
        err(f"cgplus: {exc}")
        return EXIT_NO
    if isinstance(exc, (MemoryError, RecursionError)):  # cgplus ran out, not the input's fault: internal
        err(f"cgplus: internal error: {type(exc).__name__}: {exc or 'out of memory'} (please report it)")
        return EXIT_INTERNAL
    if isinstance(exc, BrokenPipeError):  # the reader went away (| head)
        err(f"cgplus: {type(exc).__name__}: {exc}")
        return EXIT_BAD
    if isinstance(exc, OSError):  # e.g. the output cannot be written (disk full, permissions)
        where = f"{exc.filename}: " if exc.filename else ""
        err(f"cgplus: {where}{exc.strerror or exc}")
        return EXIT_BAD
    if os.environ.get("CGPLUS_DEBUG"):
        return None
    # a bug: one line, never a traceback, and never "infeasible"
    err(f"cgplus: internal error: {type(exc).__name__}: {exc} (a bug in cgplus; CGPLUS_DEBUG=1 shows the traceback)")
    return EXIT_INTERNAL


def process_start() -> float:
    """``perf_counter()`` at the moment this process was started (Linux), else now.

    ``--time-limit`` counts from the start of the process, the interpreter's
    own start-up and the imports before this module included, as a caller
    timing the command sees it.
    """
    now = time.perf_counter()
    try:
        with open("/proc/self/stat", "rb") as fh:
            ticks = int(fh.read().rsplit(b")", 1)[1].split()[19])  # field 22: start time, in clock ticks since boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0.0 <= age < 60.0 else now  # a process that exec'd long ago is a host, not the command


STARTED = [process_start()]
"""The process's clock for ``--time-limit`` (imports count); the first :func:`cgplus.cli.main` takes it."""


def is_the_program() -> bool:
    """Whether this process is ``cgplus`` itself (the console script or ``python -m cgplus[.cli]``), not a host."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    return Path(sys.argv[0]).name == "cgplus" or getattr(spec, "name", None) in (
        "cgplus.cli.__main__",
        "cgplus.__main__",
    )


def tune_for_the_program() -> None:
    """Settings of a short-lived ``cgplus`` process, made before numpy loads (not for a host calling ``main``)."""
    # one BLAS thread, as cgplus multiplies 4 x 4 matrices; OpenBLAS's helper threads otherwise spin for a third
    # of plan's CPU time on two cores
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # a short-lived process of many small objects: young collections a seventieth as often (8-19 % of the CPU
    # time of plan at 10-100 plates); cycles are still collected
    gc.set_threshold(50_000, 20, 100)


def load_frozen(load, *args, **kwargs):
    """``load(*args, **kwargs)``; run as the program, its result frozen out of the garbage collector.

    What is loaded lives as long as the process: frozen, the collector never
    walks it again. Until then no collection at all, not even when a timeout
    unwinds the loading (one pass over a 40,000-object scene takes seconds,
    and the process is about to end).
    """
    if not is_the_program():
        return load(*args, **kwargs)
    gc.disable()
    out = load(*args, **kwargs)
    gc.freeze()
    gc.enable()
    return out


def preload() -> None:
    """Import the scientific stack with Ctrl-C held back until it is loaded.

    Some libraries swallow a ``KeyboardInterrupt`` raised while they import
    (trimesh wraps optional imports in ``except BaseException``), after which
    a long search would run on; held back, the signal arrives just after.
    """
    mask = getattr(signal, "pthread_sigmask", None)
    old = mask(signal.SIG_BLOCK, {signal.SIGINT}) if mask else None
    try:
        from .. import io  # noqa: F401  numpy, scipy, trimesh, coal
    finally:
        if mask:
            mask(signal.SIG_SETMASK, old)


def fast_exit(code: int) -> None:
    """Flush and leave at once: freeing a 10,000-object scene object by object takes longer than planning it."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


class TimeUp(BaseException):
    """Raised by the alarm that backs up ``--time-limit``: a BaseException, so no ``except Exception`` eats it."""


ALARM_GRACE_S = 0.3
"""The alarm rings this long after the deadline: the phases stop themselves first, it catches the rest."""


def in_gc_callback(frame) -> bool:
    """Whether ``frame`` runs inside one of ``gc.callbacks`` (e.g. a profiler's or hypothesis's)."""
    codes = {getattr(cb, "__code__", None) for cb in gc.callbacks}
    while frame is not None:
        if frame.f_code in codes:
            return True
        frame = frame.f_back
    return False


class Alarm:
    """SIGALRM at the deadline plus a grace, raising :class:`TimeUp` wherever the process is.

    Every phase checks the deadline itself (loading, the initial check, each
    search); the alarm is the backstop for a stretch that does not, so that
    ``--time-limit S`` answers within about S + 1 seconds.
    """

    def __init__(self, deadline, grace: float | None = None, on_ring=None):
        self.deadline = deadline
        self.grace = ALARM_GRACE_S if grace is None else grace
        self.on_ring = on_ring
        """Called first when the alarm rings (it may end the process); then :class:`TimeUp` is raised."""
        self.armed = False

    def __enter__(self):
        if self.deadline.seconds is not None and hasattr(signal, "setitimer"):
            self.old = signal.signal(signal.SIGALRM, self._ring)
            signal.setitimer(signal.ITIMER_REAL, max(self.deadline.remaining(), 0.0) + self.grace)
            self.armed = True
        return self

    def _ring(self, signum, frame):
        if self.on_ring is not None:
            self.on_ring()
        if in_gc_callback(frame):  # raised there, it would be printed and dropped: ring again just after
            signal.setitimer(signal.ITIMER_REAL, 0.01)
            return
        raise TimeUp()

    def __exit__(self, *exc):
        if self.armed:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, self.old)
        return False


_UNFREED: list = []


def keep_unfreed(exc: BaseException) -> None:
    """Hold on to the frames an interruption unwound, so that freeing what they built does not take the slack.

    A scene read or a goal scene half written when the clock ran out is
    millions of small objects; dropping them one by one takes a noticeable
    part of a second, and the program ends without freeing anyway
    (:func:`fast_exit`). Only the latest is kept.
    """
    _UNFREED[:] = [exc]
