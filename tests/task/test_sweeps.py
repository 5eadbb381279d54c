"""Task planning around doors and drawers (motion.md): blockers go aside first, loads ride along, check agrees."""

from __future__ import annotations

import pytest

from cgplus.examples.articulated import cube, door_scene, drawer_scene
from cgplus.io import load_scene
from cgplus.pipeline import plan as solve
from cgplus.problem import Goal, Relation
from cgplus.rules import check_plan
from cgplus.rules.physics import sweep_penetrations
from cgplus.task.sweeps import SweepGuard, clear_sweeps, configured


def _solve(g, goal, seed=0):
    plan = solve(g, goal, seed=seed, time_limit=60)
    assert plan.solved, plan.reason
    assert check_plan(g, plan, goal) == []
    return plan


def _steps(plan):
    return [f"{a.type} {a.object}" for a in plan.actions]


CUP_IN = Goal((Relation("cup", "in", "cabinet"),), {"cabinet": "closed"})


@pytest.mark.parametrize("seed", [0, 1])
def test_box_in_the_swing_goes_aside_before_open_and_back_after_close(seed):
    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    assert {o for o, _, _ in sweep_penetrations(g, "cabinet", "open")} == {"box"}
    plan = _solve(g, CUP_IN, seed)
    s = _steps(plan)
    assert s.index("pick box") < s.index("open cabinet") < s.index("close cabinet") < len(s) - 1
    assert s[-2:] == ["pick box", "place box"]  # back to where it stood, once the door is shut


def test_clear_sweeps_adds_an_aside_and_a_return_only_for_blockers():
    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    status = {"cabinet": "closed"}
    moves = clear_sweeps(g, g, [], status)
    assert moves == []  # the door never moves: nothing to clear
    moves = clear_sweeps(g, g, [], {"cabinet": "opened"})
    assert [(m.object, m.kind) for m in moves] == [("box", "aside"), ("box", "goal")]


def test_drawer_opens_past_a_box_that_must_go_into_it():
    g = load_scene(drawer_scene(status="closed", box_xy=(0.45, 0.0)))
    goal = Goal((Relation("box", "in", "drawer"), Relation("cup", "on", "table")), {"drawer": "closed"})
    plan = _solve(g, goal)
    s = _steps(plan)
    assert s.index("pick box") < s.index("open drawer")
    assert s[-1] == "close drawer"


def test_drawer_load_rides_along_and_goal_scene_is_in_the_final_configuration():
    g = load_scene(drawer_scene(status="opened", box_xy=(0.6, 0.3)))
    goal = Goal((Relation("box", "in", "drawer"),), {"drawer": "closed"})
    plan = _solve(g, goal)
    assert _steps(plan)[-1] == "close drawer"
    gg = plan.goal_scene
    assert gg.status["drawer"] == "closed" and gg.q["drawer"] == 0.0
    # the cup never moved relative to its drawer, and the drawer took it back inside
    assert gg.pose["cup"][0, 3] == pytest.approx(0.0)


def test_nothing_is_put_down_where_a_pending_open_sweeps():
    g = load_scene(door_scene(box_xy=None))
    h = g.copy()
    h.move_subtree("cup", "table", g.surface["cup"], g.pose["cup"].copy())
    guard = SweepGuard(lambda: [("open", "cabinet")])
    assert guard(h, ["cup"]) is None
    doc = door_scene(box_xy=(0.45, 0.0))
    b = load_scene(doc)
    assert "in the way of open cabinet" in guard(b, ["box"])
    assert SweepGuard(lambda: [])(b, ["box"]) is None


def test_a_door_that_ends_opened_keeps_goal_objects_out_of_where_it_ends():
    doc = door_scene(box_xy=None)
    doc["objects"][0]["geometry"][0]["size"] = [1.0, 0.4, 0.4]  # a narrow table: the door's side is most of it
    doc["objects"][0]["pose"]["xyz"] = [0.3, 0, 0.2]
    doc["objects"] = [o for o in doc["objects"] if o["id"] != "cup"]
    doc["objects"].append(cube("box", (0.0, 0.0, 0.85)))
    g = load_scene(doc)
    goal = Goal((Relation("box", "on", "table"),), {"cabinet": "opened"})
    plan = _solve(g, goal)
    gg = plan.goal_scene
    assert gg.status["cabinet"] == "opened"
    # the swing is an ordering (the box placed after the open), where the door ends an obstacle
    if sweep_penetrations(configured(gg, {"cabinet": "closed"}), "cabinet", "open"):
        assert _steps(plan).index("open cabinet") < _steps(plan).index("place box")


def test_a_lid_leaning_back_onto_a_vase_moves_the_vase_first():
    from cgplus.examples.articulated import lid_chest_scene

    goal = Goal((Relation("mug", "in", "chest"), Relation("brick", "in", "chest")), {"chest": "closed"})
    g = load_scene(lid_chest_scene())
    assert [o for o, f, _ in sweep_penetrations(g, "chest", "open")] == ["vase"]
    s = _steps(_solve(g, goal))
    assert s.index("pick vase") < s.index("open chest") < s.index("close chest")
    assert s[-2:] == ["pick vase", "place vase"]
    assert "pick vase" not in _steps(_solve(load_scene(lid_chest_scene(opened=-1.75)), goal))


def test_two_stacked_drawers_and_a_die_in_the_lower_ones_way():
    from cgplus.examples.articulated import dresser_scene

    g = load_scene(dresser_scene())
    assert g.q["drawer2"] == pytest.approx(0.28) and g.parent["cup"] == "drawer1"
    goal = Goal(
        (Relation("cup", "in", "drawer2"), Relation("dice", "in", "drawer1")),
        {"drawer1": "closed", "drawer2": "closed"},
    )
    s = _steps(_solve(g, goal))
    assert s.index("pick dice") < s.index("open drawer1")
    assert s[-2:] == ["close drawer1", "close drawer2"] or s[-2:] == ["close drawer2", "close drawer1"]


def test_what_a_sweep_passes_through_is_remembered_per_configuration_and_never_stale():
    """The repair loop asks again and again about the same scenes; a moved object is a new question."""
    from cgplus.geometry import transforms as tf
    from cgplus.task.sweeps import _in_sweep

    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    assert _in_sweep(g, "cabinet") == {"box"}
    assert _in_sweep(g, "cabinet") == {"box"}  # remembered
    aside = tf.translation([-0.5, -0.3, 0.45])
    h = g.copy()
    h.move_subtree("box", "table", "0:+z", aside)
    assert _in_sweep(h, "cabinet") == set()
    assert _in_sweep(g, "cabinet") == {"box"}  # the copy's move is not the original's
    g.move_subtree("box", "table", "0:+z", aside)  # in place: the same graph object, a new configuration
    assert _in_sweep(g, "cabinet") == set()
