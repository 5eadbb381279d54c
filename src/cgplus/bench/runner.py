"""``cgplus bench``: the paper's stacking experiment (section V-A, Fig. 4) and the scenarios.

Every run is timed by the planner's own phase timers (structure synthesis,
pose synthesis, task planning, total). The classical-planner baseline is timed
the same way, its preparation (making the geometry discrete) included.
"""

from __future__ import annotations

import csv
import io as _io
import statistics
import time

from ..errors import Status
from .jobs import Job, Row
from .machine import machine

COLUMNS = ["n", "seed", "method", "success", "structure_s", "poses_s", "planning_s", "total_s", "actions"]
EXTRA = ["generations"]
"""Optional trailing column: generations of the genetic algorithm (empty for the baseline)."""


def run_cgplus(
    scene, goal, n: int, seed: int, time_limit: float, scenario: str = "stacking", method: str = "cgplus"
) -> Row:
    """Plan one instance with cgplus and check the plan (R1-R7) outside the timed region.

    ``method`` ``cgplus-ga`` is the ablation whose genetic algorithm starts from
    the scene as it is instead of the rough goal (paper III-A without the edit).
    """
    from ..goal import GAParams
    from ..pipeline import plan
    from ..rules import check_plan

    ga = GAParams(rough=False) if method == "cgplus-ga" else None
    t = time.perf_counter()
    result = plan(scene, goal, seed=seed, time_limit=time_limit, ga=ga)
    total = time.perf_counter() - t
    tm = result.timings
    ok = result.status is Status.SOLVED
    checked = (check_plan(scene, result, goal) == []) if ok else None
    return Row(
        n,
        seed,
        method,
        ok and bool(checked),
        tm.get("structure", 0.0),
        tm.get("poses", 0.0),
        tm.get("planning", 0.0),
        total,
        len(result.actions),
        scenario,
        checked,
        result.stats.get("generations"),
    )


def run_baseline(scene, goal, n: int, seed: int, time_limit: float, extra_spots=(), scenario: str = "stacking") -> Row:
    """The Fast Downward baseline: ``poses_s`` is its preparation, ``planning_s`` its search."""
    from .pddl_baseline import solve_with_pddl

    t = time.perf_counter()
    res = solve_with_pddl(scene, goal, time_limit=time_limit, extra_spots=extra_spots)
    total = time.perf_counter() - t
    return Row(
        n,
        seed,
        "fast-downward",
        bool(res.success),
        0.0,
        res.timings.get("preparation", 0.0),
        res.timings.get("search", 0.0),
        total,
        int(res.plan_length or 0),
        scenario,
    )


GENERATED = ("stacking", "blocksworld")
"""Generated instance families of the sweep (a size and a seed)."""

_WARM: set[str] = set()
"""Methods already run once in this process (each Ray worker warms up on its own)."""


def _warm_up(method: str, seed: int, time_limit: float) -> None:
    """Run ``method`` once on a tiny stacking instance, so that the first timed run does not pay the imports."""
    from .. import load_example

    family = "baseline" if method == "fast-downward" else "cgplus"
    if family in _WARM:
        return
    scene, goal = load_example("stacking", n=2, seed=seed)
    if family == "baseline":
        run_baseline(scene, goal, 2, seed, time_limit)
    else:
        run_cgplus(scene, goal, 2, seed, time_limit)
    _WARM.add(family)


def run_job(job: Job) -> Row:
    """One run of the sweep, in whatever process the batch engine gives it (:mod:`cgplus.batch.engine`)."""
    from .. import load_example

    _warm_up(job.method, job.seed, job.time_limit)
    cells = ()
    if job.scenario in GENERATED:
        scene, goal = load_example(job.scenario, n=job.n, seed=job.seed)
        n = job.n
    else:
        scene, goal = load_example(job.scenario)
        n = len(scene.nodes)
    if job.scenario == "blocksworld":
        from ..examples.blocksworld import cell_centres

        # the baseline's own discretisation finds no free spot on a tight table: it gets the cells, as by hand
        cells = [("table", "top", x, y) for x, y in cell_centres(n)]
    if job.method == "fast-downward":
        return run_baseline(scene, goal, n, job.seed, job.time_limit, cells, job.scenario)
    return run_cgplus(scene, goal, n, job.seed, job.time_limit, scenario=job.scenario, method=job.method)


def run_jobs(jobs: list[Job], progress=None, workers: int | None = None, address: str | None = None) -> list[Row]:
    """Every job through :class:`cgplus.batch.Engine` (here, or on Ray), the rows in the order of ``jobs``."""
    from ..batch import Engine, Failed

    rows: list[Row | None] = [None] * len(jobs)
    with Engine(workers, address) as engine:
        for i, row in engine.map_unordered(run_job, jobs):
            if isinstance(row, Failed):  # the worker died: a failed run, not the end of the sweep
                j = jobs[i]
                nan = float("nan")
                row = Row(j.n or 0, j.seed, j.method, False, nan, nan, nan, nan, 0, j.scenario)
            rows[i] = row
            if progress:
                progress(row)
    return rows


def run_stacking(
    sizes: list[int],
    repeats: int,
    seed: int,
    baseline: str = "fast-downward",
    time_limit: float = 120.0,
    progress=None,
    ablation: bool = False,
    baseline_max_n: int | None = None,
    workers: int | None = None,
    address: str | None = None,
    example: str = "stacking",
) -> list[Row]:
    """The scaling benchmark: ``repeats`` random instances per size, cgplus and the baseline on each.

    ``workers`` / ``address`` run the sweep on Ray (:mod:`cgplus.batch`); by default it runs here.
    ``example`` is the generator: ``stacking`` (paper V-A) or ``blocksworld`` (a tight table; the
    baseline also gets the table's cells as spots, the discretisation a PDDL modeller would write).
    """
    jobs = []
    for n in sizes:
        for r in range(repeats):
            s = seed + r
            jobs.append(Job(example, n, s, "cgplus", time_limit))
            if ablation:
                jobs.append(Job(example, n, s, "cgplus-ga", time_limit))
            if baseline != "none" and (baseline_max_n is None or n <= baseline_max_n):
                jobs.append(Job(example, n, s, "fast-downward", time_limit))
    return run_jobs(jobs, progress, workers, address)


SCENARIOS = ("wardrobe", "two-boxes-cabinet", "motivation", "four-objects")


def scenario_names(examples: str | None) -> tuple[str, ...]:
    """``--examples``: comma-separated names, ``all`` for every built-in example; default :data:`SCENARIOS`."""
    from ..examples import EXAMPLES

    if not examples:
        return SCENARIOS
    names = EXAMPLES if examples.strip() == "all" else tuple(x.strip() for x in examples.split(",") if x.strip())
    unknown = [x for x in names if x not in EXAMPLES]
    if unknown:
        raise ValueError(f"unknown example(s) {', '.join(unknown)}; known: {', '.join(EXAMPLES)}")
    return names


def _run_side_by_side(args, previous: str, echo) -> int:
    """``--previous SRC``: every cgplus job by this code and by ``SRC``, alternating, in two worker processes."""
    from .inprocess import run_side_by_side

    if args.suite in GENERATED:
        jobs = [
            Job(args.suite, n, args.seed + r, "cgplus", args.time_limit)
            for n in args.sizes
            for r in range(args.repeats)
        ]
        key, names = (lambda r: (r.method, r.n)), ("method", "n")
    else:
        names_ = scenario_names(getattr(args, "examples", None))
        jobs = [Job(x, None, args.seed + r, "cgplus", args.time_limit) for x in names_ for r in range(args.repeats)]
        key, names = (lambda r: (r.scenario, r.method)), ("scenario", "method")
    print(f"this: {__file__.rsplit('/cgplus/', 1)[0]}; previous: {previous} (in-process times, alternating)")
    rows = run_side_by_side(jobs, previous, echo)
    if args.csv:
        write_csv(rows, args.csv, scenario_column=args.suite not in GENERATED)
        print(f"CSV written to {args.csv}")
    print_summary(rows, f"{args.suite}: in-process seconds, this and previous", key=key, names=names)
    groups: dict = {}
    for r in rows:
        if getattr(r, "cpu_s", None) is not None:
            groups.setdefault(key(r), []).append(r.cpu_s)
    for k, v in sorted(groups.items(), key=lambda kv: tuple(map(str, kv[0]))):
        print(f"CPU median {' '.join(map(str, k))}: {statistics.median(v):.3f} s (max {max(v):.3f})")
    bad = [r for r in rows if r.method == "cgplus" and r.checked is False]
    if bad:
        print(f"{len(bad)} cgplus plan(s) failed cgplus check")
        return 1
    return 0


def run_scenarios(
    repeats: int,
    seed: int,
    time_limit: float = 120.0,
    progress=None,
    workers: int | None = None,
    address: str | None = None,
    names: tuple[str, ...] = SCENARIOS,
) -> list[Row]:
    """Every built-in example of ``names`` (default :data:`SCENARIOS`), ``repeats`` seeds each."""
    jobs = [Job(name, None, seed + r, "cgplus", time_limit) for name in names for r in range(repeats)]
    return run_jobs(jobs, progress, workers, address)


def write_csv(rows: list[Row], path: str, scenario_column: bool = False) -> None:
    from ..io import atomic_write_text

    buf = _io.StringIO()
    cols = (["scenario"] if scenario_column else []) + COLUMNS + EXTRA
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        d = r.csv()
        if scenario_column:
            d["scenario"] = r.scenario
        w.writerow(d)
    atomic_write_text(path, buf.getvalue())


def summary(rows: list[Row], key=lambda r: (r.method, r.n)) -> list[dict]:
    """Median, min, max of the total time per group, with success counts and plan lengths."""
    groups: dict = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    out = []
    for k, rs in sorted(groups.items(), key=lambda kv: tuple(str(x).zfill(6) for x in kv[0])):
        ts = [r.total_s for r in rs]
        ok = [r for r in rs if r.success]
        out.append(
            {
                "group": k,
                "runs": len(rs),
                "solved": len(ok),
                "median_s": statistics.median(ts),
                "min_s": min(ts),
                "max_s": max(ts),
                "structure_med": statistics.median(r.structure_s for r in rs),
                "poses_med": statistics.median(r.poses_s for r in rs),
                "planning_med": statistics.median(r.planning_s for r in rs),
                "actions_med": statistics.median(r.actions for r in ok) if ok else float("nan"),
                "generations_med": (
                    f"{statistics.median(r.generations for r in rs if r.generations is not None):.0f}"
                    if any(r.generations is not None for r in rs)
                    else ""
                ),
            }
        )
    return out


def print_summary(rows: list[Row], title: str, key=lambda r: (r.method, r.n), names=("method", "n")) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for n in names:
        table.add_column(n)
    for c in (
        "runs",
        "solved",
        "median s",
        "min s",
        "max s",
        "structure",
        "poses",
        "planning",
        "actions",
        "generations",
    ):
        table.add_column(c, justify="right")
    for s in summary(rows, key):
        table.add_row(
            *map(str, s["group"]),
            str(s["runs"]),
            str(s["solved"]),
            f"{s['median_s']:.3f}",
            f"{s['min_s']:.3f}",
            f"{s['max_s']:.3f}",
            f"{s['structure_med']:.3f}",
            f"{s['poses_med']:.3f}",
            f"{s['planning_med']:.3f}",
            f"{s['actions_med']:.0f}",
            s["generations_med"],
        )
    import sys

    Console(highlight=False, width=None if sys.stdout.isatty() else 150).print(table)


def run_bench(args) -> int:
    """The ``cgplus bench`` command."""
    from .plots import violin_plot

    def echo(r):
        return print(
            f"  {r.scenario} n={r.n} seed={r.seed} {r.method}: "
            f"{'ok' if r.success else 'FAILED'} {r.total_s:.3f} s, {r.actions} actions",
            flush=True,
        )

    if args.repeats is None:  # a large scene's run takes seconds: scale measures once unless asked
        args.repeats = 1 if args.suite == "scale" else 10
    if args.suite in ("startup", "scale"):
        from .scale import run_bench_scale

        return run_bench_scale(args)
    if args.suite == "replan":
        from .replan import run_bench_replan

        return run_bench_replan(args)
    if args.suite == "motion":
        from .motion import run_motion

        return run_motion(args)
    print(f"machine: {machine()}", flush=True)
    previous = getattr(args, "previous", None)
    if previous:
        return _run_side_by_side(args, previous, echo)
    if args.suite in GENERATED:
        sizes = list(args.sizes)  # parsed and bounded by the command line
        rows = run_stacking(
            sizes,
            args.repeats,
            args.seed,
            args.baseline,
            args.time_limit,
            progress=echo,
            ablation=args.ablation,
            baseline_max_n=args.baseline_max_n,
            workers=getattr(args, "workers", None),
            address=getattr(args, "address", None),
            example=args.suite,
        )
        if args.csv:
            write_csv(rows, args.csv)
            print(f"CSV written to {args.csv}")
        if args.plot:
            violin_plot(rows, args.plot)
            print(f"plot written to {args.plot}")
        print_summary(rows, f"{args.suite}: total seconds per instance")
        bad = [r for r in rows if r.method.startswith("cgplus") and r.checked is False]
    else:
        rows = run_scenarios(
            args.repeats,
            args.seed,
            args.time_limit,
            names=scenario_names(getattr(args, "examples", None)),
            progress=echo,
            workers=getattr(args, "workers", None),
            address=getattr(args, "address", None),
        )
        if args.csv:
            write_csv(rows, args.csv, scenario_column=True)
            print(f"CSV written to {args.csv}")
        print_summary(rows, "scenarios: total seconds per run", key=lambda r: (r.scenario,), names=("scenario",))
        bad = [r for r in rows if r.checked is False]
    if bad:
        print(f"{len(bad)} cgplus plan(s) failed cgplus check")
        return 1
    return 0
