"""In-process times of this code and a previous checkout, side by side in one run (``--previous SRC``).

``cgplus bench stacking|blocksworld|scenarios --previous SRC`` runs every job
twice, in two long-lived worker processes, one importing this code and one
importing the ``cgplus`` package under ``SRC`` (e.g. a ``git worktree`` of an
older commit); the jobs alternate between them, so both see the same load
on a shared machine. Each worker warms up on a small instance first, then
times ``plan()`` from inside its process (the figure a batch, a test suite
or a re-planning robot pays) and checks the plan outside the timed region.

The worker's script uses only what every version of cgplus has had:
``cgplus.load_example``, ``cgplus.pipeline.plan`` and ``cgplus.rules.check_plan``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from .jobs import Job, Row

_MARK = "@@cgplus-row "

_WORKER = r"""
import json, sys, time
from cgplus import load_example
from cgplus.pipeline import plan
from cgplus.rules import check_plan
MARK = "@@cgplus-row "
sc, g = load_example("stacking", n=2, seed=0)
plan(sc, g, seed=0)
print(MARK + json.dumps({"ready": True}), flush=True)
for line in sys.stdin:
    job = json.loads(line)
    if job["n"] is None:
        scene, goal = load_example(job["scenario"])
    else:
        scene, goal = load_example(job["scenario"], n=job["n"], seed=job["seed"])
    t, c = time.perf_counter(), time.process_time()
    res = plan(scene, goal, seed=job["seed"], time_limit=job["time_limit"])
    total, cpu = time.perf_counter() - t, time.process_time() - c
    ok = str(getattr(res.status, "value", res.status)) == "solved"
    checked = (check_plan(scene, res, goal) == []) if ok else None
    tm = res.timings
    row = {"ok": ok, "checked": checked, "total": total, "actions": len(res.actions),
           "structure": tm.get("structure", 0.0), "poses": tm.get("poses", 0.0), "planning": tm.get("planning", 0.0),
           "generations": (res.stats or {}).get("generations"), "nodes": len(scene.nodes), "cpu": cpu}
    print(MARK + json.dumps(row), flush=True)
"""


class Worker:
    """A process that imports cgplus from ``src`` and plans the jobs it is sent, one JSON line each way."""

    def __init__(self, src: str):
        env = {**os.environ, "PYTHONPATH": os.path.abspath(src), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        self.src = src
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _WORKER],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            env=env,
        )
        self._read()

    def _read(self) -> dict:
        for line in self.proc.stdout:
            if line.startswith(_MARK):
                return json.loads(line[len(_MARK) :])
        raise RuntimeError(f"the worker of {self.src} ended (exit {self.proc.wait()})")

    def run(self, job: Job) -> dict:
        doc = {"scenario": job.scenario, "n": job.n, "seed": job.seed, "time_limit": job.time_limit}
        self.proc.stdin.write(json.dumps(doc) + "\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        if self.proc.stdin:
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()


def this_src() -> str:
    return str(Path(__file__).resolve().parents[2])


def run_side_by_side(jobs: list[Job], previous: str, progress=None) -> list[Row]:
    """Each job by this code and by the code under ``previous``, alternating (method ``cgplus`` / ``previous``)."""
    workers = {"cgplus": Worker(this_src()), "previous": Worker(previous)}
    rows = []
    try:
        for i, job in enumerate(jobs):
            order = ("cgplus", "previous") if i % 2 == 0 else ("previous", "cgplus")
            for method in order:
                try:
                    r = workers[method].run(job)
                    row = Row(
                        job.n if job.n is not None else r["nodes"], job.seed, method, bool(r["ok"] and r["checked"]),
                        r["structure"], r["poses"], r["planning"], r["total"], r["actions"], job.scenario,
                        r["checked"], r["generations"],
                    )  # fmt: skip
                    row.cpu_s = r.get("cpu")
                except RuntimeError:  # the worker died on this job: a failed row, a fresh worker
                    nan = float("nan")
                    row = Row(job.n or 0, job.seed, method, False, nan, nan, nan, nan, 0, job.scenario)
                    workers[method].close()
                    workers[method] = Worker(workers[method].src)
                rows.append(row)
                if progress:
                    progress(row)
    finally:
        for w in workers.values():
            w.close()
    return rows
