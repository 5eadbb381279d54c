"""``cgplus bench startup`` and ``cgplus bench scale``: whole-process figures.

``startup`` times ``cgplus --help``, ``check`` of a small scene and ``plan`` of
stacking N = 10 as fresh processes (:mod:`.startup`). ``scale`` generates
random scenes of growing size where a few objects move (``cgplus example
random --n N --movers 3``), or with ``--family stacking`` N plates that all
move into one stack (``cgplus example stacking --n N``), and runs ``cgplus
plan`` on each as a fresh process under a time limit: wall time, CPU time,
peak memory, the plan's status and phases, and whether ``cgplus check``
accepts the plan; it also records the generators' peak memory.

``--previous SRC`` runs every command a second time, interleaved, with
``PYTHONPATH=SRC`` (another checkout's ``src``), so that the report puts each
figure next to the previous code's, measured in the same run.
"""

from __future__ import annotations

import csv
import io as _io
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

from .startup import _env, _run_once, import_costs


@dataclass
class ScaleRow:
    code: str
    n: int
    objects: int
    movers: int
    status: str
    wall_s: float
    cpu_s: float
    peak_mb: float
    load_s: float
    total_s: float
    gen_peak_mb: float
    valid: str = ""
    """``yes`` / ``no`` from ``cgplus check`` of a solved plan, empty otherwise."""


def _envs(previous: str | None) -> list[tuple[str, dict]]:
    here = _env()
    out = [("this", here)]
    if previous:
        prev = dict(here)
        prev["PYTHONPATH"] = os.path.abspath(previous)
        out.append(("previous", prev))
    return out


def _cg() -> list[str]:
    return [sys.executable, "-m", "cgplus.cli"]


FAMILIES = ("random", "stacking")
"""Problem families of ``bench scale``: random scenes where ``movers`` objects move, or N plates into one stack."""


def _generator(family: str, n: int, movers: int, seed: int) -> list[str]:
    if family == "stacking":
        return [*_cg(), "example", "stacking", "--n", str(n), "--seed", str(seed)]
    return [*_cg(), "example", "random", "--n", str(n), "--movers", str(movers), "--seed", str(seed)]


def _valid(case: Path, plan: Path) -> str:
    """``yes`` if ``cgplus check`` accepts the plan (run as a child, not timed), else ``no``."""
    argv = [*_cg(), "check", str(case / "scene.json"), "--goal", str(case / "goal.json"), "--plan", str(plan), "-q"]
    return "yes" if subprocess.run(argv, env=_env(), capture_output=True).returncode == 0 else "no"


def run_scale(
    sizes: list[int],
    movers: int = 3,
    seed: int = 0,
    time_limit: float = 60.0,
    previous: str | None = None,
    progress=None,
    family: str = "random",
    check: bool = True,
    repeats: int = 1,
) -> list[ScaleRow]:
    """One scene of ``family`` per size, planned ``repeats`` times as a fresh process by this code (and ``previous``).

    The runs of the two codes alternate, so that both see the same load.
    """
    rows = []
    with tempfile.TemporaryDirectory(prefix="cgplus-scale-") as d:
        for n in sizes:
            case = Path(d) / f"n{n}"
            _, _, gen_peak = _run_once([*_generator(family, n, movers, seed), "-o", str(case)], _env())
            scene = json.loads((case / "scene.json").read_text())
            goal = json.loads((case / "goal.json").read_text())
            moving = len(goal.get("relations", ())) if family == "stacking" else movers
            for code, env in [ce for _ in range(repeats) for ce in _envs(previous)]:
                out = case / f"plan-{code}.json"
                argv = [*_cg(), "plan", str(case / "scene.json"), str(case / "goal.json"), "-o", str(out)]
                argv += ["--time-limit", f"{time_limit:g}", "-q"]
                # any exit: a crash of the previous code (e.g. a RecursionError, exit 2) is a row, not the end
                wall, cpu, peak = _run_once(argv, env, ok=range(256))
                try:
                    plan = json.loads(out.read_text())
                except (OSError, ValueError):
                    plan = {"status": "crashed (no plan file)", "timings": {}}
                tm = plan.get("timings", {})
                rows.append(
                    ScaleRow(
                        code,
                        n,
                        len(scene["objects"]),
                        moving,
                        plan["status"],
                        wall,
                        cpu,
                        peak,
                        max(0.0, wall - float(tm.get("total", wall))),
                        float(tm.get("total", float("nan"))),
                        gen_peak,
                        _valid(case, out) if check and plan["status"] == "solved" else "",
                    )
                )
                if progress:
                    progress(rows[-1])
    return rows


def medians(rows: list[ScaleRow]) -> list[ScaleRow]:
    """One row per code and size: the median of each time and of peak memory; statuses and verdicts joined."""
    groups: dict[tuple[str, int], list[ScaleRow]] = {}
    for r in rows:
        groups.setdefault((r.code, r.objects), []).append(r)
    out = []
    for rs in groups.values():
        med = {
            f: statistics.median(getattr(r, f) for r in rs) for f in ("wall_s", "cpu_s", "peak_mb", "load_s", "total_s")
        }
        joined = {f: "/".join(sorted({getattr(r, f) for r in rs} - {""})) for f in ("status", "valid")}
        out.append(replace(rs[0], **med, **joined))
    return out


def generator_memory(sizes: list[int], progress=None, families=FAMILIES) -> list[tuple[str, int, float, float]]:
    """Peak memory (MB) and wall time of ``cgplus example stacking|random --n N`` as fresh processes."""
    out = []
    with tempfile.TemporaryDirectory(prefix="cgplus-gen-") as d:
        for name in families:
            for n in sizes:
                try:
                    wall, _, peak = _run_once(
                        [*_cg(), "example", name, "--n", str(n), "-o", str(Path(d) / f"{name}{n}")], _env()
                    )
                except RuntimeError:  # beyond what this generator makes (it says so and exits 2)
                    continue
                out.append((name, n, peak, wall))
                if progress:
                    progress(out[-1])
    return out


def scale_plot(rows: list[ScaleRow], path: str, family: str = "random") -> None:
    """Log-log plot of wall time and peak memory of ``cgplus plan`` against the number of objects."""
    from .._optional import require

    require("matplotlib", extra="viz")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(9, 3.6))
    rows = medians(rows)
    for code, style in (("this", "o-"), ("previous", "s--")):
        # a run that crashed has no times to draw (the previous code at 1000 plates)
        rs = sorted((r for r in rows if r.code == code and not r.status.startswith("crashed")), key=lambda r: r.objects)
        if not rs:
            continue
        x = [r.objects for r in rs]
        ax_t.loglog(x, [r.wall_s for r in rs], style, label=f"{code}: wall")
        ax_t.loglog(x, [r.load_s for r in rs], style, alpha=0.4, label=f"{code}: start-up + loading + writing")
        ax_t.loglog(x, [r.total_s for r in rs], style, alpha=0.7, lw=2.5, label=f"{code}: planning (pipeline)")
        ax_m.loglog(x, [r.peak_mb for r in rs], style, label=f"{code}: cgplus plan")
        ax_m.loglog(
            x, [r.gen_peak_mb for r in rs], ":", alpha=0.6, label=f"cgplus example {family}" if code == "this" else None
        )
    for ax, what in ((ax_t, "seconds"), (ax_m, "peak RSS, MB")):
        ax.set_xlabel("objects in the scene")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    ax_t.set_title(_what(family, rows[0].movers if rows else 3, short=True))
    ax_m.set_title("peak memory")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _what(family: str, movers: int, short: bool = False) -> str:
    if family == "stacking":
        return "cgplus plan, N plates into one stack" if short else "N plates into one stack (all move)"
    return f"cgplus plan, {movers} objects move" if short else f"random scenes where {movers} objects move"


def _write_csv(path: str, header: list[str], rows: list[list]) -> None:
    from ..io import atomic_write_text

    buf = _io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def run_bench_scale(args) -> int:
    """The ``cgplus bench startup`` and ``cgplus bench scale`` commands."""
    from rich.console import Console
    from rich.table import Table

    console = Console(highlight=False, width=None if sys.stdout.isatty() else 160)
    previous = getattr(args, "previous", None)
    if args.suite == "startup":
        from .startup import run_startup

        rows = []
        for code, env in _envs(previous):
            rows += [(code, r) for r in run_startup(args.repeats, n=10, seed=args.seed, env=env)]
        table = Table(title="start-up: whole process (seconds; median of the runs)")
        for c in ("code", "command", "runs", "wall median", "wall min", "cpu median", "peak MB", "heavy imports (ms)"):
            table.add_column(c)
        for code, r in rows:
            imp = ", ".join(f"{k} {v:.0f}" for k, v in sorted(r.imports_ms.items(), key=lambda kv: -kv[1]))
            table.add_row(
                code,
                r.name,
                str(len(r.wall_s)),
                f"{r.wall_median:.3f}",
                f"{min(r.wall_s):.3f}",
                f"{r.cpu_median:.3f}",
                f"{r.peak_mb:.0f}",
                imp,
            )
        console.print(table)
        if args.csv:
            _write_csv(
                args.csv,
                ["code", "command", "runs", "wall_median_s", "wall_min_s", "cpu_median_s", "peak_mb"],
                [
                    [c, r.name, len(r.wall_s), f"{r.wall_median:.4f}", f"{min(r.wall_s):.4f}", f"{r.cpu_median:.4f}"]
                    + [f"{r.peak_mb:.1f}"]
                    for c, r in rows
                ],
            )
        return 0
    sizes = list(args.objects)
    family = getattr(args, "family", "random")
    t = time.perf_counter()

    def echo(r: ScaleRow) -> None:
        print(
            f"  n={r.n} ({r.objects} objects) {r.code}: {r.status} wall {r.wall_s:.2f} s, "
            f"peak {r.peak_mb:.0f} MB (generator {r.gen_peak_mb:.0f} MB)",
            flush=True,
        )

    rows = run_scale(
        sizes,
        seed=args.seed,
        time_limit=args.time_limit,
        previous=previous,
        progress=echo,
        family=family,
        repeats=args.repeats,
    )
    gens = generator_memory(sizes, families=(family,))
    title = f"scale: cgplus plan of {_what(family, 3)} (time limit {args.time_limit:g} s; medians of {args.repeats})"
    table = Table(title=title)
    for c in ("code", "objects", "status", "valid", "wall s", "cpu s", "start-up + load s", "planning s", "peak MB"):
        table.add_column(c, justify="right")
    for r in medians(rows):
        table.add_row(
            r.code,
            str(r.objects),
            r.status,
            r.valid or "-",
            f"{r.wall_s:.2f}",
            f"{r.cpu_s:.2f}",
            f"{r.load_s:.2f}",
            f"{r.total_s:.2f}",
            f"{r.peak_mb:.0f}",
        )
    console.print(table)
    gt = Table(title="generators: peak memory of cgplus example NAME --n N")
    for c in ("example", "n", "peak MB", "wall s"):
        gt.add_column(c, justify="right")
    for name, n, peak, wall in gens:
        gt.add_row(name, str(n), f"{peak:.0f}", f"{wall:.2f}")
    console.print(gt)
    if args.csv:
        _write_csv(
            args.csv,
            ["code", "n", "objects", "status", "valid", "wall_s", "cpu_s", "load_s", "planning_s", "peak_mb"]
            + ["gen_peak_mb"],
            [
                [r.code, r.n, r.objects, r.status, r.valid, f"{r.wall_s:.3f}", f"{r.cpu_s:.3f}", f"{r.load_s:.3f}"]
                + [f"{r.total_s:.3f}", f"{r.peak_mb:.1f}", f"{r.gen_peak_mb:.1f}"]
                for r in rows
            ],
        )
        print(f"CSV written to {args.csv}")
    if args.plot:
        scale_plot(rows, args.plot, family)
        print(f"plot written to {args.plot}")
    print(
        f"bench scale: {time.perf_counter() - t:.0f} s; median wall {statistics.median(r.wall_s for r in rows):.2f} s"
    )
    return 0


__all__ = ["run_bench_scale", "run_scale", "medians", "generator_memory", "scale_plot", "import_costs"]
