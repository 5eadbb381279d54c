"""Goal synthesis alone (paper III), in process: wall and CPU seconds, so that a shared machine's load shows.

Three sweeps:

- ``stacking``: the stacking example at the given sizes, seed 0 (the rough goal as head start);
- ``ablation``: the ``cgplus-ga`` ablation (``GAParams(rough=False)``), seeds 0..repeats-1;
- ``wardrobe``: the wardrobe example, seeds 0..19.

Run: ``python benchmarks/bench_goal.py stacking --sizes 100,200``,
``python benchmarks/bench_goal.py ablation --sizes 10,20 --repeats 10``,
``python benchmarks/bench_goal.py wardrobe``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import cgplus
from cgplus.goal import GAParams, synthesize_goal


def _run(scene, goal, seed, **kw):
    t, c = time.perf_counter(), time.process_time()
    r = synthesize_goal(scene, goal, seed=seed, time_limit=kw.pop("time_limit", 300), **kw)
    return r, time.perf_counter() - t, time.process_time() - c


def _summary(label, rows):
    wall = [w for _, w, _ in rows]
    cpu = [c for _, _, c in rows]
    ok = sum(r.status == "solved" for r, _, _ in rows)
    print(
        f"{label}: solved {ok}/{len(rows)}; wall median {statistics.median(wall):.3f} s (max {max(wall):.3f}); "
        f"CPU median {statistics.median(cpu):.3f} s (max {max(cpu):.3f})",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", choices=["stacking", "ablation", "wardrobe"])
    ap.add_argument("--sizes", default="10,20")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if args.sweep == "wardrobe":
        scene, goal = cgplus.load_example("wardrobe")
        rows = [_run(scene, goal, seed) for seed in range(20)]
        for seed, (r, w, c) in enumerate(rows):
            print(f"  seed {seed}: {r.status} wall {w:.3f} s CPU {c:.3f} s", flush=True)
        _summary("wardrobe, 20 seeds", rows)
        return
    for n in [int(s) for s in args.sizes.split(",")]:
        rows = []
        seeds = range(args.repeats) if args.sweep == "ablation" else [0]
        for seed in seeds:
            scene, goal = cgplus.load_example("stacking", n=n, seed=seed)
            kw = {"ga": GAParams(rough=False), "time_limit": 60} if args.sweep == "ablation" else {}
            r, w, c = _run(scene, goal, seed, **kw)
            rows.append((r, w, c))
            print(
                f"  n={n} seed={seed}: {r.status} wall {w:.3f} s CPU {c:.3f} s, "
                f"structure {r.timings['structure']:.3f} poses {r.timings['poses']:.3f}, "
                f"generations {r.stats['generations']}",
                flush=True,
            )
        _summary(f"{args.sweep} n={n}", rows)


if __name__ == "__main__":
    main()
