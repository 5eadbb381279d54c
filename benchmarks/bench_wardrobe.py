"""The wardrobe's tail: ``cgplus.plan`` on a built-in example, one seed after another, in process.

Prints wall and CPU seconds (``time.process_time``) per seed, then the median and the maximum over the
seeds; on a shared machine the CPU figures show what the load hides. Every plan is checked by
``cgplus check``'s rules (R1-R7) outside the timed region, and the run fails if one does not pass.

Run: ``python benchmarks/bench_wardrobe.py`` (the wardrobe, seeds 0-19), or
``python benchmarks/bench_wardrobe.py --example four-objects --seeds 20``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import cgplus
from cgplus.rules import check_plan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--example", default="wardrobe")
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    scene, goal = cgplus.load_example(args.example)
    wall, cpu = [], []
    for seed in range(args.seeds):
        t, c = time.perf_counter(), time.process_time()
        plan = cgplus.plan(scene, goal, seed=seed, time_limit=60)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        bad = check_plan(scene, plan, goal) if plan.solved else ["not solved"]
        phases = " ".join(f"{k} {plan.timings.get(k, 0.0):.3f}" for k in ("structure", "poses", "planning"))
        print(f"  seed {seed}: {plan.status} wall {wall[-1]:.3f} s CPU {cpu[-1]:.3f} s ({phases})", flush=True)
        if bad:
            raise SystemExit(f"seed {seed}: {bad[0]}")
    print(
        f"{args.example}, seeds 0-{args.seeds - 1}: wall median {statistics.median(wall):.3f} s, max {max(wall):.3f} s; "
        f"CPU median {statistics.median(cpu):.3f} s, max {max(cpu):.3f} s"
    )


if __name__ == "__main__":
    main()
