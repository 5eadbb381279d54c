"""Batch runs on Ray: 1 worker against 2 on the same problems, and the answers against a sequential run.

The target: on a 2-core machine 2 Ray workers plan about twice as fast as 1,
with answers identical to a sequential run with the same seeds. This
runs ``cgplus batch SPEC --check`` sequentially once, then alternately with
``--workers 1`` and ``--workers 2`` (``--rounds`` times each, so that both
see the same load on a shared machine), and prints per mode the median wall
time after Ray's start-up, the throughput, the CPU seconds the planner used
(the ``cpu_s`` column), the average number of problems running at once
(the sum of the rows' ``wall_s`` over the elapsed time), and whether every
row's status, action count and ``plan_sha256`` equal the sequential run's.

``--burn`` runs the control experiment instead: 8 tasks of 1 CPU second of
pure Python each, through the same engine with 1 and 2 workers. On an idle
2-core machine 2 workers take half the time; where they do not, the machine
is not giving this session a second core (see BENCHMARKS.md).

Run: ``python benchmarks/bench_batch.py [--spec random:n=12:seeds=0-199] [--rounds 3] [--out /tmp/cgplus-bench-batch] [--burn]``
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import time
from pathlib import Path

from cgplus.batch import parse_problems, run_batch


def burn(_: int, seconds: float) -> float:
    """Spin for ``seconds`` of this process's CPU time; the wall time it took."""
    t, w = time.process_time(), time.perf_counter()
    while time.process_time() - t < seconds:
        pass
    return time.perf_counter() - w


def control(rounds: int) -> None:
    """8 tasks of 1 CPU second with 1 and 2 workers, alternated ``rounds`` times (see the module docstring)."""
    from cgplus.batch import Engine

    times: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(rounds):
        for workers in (1, 2):
            with Engine(workers) as engine:
                t = time.perf_counter()
                list(engine.map_unordered(burn, range(8), 1.0))
                times[workers].append(time.perf_counter() - t)
            print(f"{workers} worker(s): 8 CPU-seconds in {times[workers][-1]:.1f} s, load {os.getloadavg()[0]:.1f}")
    one, two = statistics.median(times[1]), statistics.median(times[2])
    print(f"medians: 1 worker {one:.1f} s, 2 workers {two:.1f} s, speed-up {one / two:.2f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default="random:n=12:seeds=0-199")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="/tmp/cgplus-bench-batch")
    ap.add_argument("--burn", action="store_true", help="the CPU-only control experiment")
    args = ap.parse_args()
    if args.burn:
        return control(args.rounds)
    problems = parse_problems(args.spec)
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    runs: dict[str, list] = {"sequential": [], "1 worker": [], "2 workers": []}
    modes = [("sequential", None)] + [m for _ in range(args.rounds) for m in (("1 worker", 1), ("2 workers", 2))]
    for k, (name, workers) in enumerate(modes):
        load = os.getloadavg()[0]
        res = run_batch(problems, out / f"{k}", workers=workers, check=True, progress=False)
        elapsed = res.wall_s - res.startup_s
        runs[name].append((elapsed, res, load))
        print(f"{name:>10}: {elapsed:6.1f} s (+ start-up {res.startup_s:4.1f} s), load before {load:.1f}", flush=True)
    ref = runs["sequential"][0][1].rows
    key = [(r["problem"], r["status"], r["actions"], r["plan_sha256"]) for r in ref]
    print(
        f"\n{args.spec}: {len(problems)} problems, --check, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d %H:%M')}"
    )
    print("| mode | runs | median s | problems/s | CPU s (sum) | running at once | solved, valid | = sequential |")
    print("|---|---|---|---|---|---|---|---|")
    for name, rs in runs.items():
        med = statistics.median(e for e, _, _ in rs)
        cpu = statistics.median(sum(r["cpu_s"] for r in res.rows) for _, res, _ in rs)
        at_once = statistics.median(sum(r["wall_s"] for r in res.rows) / e for e, res, _ in rs)
        ok = all(res.ok for _, res, _ in rs)
        same = all(
            [(r["problem"], r["status"], r["actions"], r["plan_sha256"]) for r in res.rows] == key for _, res, _ in rs
        )
        print(
            f"| {name} | {len(rs)} | {med:.1f} | {len(problems) / med:.2f} | {cpu:.1f} | {at_once:.2f} | {'all' if ok else 'NOT all'} | {'identical' if same else 'DIFFERENT'} |"
        )
    one = statistics.median(e for e, _, _ in runs["1 worker"])
    two = statistics.median(e for e, _, _ in runs["2 workers"])
    print(f"\nspeed-up of 2 workers over 1 (medians): {one / two:.2f}x")


if __name__ == "__main__":
    main()
