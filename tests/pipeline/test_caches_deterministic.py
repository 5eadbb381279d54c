"""The caches (a scene's sweeps and free regions, steady faces, outlines' turned boxes) never change a plan."""

from __future__ import annotations

import numpy as np

import cgplus


def _fingerprint(plan):
    return [(str(a), None if a.pose is None else np.asarray(a.pose).round(9).tolist()) for a in plan.actions]


def test_a_seed_plans_the_same_with_cold_and_warm_caches():
    from cgplus.goal import fit
    from cgplus.rules import physics

    scene, goal = cgplus.load_example("wardrobe")
    caches = (fit._BOXES, physics._SWEEPS)
    for c in caches:
        c.clear()
    cold = cgplus.plan(scene, goal, seed=7, time_limit=60)
    assert cold.solved, cold.reason
    for seed in (0, 1):
        cgplus.plan(scene, goal, seed=seed, time_limit=60)  # other configurations fill the caches
    assert all(len(c) for c in caches)
    assert scene.memo.get("in_sweep") and scene.memo.get("free_region")  # remembered by the scene itself
    assert any(n.resting_faces.memo for n in scene.nodes.values())  # and by the shared faces
    warm = cgplus.plan(scene, goal, seed=7, time_limit=60)
    again, goal2 = cgplus.load_example("wardrobe")  # a fresh scene: new nodes, the same geometry
    fresh = cgplus.plan(again, goal2, seed=7, time_limit=60)
    assert _fingerprint(warm) == _fingerprint(cold) == _fingerprint(fresh)
