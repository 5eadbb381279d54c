"""``cgplus batch``: plan many problems, on Ray or here, into one results table.

The output folder holds

- ``results.csv`` and ``results.parquet``: one row per problem (columns
  :data:`.worker.COLUMNS`), in the order of the problem list;
- ``plans/ID.plan.json``: each problem's plan (cgplus-plan/1, with its reason
  when not solved);
- ``problems/ID.scene.json`` and ``ID.goal.json`` for generated problems, so that
  ``cgplus check problems/ID.scene.json --goal problems/ID.goal.json --plan
  plans/ID.plan.json`` judges any row.

Rows are appended to ``results.csv`` as problems finish, so an interrupted
batch keeps what it did; run again with the same output folder and the
problems already done are skipped. A row is run again when it has status
``error``, when this run asks for a step it lacks (``--check``,
``--simulate``, ``--execute``), or when it ran out of time under a shorter
time limit than this run's (``batch.json`` records the limit). Rows of
problems that are not in this run's list are kept, after this run's, and
counted in :attr:`BatchResult.others` (the command line warns). The table
files are rewritten, de-duplicated, at the end; in ``results.parquet`` a
blank cell is a null.
"""

from __future__ import annotations

import csv
import io
import math
import os
import statistics
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from .engine import Engine, Failed
from .problems import Problem
from .worker import COLUMNS, FLOATS, INTS, Options, RowStatus, empty_row, solve

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"
OPTIONS_JSON = "batch.json"
"""The options of the last run into a folder (its time limit), so that a longer one re-runs what timed out."""
TASK_GRACE_S = 120.0
"""A task is cancelled this long past twice its time limit (the planner keeps its own limit; this catches hangs)."""


@dataclass
class BatchResult:
    """Rows of every problem (in problem order), and how this run went."""

    rows: list[dict]
    ran: int
    skipped: int
    wall_s: float
    startup_s: float = 0.0
    workers: int | None = None
    files: dict = field(default_factory=dict)
    others: int = 0
    """Rows of problems not in this run's list, found in the folder and kept (after this run's rows)."""

    @property
    def ok(self) -> bool:
        """Every problem solved, and no plan failed its check or its simulation."""
        return all(
            r["status"] == RowStatus.SOLVED and r["check"] != "invalid" and r["simulate"] != "drift" for r in self.rows
        )


def _cell(column: str, value) -> str:
    if value is None or value == "":
        return ""
    if column in FLOATS:
        return f"{float(value):.6f}"
    return str(value)


def typed(row: dict) -> dict:
    """A row read back from the CSV with numbers as numbers (blank: None)."""
    out = {}
    for c in COLUMNS:
        v = row.get(c, "")
        if v in ("", None):
            out[c] = None if c in FLOATS | INTS else ""
        elif c in FLOATS:
            out[c] = float(v)
        elif c in INTS:
            out[c] = int(float(v))
        else:
            out[c] = v
    return out


def read_results(path: Path) -> dict[str, dict]:
    """Rows of an existing results.csv by problem id (the last row of an id wins); empty if there is none."""
    if not path.is_file():
        return {}
    with path.open(newline="", encoding="utf-8") as f:
        return {r["problem"]: typed(r) for r in csv.DictReader(f) if r.get("problem")}


def _done(row: dict, options: Options | None = None, previous_limit: float | None = None) -> bool:
    """Whether ``row`` answers its problem as ``options`` ask: an answer, its plan file, every step asked for.

    A ``timeout`` (or ``gave-up``) row made under a shorter time limit than ``options.time_limit`` is not
    done: the longer limit may answer it.
    """
    answered = row["status"] in (RowStatus.SOLVED, RowStatus.INFEASIBLE, RowStatus.TIMEOUT, RowStatus.GAVE_UP)
    if not answered or (row["plan"] and not Path(row["plan"]).is_file()):
        return False
    if options is None:
        return True
    if row["status"] in (RowStatus.TIMEOUT, RowStatus.GAVE_UP) and _longer(options.time_limit, previous_limit):
        return False
    solved = row["status"] == RowStatus.SOLVED
    missing = (options.check and solved and not row["check"]) or (options.simulate and solved and not row["simulate"])
    return not (missing or (options.execute and solved and not row["execute"]))


def _longer(now: float | None, before: float | None) -> bool:
    """Whether the time limit ``now`` is longer than ``before`` (``None`` and infinity: no limit)."""
    now = math.inf if now is None else now
    before = math.inf if before is None else before
    return now > before


def _previous_limit(out: Path) -> float | None:
    """The time limit of the last run into ``out`` (``None``: no record, or none was set)."""
    import json

    try:
        limit = json.loads((out / OPTIONS_JSON).read_text(encoding="utf-8")).get("time_limit")
    except (OSError, ValueError, AttributeError):
        return None
    return None if limit is None else float(limit)


def _record_options(out: Path, options: Options) -> None:
    import json

    from ..io import atomic_write_text

    limit = None if options.time_limit is None or math.isinf(options.time_limit) else options.time_limit
    atomic_write_text(out / OPTIONS_JSON, json.dumps({"time_limit": limit}) + "\n")


def write_tables(rows: list[dict], out: Path) -> dict[str, Path]:
    """``results.csv`` and ``results.parquet`` of ``rows``, each written atomically."""
    from ..io import atomic_write_text

    csv_path, pq_path = out / RESULTS_CSV, out / RESULTS_PARQUET
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([_cell(c, r.get(c)) for c in COLUMNS])
    atomic_write_text(csv_path, buf.getvalue())
    pd = _require_pandas()
    df = pd.DataFrame([typed({c: _cell(c, r.get(c)) for c in COLUMNS}) for r in rows], columns=list(COLUMNS))
    for c in INTS:
        df[c] = df[c].astype("Int64")
    for c in FLOATS:
        df[c] = df[c].astype("float64")
    for c in set(COLUMNS) - INTS - FLOATS:  # a blank text cell is a null, not an empty string
        df[c] = df[c].astype("string").replace("", pd.NA)
    tmp = pq_path.with_name(f".{pq_path.name}.tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, pq_path)
    return {"csv": csv_path, "parquet": pq_path}


def _require_pandas():
    from .._optional import require

    require("pyarrow", extra="batch")
    return require("pandas", extra="batch")


class _Appender:
    """Appends rows to results.csv as they come (header first on a new file), flushed each time.

    A file of another cgplus version (other columns) is first rewritten in these columns.
    """

    def __init__(self, path: Path):
        if path.is_file() and path.stat().st_size:
            with path.open(newline="", encoding="utf-8") as f:
                header = next(csv.reader(f), [])
            if tuple(header) != COLUMNS:
                from ..io import atomic_write_text

                buf = io.StringIO()
                w = csv.writer(buf, lineterminator="\n")
                w.writerow(COLUMNS)
                for r in read_results(path).values():
                    w.writerow([_cell(c, r.get(c)) for c in COLUMNS])
                atomic_write_text(path, buf.getvalue())
        new = not path.is_file() or path.stat().st_size == 0
        self._f = path.open("a", newline="", encoding="utf-8")
        self._w = csv.writer(self._f, lineterminator="\n")
        if new:
            self._w.writerow(COLUMNS)
            self._f.flush()

    def add(self, row: dict) -> None:
        self._w.writerow([_cell(c, row.get(c)) for c in COLUMNS])
        self._f.flush()

    def close(self) -> None:
        self._f.close()


class _Bar:
    """A rich progress bar on stderr with the running counts of answers."""

    def __init__(self, total: int, enabled: bool):
        self.counts: Counter = Counter()
        self._p = None
        if enabled and total:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._p = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                               TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                               console=Console(stderr=True))  # fmt: skip
            self._p.start()
            self._task = self._p.add_task("batch", total=total)

    def advance(self, row: dict) -> None:
        self.counts[row["status"]] += 1
        if self._p is not None:
            text = ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
            self._p.update(self._task, advance=1, description=f"batch: {text}")

    def close(self) -> None:
        if self._p is not None:
            self._p.stop()


def run_batch(
    problems: list[Problem],
    out: str | os.PathLike,
    *,
    workers: int | None = None,
    address: str | None = None,
    time_limit: float | None = 60.0,
    check: bool = False,
    simulate: bool = False,
    execute: bool = False,
    progress: bool = True,
) -> BatchResult:
    """Plan every problem not already done in ``out``; rows of all of them (see the module docstring).

    Parameters
    ----------
    problems : list of Problem
        From :func:`cgplus.batch.parse_problems`.
    out : path
        The output folder (created if needed; a previous run's results are reused).
    workers, address
        Where to run (:class:`.engine.Engine`): ``workers=None`` without an
        address plans here, one problem after the other.
    time_limit : float or None
        Seconds per problem, for the planner.
    check, simulate : bool
        Also judge each solved plan with ``cgplus check`` (R1-R7) / in PyBullet.
    execute : bool
        Plan and execute with the scene's robot (:func:`cgplus.pipeline.plan_and_execute`),
        writing ``trajectories/ID.trajectory.json``; ``execute`` is the trajectory's status.
    progress : bool
        Show the progress bar (on stderr).
    """
    out = Path(out)
    (out / "plans").mkdir(parents=True, exist_ok=True)
    (out / "problems").mkdir(parents=True, exist_ok=True)
    previous = read_results(out / RESULTS_CSV)
    options = Options(str(out), time_limit, check, simulate, execute)
    limit = _previous_limit(out)
    done = {p.id: previous[p.id] for p in problems if p.id in previous and _done(previous[p.id], options, limit)}
    todo = [p for p in problems if p.id not in done]
    ids = {p.id for p in problems}
    others = [r for pid, r in previous.items() if pid not in ids]  # another problem set: kept, not dropped
    if todo:
        _record_options(out, options)
    timeout = None if time_limit is None or math.isinf(time_limit) else 2 * time_limit + TASK_GRACE_S
    rows: dict[str, dict] = dict(done)
    t0 = time.perf_counter()
    appender = _Appender(out / RESULTS_CSV)
    bar = _Bar(len(todo), progress)
    engine = Engine(workers, address)
    try:
        with engine:
            for i, outcome in engine.map_unordered(solve, todo, options, task_timeout=timeout):
                if isinstance(outcome, Failed):
                    outcome = {**empty_row(todo[i]), "status": RowStatus.ERROR.value, "error": outcome.error}
                rows[todo[i].id] = outcome
                appender.add(outcome)
                bar.advance(outcome)
    finally:
        bar.close()
        appender.close()
    ordered = [rows[p.id] for p in problems]
    files = write_tables(ordered + others, out)
    return BatchResult(
        ordered, len(todo), len(done), time.perf_counter() - t0, engine.startup_s, engine.workers, files, len(others)
    )


def summary_table(result: BatchResult, title: str = "batch"):
    """A rich Table: answers, check and simulation verdicts, times, and throughput of this run."""
    from rich.table import Table

    rows = result.rows
    table = Table(title=title, show_header=True)
    table.add_column("")
    table.add_column("value", justify="right")
    status = Counter(r["status"] for r in rows)
    table.add_row("problems", f"{len(rows)} ({result.ran} run now, {result.skipped} done before)")
    for s in RowStatus:
        if status.get(s.value):
            table.add_row(f"  {s.value}", str(status[s.value]))
    checks = Counter(r["check"] for r in rows if r["check"])
    if checks:
        table.add_row("check", ", ".join(f"{k} {v}" for k, v in sorted(checks.items())))
    runs = Counter(r["execute"] for r in rows if r["execute"])
    if runs:
        table.add_row("execute", ", ".join(f"{k} {v}" for k, v in sorted(runs.items())))
    sims = Counter(r["simulate"] for r in rows if r["simulate"])
    if sims:
        table.add_row("simulate", ", ".join(f"{k} {v}" for k, v in sorted(sims.items())))
    totals = [r["total_s"] for r in rows if isinstance(r["total_s"], float)]
    if totals:
        table.add_row(
            "planning time s", f"median {statistics.median(totals):.3f}, max {max(totals):.3f}, sum {sum(totals):.1f}"
        )
    acts = [r["actions"] for r in rows if r["status"] == RowStatus.SOLVED and isinstance(r["actions"], int)]
    if acts:
        table.add_row("actions", f"median {statistics.median(acts):g}, max {max(acts)}")
    where = "here, sequentially" if result.workers is None else f"Ray, {result.workers} worker(s)"
    table.add_row("ran on", where)
    work = result.wall_s - result.startup_s
    rate = f", {result.ran / work:.2f} problems/s" if result.ran and work > 0 else ""
    start = f" + Ray start-up {result.startup_s:.1f}" if result.startup_s else ""
    table.add_row("wall time s", f"{work:.1f}{start}{rate}")
    errors = [r for r in rows if r["status"] == RowStatus.ERROR]
    for r in errors[:5]:
        table.add_row(f"  error {r['problem']}", r["error"][:100])
    return table
