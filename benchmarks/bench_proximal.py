"""Micro-benchmark of the placement check the pose optimiser runs thousands of times.

A random scene of 100 boxes on the ground is built by hand as a ContactGraph;
each check places one object at a random pose, refreshes its row of the
:class:`~cgplus.graph.proximal.AabbIndex`, and asks for its collisions with
every other object. The script reports the time per check, the coal calls per
check, and the Python overhead (the same checks with a distance query that
does no geometry).

Run: ``python benchmarks/bench_proximal.py [--n 100] [--checks 2000] [--seed 0]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cgplus.geometry import primitives
from cgplus.geometry import transforms as tf
from cgplus.geometry.collision import DistanceQuery
from cgplus.graph import ContactGraph, ObjectNode
from cgplus.graph.proximal import AabbIndex, collisions
from cgplus.utils import rng


def random_box_scene(n: int, seed) -> ContactGraph:
    """``n`` boxes (5-20 cm) at random xy and yaw in a square holding them at ~10% coverage."""
    r = rng(seed)
    side = np.sqrt(n * 0.15**2 / 0.1)
    nodes, parent, surface, pose = {}, {}, {}, {}
    for k in range(n):
        size = r.uniform(0.05, 0.2, 3)
        o = f"box{k}"
        nodes[o] = ObjectNode(o, "box", (primitives.box(size),), mass=1.0)
        parent[o], surface[o] = "scene", "ground"
        x, y = r.uniform(0, side, 2)
        pose[o] = tf.planar(x, y, r.uniform(-np.pi, np.pi)) @ tf.translation([0, 0, size[2] / 2])
    return ContactGraph(nodes, parent, surface, pose, name="bench")


class _CountingQuery(DistanceQuery):
    def __init__(self, fake: bool = False):
        super().__init__()
        self.calls = 0
        self.fake = fake

    def __call__(self, a, Ta, b, Tb):
        self.calls += 1
        return 1.0 if self.fake else super().__call__(a, Ta, b, Tb)


def run(n: int, checks: int, seed: int) -> dict[str, float]:
    g = random_box_scene(n, seed)
    index = AabbIndex(g)
    r = rng(seed + 1)
    ids = list(g.nodes)
    side = float(index.boxes[:, 1, :2].max())
    moves = [(ids[r.integers(n)], tf.planar(*r.uniform(0, side, 2), r.uniform(-np.pi, np.pi))) for _ in range(checks)]
    out = {}
    for label, fake in (("real", False), ("fake", True)):
        q = _CountingQuery(fake)
        hits = 0
        t0 = time.perf_counter()
        for o, P in moves:
            T = P @ tf.translation([0, 0, g.nodes[o].primitives[0].size[2] / 2])
            g.pose[o] = T
            index.update([o])
            hits += len(collisions(g, [o], index=index, query=q))
        dt = (time.perf_counter() - t0) / checks
        out[f"{label}_s"] = dt
        out[f"{label}_calls"] = q.calls / checks
        out[f"{label}_hits"] = hits / checks
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--checks", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    res = run(a.n, a.checks, a.seed)
    print(f"{a.n} boxes, {a.checks} placement checks")
    print(
        f"  per check:            {res['real_s'] * 1e6:8.1f} us  ({res['real_calls']:.2f} coal calls, "
        f"{res['real_hits']:.2f} collisions found)"
    )
    print(f"  Python overhead only: {res['fake_s'] * 1e6:8.1f} us  (same checks, distance query stubbed)")


if __name__ == "__main__":
    main()
