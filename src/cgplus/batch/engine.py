"""Where the tasks of a batch run: in this process one after the other, or on Ray.

:class:`Engine` maps a picklable, module-level function over items and yields
``(index, outcome)`` as tasks finish. On Ray, items go in chunks of a few
(:func:`chunk_size`) per task, each task takes one CPU, at most ``workers``
run at once and one more per worker waits in Ray's queue (the rest wait in the
driver, so that a watchdog can time each task from its submission), a task
that runs past its items' ``task_timeout`` (twice over) is cancelled, and a task whose worker dies is reported, never raised:
:class:`Failed` is its outcome.

A local Ray instance (the default) is started for the batch and stopped after
it, with ``workers`` CPUs, its workers at nice 0 like a sequential run (Ray's
default is 15; ``$CGPLUS_RAY_WORKER_NICENESS`` sets another); the Python
path of this process is handed to its workers so that they import the same
cgplus. With ``address`` the batch joins
an existing cluster, and the cgplus package of this process is shipped to the
cluster's workers (``runtime_env`` ``py_modules``); its dependencies must be
installed there.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from .._optional import require


@dataclass(frozen=True)
class Failed:
    """The outcome of a task that did not return: the worker died, or the task was cancelled."""

    error: str


NICENESS = "RAY_worker_niceness"
"""The Ray setting (read by a starting raylet from the environment) of its workers' nice value."""

MAX_CHUNK = 8
"""Items per Ray task at most: a few per task amortise Ray's scheduling (tens of ms a task on a busy machine)."""


def chunk_size(items: int, workers: int) -> int:
    """Items per Ray task: about four tasks per worker, between 1 and :data:`MAX_CHUNK`."""
    return max(1, min(MAX_CHUNK, items // (4 * max(1, workers))))


def run_chunk(fn: Callable, items: list, *args) -> list:
    """``[fn(item, *args) for item in items]``: the body of one Ray task."""
    return [fn(item, *args) for item in items]


class Engine:
    """Run tasks sequentially in this process (``workers=None`` and no ``address``) or on Ray.

    Parameters
    ----------
    workers : int, optional
        CPUs of the local Ray instance, and tasks run at once; ``None`` without
        ``address`` runs every task here, one after the other.
    address : str, optional
        An existing Ray cluster (``ray://host:10001`` or ``host:6379``).
    """

    def __init__(self, workers: int | None = None, address: str | None = None):
        self.workers = workers
        self.address = address
        self.ray = None
        self.startup_s = 0.0

    @property
    def sequential(self) -> bool:
        return self.workers is None and self.address is None

    def __enter__(self) -> Engine:
        if self.sequential:
            return self
        ray = require("ray", extra="batch")
        t = time.perf_counter()
        quiet = {"include_dashboard": False, "log_to_driver": False, "logging_level": "ERROR"}
        if self.address is None:
            import cgplus

            src = str(Path(cgplus.__file__).resolve().parents[1])
            path = os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH", "")) if p)
            # Ray runs its workers at nice 15 (RAY_worker_niceness) so that they yield to its own daemons; here
            # the workers are the work, and at nice 15 on a shared machine they only get the CPU others leave
            saved = os.environ.get(NICENESS)
            os.environ[NICENESS] = os.environ.get("CGPLUS_RAY_WORKER_NICENESS", "0")
            try:
                # address "local": a fresh instance, never another user's cluster found in /tmp/ray
                ray.init(
                    address="local", num_cpus=self.workers, runtime_env={"env_vars": {"PYTHONPATH": path}}, **quiet
                )
            finally:
                if saved is None:
                    os.environ.pop(NICENESS, None)
                else:
                    os.environ[NICENESS] = saved
        else:
            import cgplus

            ray.init(address=self.address, runtime_env={"py_modules": [str(Path(cgplus.__file__).parent)]}, **quiet)
            if self.workers is None:
                self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self.ray = ray
        self.startup_s = time.perf_counter() - t
        return self

    def __exit__(self, *exc) -> bool:
        if self.ray is not None:
            self.ray.shutdown()
            self.ray = None
        return False

    def map_unordered(
        self, fn: Callable, items: Iterable, *args, task_timeout: float | None = None
    ) -> Iterator[tuple[int, object]]:
        """``(i, fn(items[i], *args))`` in the order tasks finish (sequentially: in order)."""
        items = list(items)
        if self.sequential:
            for i, item in enumerate(items):
                yield i, fn(item, *args)
            return
        ray = self.ray
        remote = ray.remote(num_cpus=1, max_retries=0)(run_chunk)
        shared = [ray.put(a) for a in args]
        size = chunk_size(len(items), self.workers)
        chunks = iter([list(range(k, min(k + size, len(items)))) for k in range(0, len(items), size)])
        running: dict = {}  # ref -> (indices, submission time)
        # a chunk waits behind at most one other on its worker, so its limit counts two chunks' worth
        limit = None if task_timeout is None else 2 * size * task_timeout

        def submit() -> None:
            for idx in chunks:
                running[remote.remote(fn, [items[i] for i in idx], *shared)] = (idx, time.monotonic())
                if len(running) >= 2 * self.workers:  # one waiting per worker: no idle gap between tasks
                    return

        submit()
        while running:
            done, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
            for ref in done:
                idx, _ = running.pop(ref)
                try:
                    outcomes = ray.get(ref)
                except (ray.exceptions.RayError, OSError) as exc:  # the worker died or the task was cancelled
                    outcomes = [Failed(f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]}")] * len(idx)
                yield from zip(idx, outcomes, strict=True)
            if limit is not None:
                now = time.monotonic()
                for ref, (idx, start) in list(running.items()):
                    if now - start > limit:
                        ray.cancel(ref, force=True)
                        running.pop(ref)
                        yield from ((i, Failed(f"cancelled: its Ray task ran past {limit:g} s")) for i in idx)
            submit()
