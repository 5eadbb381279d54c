"""Micro-benchmark: one stability-plus-collision check of a placement in a 100-object scene.

The target: checking one placement (R4 stability of the placed object,
R6 collisions against the scene) costs well under a millisecond of Python
beyond the collision library's own calls. The scene is the built-in random
generator at 100 objects; each check moves one object to a random free spot
on the table and runs

- ``planner``: the task planner's :class:`cgplus.task.feasibility.PlacementChecker`
  (cached AABBs, the path run thousands of times), and
- ``rules``: :func:`cgplus.rules.physics.stability_violation` plus
  :func:`cgplus.rules.physics.penetrations` against every object (the
  independent judge behind ``cgplus check``).

The coal share is measured by timing the same checks with the distance query
replaced by one that returns at once.

Run: ``python benchmarks/bench_placement.py [--n 100] [--checks 500] [--seed 0]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import cgplus
from cgplus.geometry.collision import DistanceQuery
from cgplus.rules.physics import penetrations, stability_violation
from cgplus.task.feasibility import PlacementChecker


class _NoGeometry(DistanceQuery):
    def __call__(self, a, Ta, b, Tb):
        return 1.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--checks", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    g, _ = cgplus.load_example("random", n=args.n, seed=args.seed)
    r = np.random.default_rng(args.seed)
    movable = [o for o, n in g.nodes.items() if n.movable]
    poses = []
    for _ in range(args.checks):
        o = movable[int(r.integers(len(movable)))]
        T = g.pose[o].copy()
        T[:2, 3] += r.normal(0, 0.01, 2)
        poses.append((o, T))
    print(f"scene: {len(g.nodes)} objects, {sum(len(n.primitives) for n in g.nodes.values())} primitives")

    def run(kind: str, query) -> float:
        checker = PlacementChecker(query)
        times = []
        for o, T in poses:
            old = g.pose[o]
            g.pose[o] = T
            t = time.perf_counter()
            if kind == "planner":
                checker.after_place(g, o)
            else:
                stability_violation(g, o)
                penetrations(g, [o], None, query)
            times.append(time.perf_counter() - t)
            g.pose[o] = old
        return statistics.median(times)

    for kind in ("planner", "rules"):
        full = run(kind, DistanceQuery())
        bare = run(kind, _NoGeometry())
        print(
            f"{kind:8s} median per check: {full * 1e6:7.1f} us; without coal's geometry: {bare * 1e6:7.1f} us "
            f"(Python overhead), coal: {(full - bare) * 1e6:6.1f} us"
        )


if __name__ == "__main__":
    main()
