"""Goal configuration synthesis (paper section III) on scenes built in code."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.errors import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.goal import GAParams, synthesize_goal
from cgplus.goal.problem import SynthesisProblem
from cgplus.goal.structure import evaluate, initial_genome
from cgplus.problem import Goal, Relation
from cgplus.rules import check_scene

from .scenes import box_and_cylinder_in_cabinet, build, movable, on_top, plates, table


def stacking_goal(n: int, order_seed: int | None = None) -> Goal:
    rels = [Relation(f"plate_{j}", "in", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1)]
    if order_seed is not None:
        np.random.default_rng(order_seed).shuffle(rels)
    return Goal(tuple(rels))


def assert_valid_goal(res, goal: Goal):
    assert res.status is Status.SOLVED, res.reason
    gg = res.goal_scene
    assert check_scene(gg) == []
    assert all(r.holds(gg) for r in goal.relations)


@pytest.mark.parametrize("n", [2, 4, 6])
def test_stacking_single_stack(n):
    g = plates(n, seed=n)
    goal = stacking_goal(n, order_seed=n)
    res = synthesize_goal(g, goal, seed=0, time_limit=30)
    assert_valid_goal(res, goal)
    gg = res.goal_scene
    assert gg.parent["plate_1"] == "table"
    for i in range(2, n + 1):
        assert gg.parent[f"plate_{i}"] == f"plate_{i - 1}"


def test_same_seed_same_goal():
    g = plates(5, seed=3)
    goal = stacking_goal(5, order_seed=1)
    a = synthesize_goal(g, goal, seed=7).goal_scene
    b = synthesize_goal(g, goal, seed=7).goal_scene
    for o in g.nodes:
        assert a.parent[o] == b.parent[o]
        np.testing.assert_array_equal(a.pose[o], b.pose[o])


def test_ga_finds_stack_from_the_initial_scene():
    """Without the rough goal's edits the GA alone must build the stack by crossover."""
    n = 5
    g = plates(n, seed=1)
    goal = stacking_goal(n, order_seed=2)
    sp = SynthesisProblem.build(g, goal)
    start = evaluate(sp, initial_genome(sp), GAParams())
    assert start.unmet == len(goal.relations)
    res = synthesize_goal(g, goal, seed=3, ga=GAParams(rough=False), time_limit=60)
    assert_valid_goal(res, goal)
    assert res.stats["generations"] > 1


def test_two_objects_that_do_not_fit_side_by_side_get_stacked():
    g = box_and_cylinder_in_cabinet(width=0.22)
    goal = Goal((Relation("box", "in", "cabinet"), Relation("cylinder", "in", "cabinet")), {"cabinet": "closed"})
    res = synthesize_goal(g, goal, seed=0, time_limit=30)
    assert_valid_goal(res, goal)
    gg = res.goal_scene
    assert {gg.parent["box"], gg.parent["cylinder"]} & {"box", "cylinder"}, "one must stand on the other"


def test_objects_not_named_stay_where_they_are():
    g = plates(3, seed=0)
    goal = Goal((Relation("plate_3", "on", "plate_1"),))
    res = synthesize_goal(g, goal, seed=0)
    assert_valid_goal(res, goal)
    np.testing.assert_allclose(res.goal_scene.pose["plate_2"], g.pose["plate_2"])
    np.testing.assert_allclose(res.goal_scene.pose["plate_1"], g.pose["plate_1"])


def _infeasible_cases():
    t = table((1.2, 0.8, 0.75))
    Tt = tf.translation([0, 0, 0.375])
    big = movable("big", P.box([0.6, 0.6, 0.2]))
    small = movable("small", P.box([0.1, 0.1, 0.1]))
    cone = movable("cone", P.cone(0.05, 0.1), surfaces=[])
    rows = [(t, "scene", "ground", Tt)]
    rows.append((big, "table", "top", on_top(rows, big, t, Tt, "top", -0.25, 0)))
    rows.append((small, "table", "top", on_top(rows, small, t, Tt, "top", 0.4, 0.2)))
    rows.append((cone, "table", "top", on_top(rows, cone, t, Tt, "top", 0.4, -0.2)))
    g = build(rows)
    cab = box_and_cylinder_in_cabinet(width=0.22)
    return [
        ("cone supports nothing", g, Goal((Relation("small", "on", "cone"),)), "no supporting surface"),
        (
            "contradictory on",
            g,
            Goal((Relation("small", "on", "big"), Relation("small", "on", "table"))),
            "contradictory",
        ),
        ("relation cycle", g, Goal((Relation("small", "in", "big"), Relation("big", "in", "small"))), "cycle"),
        ("fixture cannot move", g, Goal((Relation("table", "on", "big"),)), "fixture"),
        ("itself", g, Goal((Relation("big", "in", "big"),)), "itself"),
        ("too big for the cabinet", cab, Goal((Relation("box", "in", "cabinet"),)), None),
    ]


@pytest.mark.parametrize("name,g,goal,words", _infeasible_cases()[:-1], ids=[c[0] for c in _infeasible_cases()[:-1]])
def test_infeasible_goals_are_proven_quickly(name, g, goal, words):
    res = synthesize_goal(g, goal, seed=0, time_limit=10)
    assert res.status is Status.INFEASIBLE
    assert words in res.reason
    assert res.stats["generations"] == 0


def test_object_larger_than_the_container():
    g = box_and_cylinder_in_cabinet(width=0.10)  # the 0.15 x 0.15 x 0.12 box cannot enter in any orientation
    res = synthesize_goal(g, Goal((Relation("box", "in", "cabinet"),)), seed=0, time_limit=10)
    assert res.status is Status.INFEASIBLE
    assert "box" in res.reason and "cabinet" in res.reason


def test_time_limit_is_honoured():
    import time

    g = box_and_cylinder_in_cabinet(width=0.22)
    goal = Goal((Relation("box", "in", "cabinet"), Relation("cylinder", "in", "cabinet")))
    t = time.perf_counter()
    res = synthesize_goal(g, goal, seed=0, time_limit=0.05)
    assert time.perf_counter() - t < 1.0
    assert res.status in (Status.TIMEOUT, Status.SOLVED)


def test_stacking_ten_plates_every_seed_of_twenty():
    """The single stack of N = 10 is found for every one of 20 seeds (instances and GA seeds)."""
    import cgplus

    for seed in range(20):
        scene, goal = cgplus.load_example("stacking", n=10, seed=seed)
        res = synthesize_goal(scene, goal, seed=seed, time_limit=30)
        assert res.status is Status.SOLVED, (seed, res.reason)
        gg = res.goal_scene
        assert [gg.parent[f"plate_{i}"] for i in range(2, 11)] == [f"plate_{i}" for i in range(1, 10)]


def test_four_objects_tower():
    """Paper Fig. 3: the disk on the pedestal carries the box and a cone; no object stands on the pedestal alone."""
    import cgplus

    scene, goal = cgplus.load_example("four-objects")
    res = synthesize_goal(scene, goal, seed=0, time_limit=30)
    assert res.status is Status.SOLVED, res.reason
    gg = res.goal_scene
    assert gg.parent["disk"] == "pedestal"
    assert gg.parent["box"] == "disk"
    assert {gg.parent["cone_1"], gg.parent["cone_2"]} <= {"disk", "box"}
    assert check_scene(gg) == []


def test_wardrobe_bottle_flat_and_purple_box_on_its_side():
    import cgplus

    scene, goal = cgplus.load_example("wardrobe")
    res = synthesize_goal(scene, goal, seed=0, time_limit=60)
    assert res.status is Status.SOLVED, res.reason
    gg = res.goal_scene
    z = lambda o: abs(gg.pose[o][2, 2])  # noqa: E731  how upright the object's own z axis stands
    assert z("bottle") < 1e-6 and z("purple_box") < 1e-6
    assert gg.parent["cup"] == gg.parent["cylinder"] == "purple_box"


def test_a_spent_generation_budget_is_gave_up_not_timeout():
    from cgplus.goal import GAParams

    g = box_and_cylinder_in_cabinet(width=0.22)
    goal = Goal((Relation("box", "in", "cabinet"), Relation("cylinder", "in", "cabinet")))
    res = synthesize_goal(g, goal, seed=0, time_limit=None, ga=GAParams(generations=1, population=2))
    assert res.status is Status.GAVE_UP  # one generation of two finds nothing here (seed 0): no answer, no proof
    assert "search budget of 1 generations" in res.reason and "no proof" in res.reason
