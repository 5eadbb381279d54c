"""``cgplus bench startup``: whole-process timings of the command line.

A user runs the command, not the planner: what counts is the wall time of a
fresh ``cgplus`` process, imports included. Each command runs ``repeats``
times as a child process (after one untimed warm-up that also writes the
byte-code cache); the report gives the median wall time, the median CPU time
(user + system, less sensitive to other load on a shared machine) and the
peak resident memory, read from ``os.wait4`` for that one child. One more run
under ``python -X importtime`` lists what the heavy third-party packages cost.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

HEAVY = (
    "numpy",
    "msgspec",
    "pydantic",
    "shapely",
    "rich",
    "coal",
    "trimesh",
    "scipy",
    "networkx",
    "matplotlib",
    "pybullet",
)
"""Packages whose import time the report lists (those a plan could pull in)."""


@dataclass
class StartupRow:
    name: str
    command: str
    wall_s: list[float]
    cpu_s: list[float]
    peak_mb: float
    imports_ms: dict[str, float]

    @property
    def wall_median(self) -> float:
        return statistics.median(self.wall_s)

    @property
    def cpu_median(self) -> float:
        return statistics.median(self.cpu_s)


def _env() -> dict:
    env = dict(os.environ)
    # a byte-code cache is what an installed package has; without it every run re-compiles cgplus
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


_LAUNCHER = """
import os, sys, time
out, argv = sys.argv[1], sys.argv[2:]
t = time.perf_counter()
pid = os.posix_spawn(argv[0], argv, os.environ)
_, status, ru = os.wait4(pid, 0)
with open(out, "w") as f:
    f.write(f"{time.perf_counter() - t} {ru.ru_utime + ru.ru_stime} {ru.ru_maxrss} {os.waitstatus_to_exitcode(status)}")
"""
"""Runs one command and writes its wall time, CPU time, peak RSS (kB) and exit status to a file."""


def _run_once(argv: list[str], env: dict, ok=(0,)) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds and peak RSS (MB) of one child process (its exit status in ``ok``).

    The command is started by a small launcher process (``python -S``):
    Linux counts the memory of the process a child was forked from in the
    child's peak, so a child of this (large) process would report this size.
    """
    with tempfile.TemporaryDirectory() as d:
        res, err = Path(d) / "res", Path(d) / "err"
        with open(err, "wb") as fh:
            subprocess.run(
                [sys.executable, "-S", "-c", _LAUNCHER, str(res), *argv],
                stdout=subprocess.DEVNULL,
                stderr=fh,
                env=env,
                check=True,
            )
        wall, cpu, rss, code = res.read_text().split()
        if int(code) not in ok:
            tail = err.read_text(errors="replace").strip()[-300:]
            raise RuntimeError(f"{' '.join(argv)} exited {code}: {tail}")
    return float(wall), float(cpu), int(rss) / 1024.0


def import_costs(argv: list[str], env: dict) -> dict[str, float]:
    """Cumulative import time (ms) of each :data:`HEAVY` package in one run under ``-X importtime``."""
    p = subprocess.run([argv[0], "-X", "importtime", *argv[1:]], capture_output=True, text=True, env=env)
    out: dict[str, float] = {}
    for line in p.stderr.splitlines():
        if not line.startswith("import time:"):
            continue
        parts = line.split("|")
        if len(parts) != 3 or not parts[1].strip().isdigit():
            continue
        name = parts[2].strip()
        if name in HEAVY:
            out[name] = max(out.get(name, 0.0), int(parts[1]) / 1000.0)
    return out


def commands(workdir: Path, n: int = 10, seed: int = 0) -> list[tuple[str, list[str]]]:
    """The timed command lines: ``--help``, ``check`` of a small scene, ``plan`` of stacking ``n``."""
    from .. import examples
    from ..io.files import write_document

    scene, goal = examples.get_example("stacking", n=n, seed=seed)
    write_document(workdir / "scene.json", scene)
    write_document(workdir / "goal.json", goal)
    small, _ = examples.get_example("motivation")
    write_document(workdir / "small.json", small)
    cg = [sys.executable, "-m", "cgplus.cli"]
    return [
        ("--help", [*cg, "--help"]),
        ("check small scene", [*cg, "check", str(workdir / "small.json")]),
        (
            f"plan stacking N={n}",
            [*cg, "plan", str(workdir / "scene.json"), str(workdir / "goal.json"), "-o", str(workdir / "plan.json")],
        ),
    ]


def run_startup(
    repeats: int = 10, n: int = 10, seed: int = 0, env: dict | None = None, progress=None
) -> list[StartupRow]:
    """Time each of :func:`commands` ``repeats`` times as a fresh process (environment ``env``)."""
    env = _env() if env is None else env
    rows = []
    with tempfile.TemporaryDirectory(prefix="cgplus-startup-") as d:
        for name, argv in commands(Path(d), n, seed):
            _run_once(argv, env, ok=(0, 1))  # warm-up: file cache, byte-code cache
            runs = [_run_once(argv, env, ok=(0, 1)) for _ in range(repeats)]
            row = StartupRow(
                name,
                "cgplus " + " ".join(Path(a).name if os.sep in a else a for a in argv[3:]),
                [r[0] for r in runs],
                [r[1] for r in runs],
                max(r[2] for r in runs),
                import_costs(argv, env),
            )
            rows.append(row)
            if progress:
                progress(row)
    return rows
