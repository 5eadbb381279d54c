"""The whole method on every built-in example: every plan passes cgplus check (R1-R7)."""

from __future__ import annotations

import numpy as np
import pytest

import cgplus
from cgplus.errors import Status
from cgplus.rules import check_plan

EXAMPLES = ["motivation", "two-boxes-cabinet", "four-objects", "wardrobe", "stacking", "door-blocked"]


def _plan(name: str, seed: int, n: int | None = None):
    scene, goal = cgplus.load_example(name, n=n, seed=0)
    plan = cgplus.plan(scene, goal, seed=seed, time_limit=60)
    return scene, goal, plan


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_plans_and_checks(name):
    scene, goal, plan = _plan(name, seed=0)
    assert plan.status is Status.SOLVED, plan.reason
    assert check_plan(scene, plan, goal) == []
    assert set(plan.timings) >= {"structure", "poses", "planning", "total"}


@pytest.mark.slow
@pytest.mark.parametrize("name", EXAMPLES)
def test_example_plans_for_twenty_seeds(name):
    for seed in range(20):
        scene, goal, plan = _plan(name, seed=seed)
        assert plan.status is Status.SOLVED, (seed, plan.reason)
        assert check_plan(scene, plan, goal) == [], seed


def _moves(plan):
    return [a for a in plan.actions if a.type in ("pick", "place")]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_wardrobe_plan_has_the_papers_structure(seed):
    """Paper V-B: open wardrobe, cabinet, drawer in order; rearrange; close drawer, cabinet, wardrobe."""
    scene, goal, plan = _plan("wardrobe", seed)
    assert plan.status is Status.SOLVED, plan.reason
    kinds = [(a.type, a.object) for a in plan.actions]
    assert kinds[:3] == [("open", "wardrobe"), ("open", "cabinet"), ("open", "drawer")]
    assert kinds[-3:] == [("close", "drawer"), ("close", "cabinet"), ("close", "wardrobe")]
    assert all(t in ("pick", "place") for t, _ in kinds[3:-3]), "no other open or close"
    gg = plan.goal_scene
    # the bottle lies flat, the purple box lies on its side and carries the cup and the cylinder
    up = lambda o: abs(gg.pose[o][:3, :3][2, 2])  # noqa: E731  (object z axis vs world z)
    assert up("bottle") < 1e-6
    assert up("purple_box") < 1e-6
    # the paper's: the cup and the cylinder on it; as good (same moves), the cup and the brown box
    on_purple = {o for o in ("cylinder", "brown_box") if gg.parent[o] == "purple_box"}
    assert gg.parent["cup"] == "purple_box" and len(on_purple) == 1
    assert all(gg.parent[o] == "drawer" for o in ("purple_box", "bottle", *({"cylinder", "brown_box"} - on_purple)))
    # no redundant moves: each object is picked at most twice (once aside, once to its goal) and
    # only the one that must wait for the purple box goes aside
    picks = [a.object for a in plan.actions if a.type == "pick"]
    assert sorted(set(picks)) == ["bottle", "brown_box", "cup", "cylinder", "purple_box"]
    assert {o: picks.count(o) for o in picks if picks.count(o) > 1} in ({}, {"cylinder": 2}, {"brown_box": 2})
    assert check_plan(scene, plan, goal) == []


def test_the_same_seed_gives_the_same_plan():
    _, _, a = _plan("wardrobe", seed=5)
    _, _, b = _plan("wardrobe", seed=5)
    assert [str(x) for x in a.actions] == [str(x) for x in b.actions]
    for x, y in zip(a.actions, b.actions):
        if x.pose is not None:
            np.testing.assert_array_equal(x.pose, y.pose)


@pytest.mark.parametrize("n", [2, 6, 10])
def test_stacking_is_one_stack_with_the_minimum_number_of_moves(n):
    scene, goal = cgplus.load_example("stacking", n=n, seed=n)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    gg = plan.goal_scene
    for i in range(2, n + 1):
        assert gg.parent[f"plate_{i}"] == f"plate_{i - 1}"
    stays = gg.parent["plate_1"] == scene.parent["plate_1"]
    assert len(plan.actions) == 2 * (n - 1) + (0 if stays else 2)
    assert check_plan(scene, plan, goal) == []
