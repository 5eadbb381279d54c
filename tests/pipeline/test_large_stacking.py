"""Stacking beyond the paper's sizes: a chain goal of 150 plates, planned and checked end to end."""

from __future__ import annotations

import inspect
import sys

import pytest

import cgplus
from cgplus.errors import Status
from cgplus.rules import check_plan


@pytest.mark.slow
def test_a_chain_of_150_plates_is_one_stack_that_passes_the_check_without_deep_recursion():
    n = 150
    scene, goal = cgplus.load_example("stacking", n=n, seed=0)
    assert len(goal.relations) == n - 1  # the compact form: each plate above the one before
    old = sys.getrecursionlimit()
    # no phase may recurse once per plate or per step: 100 frames beyond this one leave no room for that
    sys.setrecursionlimit(len(inspect.stack(0)) + 100)
    try:
        plan = cgplus.plan(scene, goal, seed=0, time_limit=120)
        violations = check_plan(scene, plan, goal)
    finally:
        sys.setrecursionlimit(old)
    assert plan.status is Status.SOLVED, plan.reason
    assert violations == []
    gg = plan.goal_scene
    for i in range(2, n + 1):
        assert gg.parent[f"plate_{i}"] == f"plate_{i - 1}"
    stays = gg.parent["plate_1"] == scene.parent["plate_1"]
    assert len(plan.actions) == 2 * (n - 1) + (0 if stays else 2)
