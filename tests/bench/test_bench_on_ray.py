"""``cgplus bench --workers N`` runs its sweep through the batch engine on Ray, with the same answers."""

from __future__ import annotations

import pytest

from cgplus.bench.runner import run_stacking


@pytest.mark.slow
def test_stacking_sweep_on_ray_matches_the_sequential_one():
    pytest.importorskip("ray")
    here = run_stacking([2, 3], repeats=2, seed=0, baseline="none", time_limit=60)
    ray = run_stacking([2, 3], repeats=2, seed=0, baseline="none", time_limit=60, workers=2)
    key = [(r.n, r.seed, r.method, r.success, r.actions, r.checked) for r in here]
    assert key == [(r.n, r.seed, r.method, r.success, r.actions, r.checked) for r in ray]
    assert all(r.success for r in ray)
