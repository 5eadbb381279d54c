"""Large-N stacking end to end, in process: this tree beside a previous one, in the same run.

Each run is a fresh interpreter with ``PYTHONPATH`` set to the source tree under
test: it builds the stacking example, times ``cgplus.plan`` (goal synthesis and
task planning, wall and CPU seconds), then checks the plan (R1-R7, timed
apart) and reports its own peak RSS. Runs of the two trees are interleaved so
that a shared machine's load falls on both alike.

Run: ``python benchmarks/bench_large_stacking.py --sizes 100,200,1000 --repeats 3 --previous /work/main/src``
(``--previous NAME=SRC`` names a tree; repeat it to compare several).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

_CHILD = r"""
import json, resource, sys, time
import cgplus
from cgplus.rules import check_plan
n, seed, limit = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
scene, goal = cgplus.load_example("stacking", n=n, seed=seed)
t, c = time.perf_counter(), time.process_time()
plan = cgplus.plan(scene, goal, seed=seed, time_limit=limit)
wall, cpu = time.perf_counter() - t, time.process_time() - c
t = time.perf_counter()
ok = plan.status == "solved" and check_plan(scene, plan, goal) == []
check = time.perf_counter() - t
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"status": str(plan.status), "wall": wall, "cpu": cpu, "check": check, "valid": ok,
                  "timings": plan.timings, "rss_mb": rss}))
"""


def _run(src: str, n: int, seed: int, limit: float) -> dict:
    env = {**os.environ, "PYTHONPATH": src}
    try:
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, str(n), str(seed), str(limit)],
            env=env,
            capture_output=True,
            text=True,
            timeout=limit + 300,
        )
    except subprocess.TimeoutExpired:
        return {"status": "killed", "valid": False}
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["?"])[-1]
        return {"status": f"error: {last[:120]}", "valid": False}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(rows: list[dict], key: str) -> str:
    vals = [r[key] for r in rows if key in r]
    return f"{statistics.median(vals):.2f}" if vals else "-"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="100,200,1000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=300.0)
    ap.add_argument(
        "--previous", action="append", default=[], metavar="[NAME=]SRC", help="another src directory (repeatable)"
    )
    ap.add_argument("--previous-max-n", type=int, default=None, help="skip the previous tree above this size")
    args = ap.parse_args(argv)
    this = str(Path(__file__).resolve().parents[1] / "src")
    trees = [("this", this)]
    for k, spec in enumerate(args.previous):
        name, _, src = spec.rpartition("=")
        trees.append((name or ("previous" if k == 0 else f"previous-{k + 1}"), src))
    results: dict[tuple[str, int], list[dict]] = {}
    for n in [int(x) for x in args.sizes.split(",")]:
        for seed in range(args.repeats):
            for name, src in trees:
                if name != "this" and args.previous_max_n is not None and n > args.previous_max_n:
                    continue
                r = _run(src, n, seed, args.time_limit)
                results.setdefault((name, n), []).append(r)
                print(name, n, seed, json.dumps(r), flush=True)
    print("\n| tree | N | runs valid | plan wall (median) | plan CPU | check | peak RSS MB |")
    print("|---|---|---|---|---|---|---|")
    for (name, n), rows in results.items():
        valid = sum(bool(r.get("valid")) for r in rows)
        print(
            f"| {name} | {n} | {valid}/{len(rows)} | {_median(rows, 'wall')} s | {_median(rows, 'cpu')} s | "
            f"{_median(rows, 'check')} s | {_median(rows, 'rss_mb')} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
