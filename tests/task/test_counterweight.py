"""A pick that would take away a counterweight (R4 after the pick): the tipping subtree moves first."""

from __future__ import annotations

import pytest
import task_scenes as S

import cgplus
from cgplus.errors import Status
from cgplus.examples.rearrange import shuffle_problem
from cgplus.io import load_goal, load_scene
from cgplus.rules import check_plan, check_scene, stability_violation
from cgplus.task import plan_task, temporal_constraints
from cgplus.task.edits import edit_operations, final_status, goal_moves, insert_carry


def _solved(g0, gg, goal, **kw):
    assert check_scene(g0) == [] and check_scene(gg) == []
    plan = plan_task(g0, gg, goal, **kw)
    assert plan.status is Status.SOLVED, plan.reason
    assert [str(v) for v in check_plan(g0, plan, goal)] == []
    return plan


def test_picking_the_counterweight_first_tips_its_support():
    g0, gg, _ = S.counterweight()
    probe = g0.copy()
    probe.move_subtree("C", "table", "top", gg.pose["C"])
    assert "outside its support on pedestal:top" in stability_violation(probe, "B")


def test_support_that_moves_anyway_carries_the_counterweight_to_its_goal():
    plan = _solved(*S.counterweight("table"))
    # no extra move: B takes C along to its goal, where C leaves it
    assert [str(a) for a in plan.actions] == [
        "pick B from pedestal",
        "place B on table:top",
        "pick C from B",
        "place C on table:top",
    ]


def test_support_goes_to_the_swap_surface_with_its_counterweight():
    g0, gg, goal = S.counterweight("pedestal")
    plan = _solved(g0, gg, goal)
    # with C riding to B's goal B would tip there, so both go to the swap surface first
    assert [str(a) for a in plan.actions] == [
        "pick B from pedestal",
        "place B on table:top",
        "pick C from B",
        "place C on table:top",
        "pick B from table",
        "place B on pedestal:top",
    ]
    # on the swap surface B's base is wholly on the table
    aside = plan.actions[1].pose
    g = g0.copy()
    g.move_subtree("B", "table", "top", aside)
    lo, hi = g.world_aabb("B")
    assert abs(lo[0]) <= 0.6 and abs(hi[0]) <= 0.6 and abs(lo[1]) <= 0.4 and abs(hi[1]) <= 0.4


def test_without_a_swap_surface_the_reason_says_so():
    # no temporary space is no proof (another goal configuration may do): the planner gives up
    plan = plan_task(*S.counterweight("pedestal", swap=()))
    assert plan.status is Status.GAVE_UP and not plan.actions
    assert "gave up" in plan.reason and "no swap surface to put B down on" in plan.reason


def test_carrying_aside_defers_the_children_to_the_next_move():
    g0, gg, goal = S.counterweight("pedestal")
    status = final_status(g0, gg, goal.status)
    moves = goal_moves(edit_operations(g0, gg, status))
    (mc,) = [m for m in moves if m.object == "C"]
    (mb,) = [m for m in moves if m.object == "B"]
    moves, extra, aside = insert_carry(moves, [], "B", mc.id, gg)
    po = temporal_constraints(g0, gg, moves, status, extra)
    assert [(m.object, m.kind, m.carry) for m in po.moves_of("B")] == [("B", "aside", True), ("B", "goal", False)]
    G = po.graph
    assert G.has_edge(("move", aside), ("move", mc.id))  # C leaves B on the swap surface ...
    assert G.has_edge(("move", mc.id), ("move", mb.id))  # ... before B goes back
    assert not G.has_edge(("move", mc.id), ("move", aside))


def test_no_repair_when_no_pick_tips():
    # the stack rebuilt in the other order needs no carrying move
    plan = _solved(*S.stack_swap())
    assert plan.stats["repairs"] == 0 and len(plan.actions) == 4


_SHUFFLES = [(8, 78), (8, 102), (12, 118), (12, 190), (12, 286)]


@pytest.mark.parametrize(
    "size,seed", [pytest.param(n, s, marks=pytest.mark.slow) if n > 8 else (n, s) for n, s in _SHUFFLES]
)
def test_shuffles_with_counterweights_are_solved(size, seed):
    # randomized-suite failures: each needs a counterweighted support moved with its subtree
    scene_doc, goal_doc = shuffle_problem(size, seed)
    scene = load_scene(scene_doc)
    goal = load_goal(goal_doc, scene)
    plan = cgplus.plan(scene, goal, seed=seed, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    assert check_plan(scene, plan, goal) == []
