"""One problem of a batch, start to end, in whatever process runs it (a Ray worker or the driver).

:func:`solve` never raises for a problem's own failure (bad input, a crash
inside the planner): it returns a row with status ``error`` and the message,
so that one problem never stops the others.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import time
import traceback
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from .problems import Problem


class RowStatus(StrEnum):
    """A row's ``status``: the planner's (:class:`cgplus.errors.Status`), ``error`` also when the problem could not be run."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    TIMEOUT = "timeout"
    GAVE_UP = "gave-up"
    ERROR = "error"


COLUMNS = (
    "problem", "generator", "n", "seed", "status", "reason", "actions", "check", "violations", "simulate",
    "drifts", "structure_s", "poses_s", "planning_s", "total_s", "check_s", "simulate_s", "wall_s", "cpu_s", "worker",
    "scene", "goal", "plan", "plan_sha256", "execute", "trajectory", "error",
)  # fmt: skip
"""Columns of the batch's results.csv / results.parquet, in order (README, "Batch runs")."""
FLOATS = {"structure_s", "poses_s", "planning_s", "total_s", "check_s", "simulate_s", "wall_s", "cpu_s"}
INTS = {"n", "seed", "actions", "violations", "drifts"}


@dataclass(frozen=True)
class Options:
    """What to do with each problem, and where its files go (``out/plans``, ``out/problems``)."""

    out: str
    time_limit: float | None = 60.0
    check: bool = False
    simulate: bool = False
    execute: bool = False


def plan_digest(doc: dict) -> str:
    """SHA-256 of a plan document without its timings: equal for equal answers (status, actions, goal scene)."""
    kept = {k: v for k, v in doc.items() if k != "timings"}
    return hashlib.sha256(json.dumps(kept, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def write_json(path: Path, doc: dict) -> None:
    """Write ``doc`` as JSON atomically (temporary file + rename) but without ``fsync``.

    :func:`cgplus.io.files.atomic_write_bytes` syncs every file to disk, which
    on a shared disk costs more than planning a small problem and serialises
    the workers on I/O; a batch's files survive a crashed process either way,
    and its results table (synced at the end) is what a resumed run trusts.
    """
    from ..io.files import dumps

    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(dumps(doc), encoding="utf-8")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _one_line(exc: BaseException) -> str:
    where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    at = f" (at {Path(where.filename).name}:{where.lineno})" if where else ""
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}{at}"


def empty_row(problem: Problem) -> dict:
    """A row with the problem's identity filled in and every result blank."""
    row = dict.fromkeys(COLUMNS, "")
    row.update(problem=problem.id, generator=problem.generator or "", n=problem.size or "", seed=problem.seed)
    return row


def solve(problem: Problem, options: Options) -> dict:
    """Plan ``problem`` (and check and simulate the plan if asked); the result row (:data:`COLUMNS`)."""
    from ..io import load_goal, load_scene
    from ..io.plan import plan_to_doc
    from ..pipeline import plan

    t0, c0 = time.perf_counter(), time.process_time()
    row = empty_row(problem)
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    out = Path(options.out)
    try:
        scene_doc, goal_doc = problem.documents()
        if problem.generator is not None:  # generated: keep the documents, so that `cgplus check` can judge the plan
            scene_path = out / "problems" / f"{problem.id}.scene.json"
            goal_path = out / "problems" / f"{problem.id}.goal.json"
            write_json(scene_path, scene_doc)
            write_json(goal_path, goal_doc)
            scene_doc, goal_doc = str(scene_path), str(goal_path)
        row["scene"], row["goal"] = str(scene_doc), str(goal_doc)
        scene = load_scene(scene_doc)
        goal = load_goal(goal_doc, scene)
        if not problem.size:
            row["n"] = sum(1 for n in scene.nodes.values() if n.movable)
        traj = None
        if options.execute and scene.robot is not None:  # plan, execute with the arm, re-plan around failures
            from ..pipeline import plan_and_execute

            result, traj = plan_and_execute(scene, goal, seed=problem.seed, time_limit=options.time_limit)
        else:
            result = plan(scene, goal, seed=problem.seed, time_limit=options.time_limit)
        if options.execute:
            row["execute"] = "no robot" if scene.robot is None else ("none" if traj is None else str(traj.status))
        if traj is not None:
            from ..io import trajectory_to_doc

            traj_path = out / "trajectories" / f"{problem.id}.trajectory.json"
            traj_path.parent.mkdir(exist_ok=True)
            write_json(traj_path, trajectory_to_doc(traj))
            row["trajectory"] = str(traj_path)
        plan_path = out / "plans" / f"{problem.id}.plan.json"
        write_json(plan_path, plan_to_doc(result, base_dir=plan_path.resolve().parent))
        row["plan"] = str(plan_path)
        row["plan_sha256"] = plan_digest(plan_to_doc(result))
        row.update(status=result.status.value, reason=result.reason or "", actions=len(result.actions))
        for phase in ("structure", "poses", "planning", "total"):
            row[f"{phase}_s"] = float(result.timings.get(phase, 0.0))
        if options.check and result.solved:
            from ..rules import check_plan

            t = time.perf_counter()
            violations = check_plan(scene, result, goal)
            row["check_s"] = time.perf_counter() - t
            row["check"] = "valid" if not violations else "invalid"
            row["violations"] = len(violations)
            if violations:
                row["error"] = str(violations[0])
        if options.simulate and result.solved:
            from ..sim import simulate

            t = time.perf_counter()
            report = simulate(scene, result)
            row["simulate_s"] = time.perf_counter() - t
            row["simulate"] = "ok" if not report.drifts else "drift"
            row["drifts"] = len(report.drifts)
    except Exception as exc:  # one problem's failure, whatever it is, is its row, not the batch's end
        row["status"] = RowStatus.ERROR.value
        row["error"] = _one_line(exc)
    row["wall_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0  # CPU time of this process: wall_s much above it means a busy machine
    return row
