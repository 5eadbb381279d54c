"""The levels talk: a task failure goes back to goal synthesis; constraints from below are honoured."""

from __future__ import annotations

import numpy as np
import pytest

import cgplus
from cgplus import load_goal, load_scene
from cgplus.constraints import Constraints, ExcludedRegion, ExcludedStructure, MoveFirst
from cgplus.errors import Status
from cgplus.examples import loops
from cgplus.problem import Plan
from cgplus.rules import check_plan, check_scene
from cgplus.rules.physics import sweep_penetrations
from cgplus.task import planner as task_planner
from cgplus.task.sweeps import configured


def _load(docs):
    scene = load_scene(docs[0])
    return scene, load_goal(docs[1], scene)


def _solve(scene, goal, **kw):
    plan = cgplus.plan(scene, goal, time_limit=60, **kw)
    assert plan.status is Status.SOLVED, plan.reason
    assert check_plan(scene, plan, goal) == []
    return plan


def _steps(plan):
    return [f"{a.type} {a.object}" for a in plan.actions]


def _edges(gg):
    return {(o, gg.parent[o], gg.surface[o]) for o, n in gg.nodes.items() if n.movable}


# -- the shapes of the issue, solvable by construction ------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_a_container_that_ends_opened_leaves_the_closed_cabinet(seed):
    scene, goal = _load(loops.nested_lunchbox(seed))
    assert "cab45" in scene.containers_of("lunchbox") and scene.status["cab45"] == "closed"
    plan = _solve(scene, goal, seed=seed)
    assert "cab45" not in plan.goal_scene.containers_of("lunchbox")
    assert plan.goal_scene.parent["plate"] == "lunchbox"


@pytest.mark.parametrize("seed", range(4))
def test_an_object_where_the_door_comes_to_rest_moves_to_a_new_spot(seed):
    scene, goal = _load(loops.blocked_door(seed))
    # the property: the kettle is where the opened door ends, so it cannot stay or come back
    opened = configured(scene, {"cabinet": "opened"})
    assert any(set(v.objects) == {"cabinet", "kettle"} for v in check_scene(opened))
    plan = _solve(scene, goal, seed=seed)
    assert _steps(plan).count("pick kettle") == 1  # one move to a new spot, not aside and back
    assert len(plan.actions) == 5


@pytest.mark.parametrize("seed", range(4))
def test_the_only_free_spot_in_a_swing_is_taken_after_the_close(seed):
    scene, goal = _load(loops.swing_spot(seed))
    # the property: wherever the box stands on the table clear of the cabinet, the door's swing meets it
    g = scene.copy()
    T0 = g.pose["box"].copy()
    free = 0
    for x in np.linspace(0.23, 0.45, 6):
        for y in np.linspace(-0.2, 0.2, 6):
            T = T0.copy()
            T[:3, 3] = [x, y, 0.4 + (T0[2, 3] - 0.4)]
            g.move_subtree("box", "table", "0:+z", T)
            if any("box" in v.objects for v in check_scene(g)):
                continue  # penetrates the cabinet or tips over the edge
            free += 1
            assert "box" in {o for o, _, _ in sweep_penetrations(g, "cabinet", "open")}, (x, y)
    assert free > 0
    plan = _solve(scene, goal, seed=seed)
    steps = _steps(plan)
    last_box = len(steps) - 1 - steps[::-1].index("place box")
    assert steps.index("close cabinet") < last_box


# -- the loop ---------------------------------------------------------------------------


def test_a_task_failure_becomes_a_nogood_and_the_next_structure_is_planned(monkeypatch):
    scene, goal = cgplus.load_example("motivation")
    real = task_planner.plan_task
    calls = []

    def failing_first(g0, gg, goal, **kw):
        calls.append(_edges(gg))
        if calls[-1] == calls[0]:  # the first structure, with its first poses and with its cautious ones
            return Plan(Status.GAVE_UP, reason="no order (forced by the test)")
        return real(g0, gg, goal, **kw)

    import cgplus.task as task_pkg

    monkeypatch.setattr(task_pkg, "plan_task", failing_first)
    constraints = Constraints()
    plan = _solve(scene, goal, constraints=constraints)
    assert calls[-1] != calls[0] and _edges(plan.goal_scene) == calls[-1]
    assert plan.stats["goal_configurations"] == len(calls)
    assert [ex.edges for ex in constraints.structures] == [frozenset(calls[0])]
    assert "forced by the test" in constraints.structures[0].reason


def test_in_a_scene_with_doors_a_failed_structure_is_tried_once_more_clear_of_every_swing(monkeypatch):
    scene, goal = _load(loops.swing_spot(0))
    import cgplus.task as task_pkg

    real = task_pkg.plan_task
    seen = []

    def first_fails(g0, gg, goal, **kw):
        seen.append((_edges(gg), gg.pose["box"][:3, 3].copy()))
        if len(seen) == 1:
            return Plan(Status.GAVE_UP, reason="forced")
        return real(g0, gg, goal, **kw)

    monkeypatch.setattr(task_pkg, "plan_task", first_fails)
    plan = cgplus.plan(scene, goal, time_limit=30)
    assert len(seen) >= 2 and seen[1][0] == seen[0][0]  # the same structure again, with other poses
    if plan.solved:
        assert check_plan(scene, plan, goal) == []


def test_every_configuration_failing_is_a_timeout_never_infeasible(monkeypatch):
    scene, goal = cgplus.load_example("motivation")
    import cgplus.task as task_pkg

    monkeypatch.setattr(task_pkg, "plan_task", lambda *a, **k: Plan(Status.GAVE_UP, reason="forced"))
    plan = cgplus.plan(scene, goal, time_limit=3)
    assert plan.status is Status.TIMEOUT
    assert plan.stats["goal_configurations"] >= 2 and "could not order" in plan.reason


# -- constraints made by hand, as the arm makes them ------------------------------


def test_an_excluded_structure_is_never_proposed_again():
    scene, goal = cgplus.load_example("motivation")
    first = _solve(scene, goal)
    edges = frozenset(_edges(first.goal_scene))
    constraints = Constraints()
    constraints.add(ExcludedStructure(edges, reason="the arm could not do it"))
    second = _solve(scene, goal, constraints=constraints)
    assert not edges <= _edges(second.goal_scene)


def test_an_excluded_region_keeps_goal_poses_out():
    scene, goal = cgplus.load_example("motivation")
    first = _solve(scene, goal)
    c = first.goal_scene.pose["cylinder"][:3, 3]
    constraints = Constraints()
    constraints.add(ExcludedRegion("cylinder", tuple(c), 0.03, reason="unreachable"))
    second = _solve(scene, goal, constraints=constraints)
    assert np.linalg.norm(second.goal_scene.pose["cylinder"][:3, 3] - c) >= 0.03
    for a in second.actions:
        if a.type == "place" and a.object == "cylinder":
            assert np.linalg.norm(a.pose[:3, 3] - c) >= 0.03


def test_move_first_orders_the_blocker_before_the_object():
    scene, goal = cgplus.load_example("motivation")
    constraints = Constraints()
    constraints.add(MoveFirst("box", "cylinder", reason="the box is in the arm's way"))
    plan = _solve(scene, goal, constraints=constraints)
    steps = _steps(plan)
    assert steps.index("pick box") < steps.index("pick cylinder")
    constraints = Constraints()
    constraints.add(MoveFirst("cylinder", "box"))
    plan = _solve(scene, goal, constraints=constraints)
    steps = _steps(plan)
    assert steps.index("pick cylinder") < steps.index("pick box")


def test_move_first_of_a_blocker_that_stays_puts_it_aside_and_back():
    scene, goal = _load(loops.blocked_door(0))
    constraints = Constraints()
    constraints.add(MoveFirst("kettle", "cup"))
    plan = _solve(scene, goal, constraints=constraints)
    steps = _steps(plan)
    assert steps.index("pick kettle") < steps.index("pick cup")


def test_constraints_of_the_wrong_type_are_named():
    scene, goal = cgplus.load_example("motivation")
    with pytest.raises(TypeError, match="constraints"):
        cgplus.plan(scene, goal, constraints=[ExcludedStructure(frozenset())])


# -- proofs -----------------------------------------------------------------------------


def test_a_container_that_must_stay_in_a_closed_cabinet_cannot_end_opened():
    scene_doc, goal_doc = loops.nested_lunchbox(0)
    goal_doc["relations"].append({"object": "lunchbox", "in": "cab45"})
    scene, goal = _load((scene_doc, goal_doc))
    plan = cgplus.plan(scene, goal, time_limit=30)
    assert plan.status is Status.INFEASIBLE
    assert plan.reason.startswith("proof") and "R3" in plan.reason and plan.timings["total"] < 5


def test_an_empty_excluded_structure_rules_out_nothing():
    # an empty edge set would rule out every structure: only a proof may do that
    scene, goal = cgplus.load_example("motivation")
    constraints = Constraints()
    constraints.add(ExcludedStructure(frozenset()))
    _solve(scene, goal, constraints=constraints)


def test_an_object_that_leaves_the_cabinet_for_the_swing_waits_aside_until_the_close():
    scene_doc, _ = loops.swing_spot(0)
    scene = load_scene(scene_doc)
    goal = load_goal({"format": "cgplus-goal/1", "relations": [{"object": "cup", "on": "table"}]}, scene)
    plan = _solve(scene, goal)
    steps = _steps(plan)
    # picked while the door is open, put down in the swing only once it is closed: an aside between
    assert steps.count("pick cup") == 2
    assert steps.index("pick cup") < steps.index("close cabinet") < len(steps) - 1 - steps[::-1].index("place cup")


def test_in_a_large_scene_what_stands_where_the_door_ends_is_free_to_move():
    from cgplus.examples.articulated import cube
    from cgplus.goal.problem import FREE_ALL, free_objects

    scene_doc, goal_doc = loops.blocked_door(0)
    far = {
        "id": "far",
        "movable": False,
        "pose": {"xyz": [3.0, 0, 0.2]},
        "geometry": [{"type": "box", "size": [2.0, 2.0, 0.4]}],
    }
    scene_doc["objects"].append(far)
    side = int(np.ceil(np.sqrt(FREE_ALL + 1)))
    for i in range(side):
        for j in range(side):
            scene_doc["objects"].append(cube(f"c{i}_{j}", (2.1 + 0.1 * i, -0.9 + 0.1 * j, 0.425), s=0.05))
    scene, goal = _load((scene_doc, goal_doc))
    assert "kettle" in free_objects(scene, goal)
    plan = _solve(scene, goal)
    assert _steps(plan).count("pick kettle") == 1


def test_an_unnamed_opened_container_that_must_stay_in_one_that_must_close_is_a_proof():
    scene_doc, _ = loops.nested_lunchbox(1)
    status = {o["id"]: o for o in scene_doc["objects"]}
    status["lunchbox"]["status"] = "opened"  # unnamed in the goal: it keeps this status (formats.md)
    status["cab45"]["status"] = "opened"
    goal_doc = {
        "format": "cgplus-goal/1",
        "relations": [{"object": "lunchbox", "in": "cab45"}],
        "status": {"cab45": "closed"},
    }
    plan = cgplus.plan(*_load((scene_doc, goal_doc)), time_limit=30)
    assert plan.status is Status.INFEASIBLE and "proof (R3" in plan.reason and "lunchbox" in plan.reason


def test_unnamed_objects_that_fill_the_only_table_make_room():
    from cgplus.examples.articulated import cube

    objs = [
        {
            "id": "a",
            "movable": False,
            "pose": {"xyz": [0, 0, 0.2]},
            "geometry": [{"type": "box", "size": [0.3, 0.15, 0.4]}],
        },
        {
            "id": "b",
            "movable": False,
            "pose": {"xyz": [1, 0, 0.2]},
            "geometry": [{"type": "box", "size": [0.5, 0.5, 0.4]}],
        },
        cube("u1", (-0.07, 0, 0.47), s=0.14),
        cube("u2", (0.075, 0, 0.47), s=0.14),
        cube("x", (1, 0, 0.46), s=0.12),
    ]
    scene, goal = _load(
        (
            {"format": "cgplus-scene/1", "objects": objs},
            {"format": "cgplus-goal/1", "relations": [{"object": "x", "on": "a"}]},
        )
    )
    # the property: with u1 and u2 where they are, x has no place on a (0.3 m long, 0.28 m taken)
    plan = _solve(scene, goal)
    assert plan.goal_scene.parent["x"] == "a"
    moved = {a.object for a in plan.actions if a.type == "pick"} - {"x"}
    assert moved & {"u1", "u2"}
