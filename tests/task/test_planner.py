"""Task planning (paper IV): every plan is replayed by ``cgplus check`` (rules R1-R7)."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
import task_scenes as S

from cgplus.errors import Status
from cgplus.geometry import transforms as tf
from cgplus.rules import check_plan, check_scene, penetrations
from cgplus.task import plan_task, temporal_constraints
from cgplus.task.edits import edit_operations, final_status, goal_moves


def _plan(scene, seed=0, **kw):
    g0, gg, goal = scene()
    assert check_scene(g0) == [] and check_scene(gg) == []
    plan = plan_task(g0, gg, goal, seed=seed, **kw)
    assert plan.status is Status.SOLVED, plan.reason
    assert [str(v) for v in check_plan(g0, plan, goal)] == []
    return g0, gg, plan


def _steps(plan) -> list[str]:
    return [str(a) for a in plan.actions]


def test_two_boxes_stack():
    _, _, plan = _plan(S.two_boxes)
    assert _steps(plan) == ["pick b from table", "place b on a:top"]
    assert plan.stats["actions"] == 2 and plan.timings["planning"] >= 0


def test_closed_cabinet_is_opened_then_closed():
    _, _, plan = _plan(S.cabinet)
    assert _steps(plan) == ["open cabinet", "pick box from table", "place box on cabinet:inside", "close cabinet"]


def test_nested_containers_open_outer_to_inner_close_inner_to_outer():
    _, _, plan = _plan(S.nested)
    assert _steps(plan) == [
        "open wardrobe",
        "open cabinet",
        "open drawer",
        "pick box from table",
        "place box on drawer:inside",
        "close drawer",
        "close cabinet",
        "close wardrobe",
    ]


def test_nested_goal_all_opened_has_no_close():
    g0, gg, goal = S.nested(None)
    goal = goal.__class__(goal.relations, {"wardrobe": "opened", "cabinet": "opened", "drawer": "opened"})
    plan = plan_task(g0, gg, goal)
    assert check_plan(g0, plan, goal) == []
    assert _steps(plan) == [
        "open wardrobe",
        "open cabinet",
        "open drawer",
        "pick box from table",
        "place box on drawer:inside",
    ]


def test_open_drawer_in_closed_cabinet_gives_up_on_this_configuration():
    # R3: closing the cabinet needs every container inside it closed; the task planner proves nothing about
    # the goal from one configuration (goal synthesis's proof is in tests/goal/test_sound_proofs.py)
    g0, gg, goal = S.nested("opened")
    plan = plan_task(g0, gg, goal)
    assert plan.status is Status.GAVE_UP
    assert "drawer inside cabinet must be closed first" in plan.reason


def test_unneeded_container_is_never_opened():
    g0, gg, goal = S.nested()
    gg = g0.copy()
    S.move(gg, "box", "table", "top", -0.3, 0.2)
    plan = plan_task(g0, gg, goal.__class__())
    assert plan.solved and [a.type for a in plan.actions] == ["pick", "place"]


def test_stack_rebuilt_in_the_other_order():
    _, _, plan = _plan(S.stack_swap)
    assert _steps(plan) == ["pick A from B", "place A on table:top", "pick B from table", "place B on A:top"]


def test_occupied_goal_orders_the_blocker_first():
    g0, gg, plan = _plan(S.occupied_goal)
    # a's goal pose overlaps b's initial one
    probe = g0.copy()
    probe.move_subtree("a", "table", "top", gg.pose["a"])
    assert penetrations(probe, ["a"], ["b"])
    assert _steps(plan) == ["pick b from table", "place b on table:top", "pick a from table", "place a on table:top"]
    assert plan.stats["repairs"] >= 1


def test_reoriented_parent_sends_the_child_to_the_swap_surface():
    g0, gg, plan = _plan(S.reorient)
    assert _steps(plan) == [
        "pick C from P",
        "place C on table:top",
        "pick P from table",
        "place P on table:top",
        "pick C from table",
        "place C on P:0:+x",
    ]


def test_mutually_blocking_goals_use_the_swap_surface():
    g0, gg, plan = _plan(S.shelf_swap)
    for obj, other in (("A", "B"), ("B", "A")):  # neither goal is free while the other object is home
        probe = g0.copy()
        probe.move_subtree(obj, "shelf", "top", gg.pose[obj])
        assert penetrations(probe, [obj], [other])
    assert len(plan.actions) == 6
    assert any(a.type == "place" and a.target == "table" for a in plan.actions)


@pytest.mark.parametrize("scene", [S.shelf_swap, S.reorient, S.nested])
def test_same_seed_same_plan(scene):
    _, _, p1 = _plan(scene, seed=7)
    _, _, p2 = _plan(scene, seed=7)
    assert _steps(p1) == _steps(p2)
    for a, b in zip(p1.actions, p2.actions):
        assert (a.pose is None) == (b.pose is None)
        if a.pose is not None:
            np.testing.assert_array_equal(a.pose, b.pose)


@pytest.mark.parametrize("scene", [S.nested, S.stack_swap, S.reorient])
def test_plan_respects_the_partial_order(scene):
    g0, gg, goal = scene()
    status = final_status(g0, gg, goal.status)
    po = temporal_constraints(g0, gg, goal_moves(edit_operations(g0, gg, status)), status)
    plan = plan_task(g0, gg, goal)
    # position of each step in the plan: moves by their pick, opens/closes by their action
    pos, _k = {}, 0
    for i, a in enumerate(plan.actions):
        if a.type in ("open", "close"):
            pos[(a.type, a.object)] = i
        elif a.type == "pick":
            m = [m for m in po.moves if m.object == a.object][
                sum(1 for x in plan.actions[:i] if x.type == "pick" and x.object == a.object)
            ]
            pos[("move", m.id)] = i
    assert set(pos) == set(po.graph)
    for u, v in po.graph.edges:
        assert pos[u] < pos[v], (u, v)


def test_timeout():
    g0, gg, goal = S.shelf_swap()
    plan = plan_task(g0, gg, goal, time_limit=0.0)
    assert plan.status is Status.TIMEOUT and not plan.actions and "time limit" in plan.reason


def test_goal_on_a_static_obstacle_gives_up_and_names_the_action():
    g0, gg, goal = S.occupied_goal()
    gg = g0.copy()
    S.move(gg, "a", "table", "top", 0.05, 0.0)  # onto b, which does not move
    plan = plan_task(g0, gg, goal)
    assert plan.status is Status.GAVE_UP and not plan.actions  # a broken configuration proves nothing
    assert "place a on table:top" in plan.reason and "b" in plan.reason


def test_subtree_with_unchanged_relation_moves_in_one_pick():
    _, _, plan = _plan(S.carried_subtree)
    assert _steps(plan) == ["pick B from table", "place B on table:top"]


def test_child_rides_with_a_slid_parent_then_moves_on_it():
    _, _, plan = _plan(S.ride_along)
    assert _steps(plan) == ["pick P from table", "place P on table:top", "pick C from P", "place C on P:top"]


def test_ride_along_blocked_falls_back_to_the_swap_surface():
    g0, gg, plan = _plan(S.ride_blocked)
    # carried at its old spot on P, C would hit the bridge at P's goal
    probe = g0.copy()
    probe.move_subtree("P", "table", "top", gg.pose["P"])
    assert penetrations(probe, ["C"], ["bridge"])
    assert _steps(plan) == [
        "pick C from P",
        "place C on table:top",
        "pick P from table",
        "place P on table:top",
        "pick C from table",
        "place C on P:top",
    ]


def test_wardrobe_drawer():
    g0, gg, plan = _plan(S.wardrobe_drawer)
    for obj, others in (("purple_box", ["brown_box", "cylinder"]), ("brown_box", ["cylinder"])):
        probe = g0.copy()
        probe.move_subtree(obj, "drawer", "inside", gg.pose[obj])
        assert {b for _, b, _ in penetrations(probe, [obj], others)} | {
            a for a, _, _ in penetrations(probe, [obj], others)
        } >= {obj, *others}
    steps = _steps(plan)
    assert steps[:3] == ["open wardrobe", "open cabinet", "open drawer"]
    assert steps[-3:] == ["close drawer", "close cabinet", "close wardrobe"]
    assert steps[3:11] == [
        "pick cylinder from drawer",
        "place cylinder on table:top",
        "pick brown_box from drawer",
        "place brown_box on drawer:inside",
        "pick purple_box from table",
        "place purple_box on drawer:inside",
        "pick cylinder from table",
        "place cylinder on purple_box:0:+x",
    ]


@pytest.mark.parametrize("seed", range(30))
def test_random_rearrangements_are_solved_and_valid(seed):
    g0, gg, goal = next(sc for k in range(50) if (sc := S.random_rearrangement(100 * seed + k, n=6)))
    plan = plan_task(g0, gg, goal, seed=seed)
    assert plan.status is Status.SOLVED, plan.reason
    assert [str(v) for v in check_plan(g0, plan, goal)] == []
    moves = sum(a.type == "pick" for a in plan.actions)
    assert moves >= plan.stats["edit_cost"] / 2  # every edited relation is moved at least once
    # the cabinet is opened only when something goes in or out of it
    touches = any(a.type == "place" and a.target == "cab" for a in plan.actions)
    assert any(a.type == "open" for a in plan.actions) == touches


def test_action_order_expands_moves_into_pick_then_place():
    g0, gg, goal = S.wardrobe_drawer()
    status = final_status(g0, gg, goal.status)
    po = temporal_constraints(g0, gg, goal_moves(edit_operations(g0, gg, status)), status)
    A = po.action_order().to_networkx()
    assert nx.is_directed_acyclic_graph(A)
    for m in po.moves:
        assert A.has_edge(("pick", m.id), ("place", m.id))
    assert nx.has_path(A, ("open", "wardrobe"), ("open", "drawer"))
    assert nx.has_path(A, ("close", "drawer"), ("close", "wardrobe"))


def test_goal_configuration_must_satisfy_the_rough_goal():
    g0, gg, goal = S.two_boxes()
    plan = plan_task(g0, g0.copy(), goal)  # goal synthesis never hands such a configuration over: a bug
    assert plan.status is Status.ERROR and "b on a" in plan.reason


def test_goal_with_a_moved_fixture_is_bad_input():
    g0, _, goal = S.cabinet()
    gg = g0.copy()
    gg.move_subtree("cabinet", "scene", "ground", tf.translation([1.5, 0.0, 0.0]))
    with pytest.raises(ValueError, match="fixture cabinet"):
        plan_task(g0, gg, goal)
