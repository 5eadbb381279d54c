"""Valid goals and plans: what the loaders build, and the save/load round trip."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from io_docs import SCENE

from cgplus.errors import InputError, Status
from cgplus.geometry import transforms as tf
from cgplus.io import load_goal, load_plan, load_scene, plan_to_doc, save_goal, save_plan
from cgplus.io.goal import goal_to_doc
from cgplus.problem import Action, Goal, Plan, Relation


@pytest.fixture
def scene():
    return load_scene(copy.deepcopy(SCENE))


def test_goal(goal_doc, scene):
    goal = load_goal(goal_doc, scene)
    assert goal.relations == (
        Relation("cup", "in", "cabinet"),
        Relation("block", "on", "table"),
        Relation("ball", "in", "scene"),
    )
    assert goal.status == {"cabinet": "closed"}
    assert goal.unmet(scene) == ["cup in cabinet", "block on table"]


def test_goal_on_scene_is_on_the_ground(goal_doc, scene):
    goal_doc["relations"] = [{"object": "cup", "on": "scene"}]
    assert load_goal(goal_doc, scene).relations == (Relation("cup", "on", "scene"),)


def test_empty_goal(scene):
    goal = load_goal({"format": "cgplus-goal/1"}, scene)
    assert goal.relations == () and goal.status == {}


def test_goal_round_trip(goal_doc, scene, tmp_path):
    goal = load_goal(goal_doc, scene)
    save_goal(goal, tmp_path / "goal.json")
    assert load_goal(tmp_path / "goal.json", scene) == goal
    doc = json.loads((tmp_path / "goal.json").read_text())
    assert doc["relations"][2] == {"object": "ball", "in": "scene"}  # above is written as in
    assert goal_to_doc(goal) == doc


def test_goal_yaml(tmp_path, scene):
    f = tmp_path / "goal.yaml"
    f.write_text("format: cgplus-goal/1\nrelations:\n  - {object: cup, 'on': table}\nstatus: {cabinet: opened}\n")
    assert load_goal(f, scene) == Goal((Relation("cup", "on", "table"),), {"cabinet": "opened"})


def test_plan(plan_doc, scene):
    plan = load_plan(plan_doc, scene)
    assert plan.status is Status.SOLVED and plan.solved
    assert [str(a) for a in plan.actions] == [
        "open cabinet",
        "pick cup from table",
        "place cup on cabinet:inside",
        "close cabinet",
    ]
    np.testing.assert_allclose(plan.actions[2].pose, tf.translation([0.9, 0.05, 0.07]))
    assert plan.seed == 3 and plan.reason is None and plan.goal_scene is None
    assert plan.timings == {"structure": 0.5, "poses": 0.25, "planning": 0.125, "total": 0.875}


def test_plan_with_goal_scene(plan_doc, tmp_path):
    goal_scene = copy.deepcopy(SCENE)
    goal_scene["objects"][2].update(parent="cabinet", surface="inside", pose={"xyz": [0.9, 0.05, 0.07]})
    plan_doc["goal_scene"] = goal_scene
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(plan_doc))
    plan = load_plan(f, load_scene(copy.deepcopy(SCENE)))
    assert plan.goal_scene.parent["cup"] == "cabinet"
    assert plan.goal_scene.status == {"cabinet": "closed"}

    save_plan(plan, tmp_path / "again.json")
    again = load_plan(tmp_path / "again.json")
    assert [str(a) for a in again.actions] == [str(a) for a in plan.actions]
    for a, b in zip(again.actions, plan.actions):
        assert (a.pose is None) == (b.pose is None)
        if a.pose is not None:
            np.testing.assert_allclose(a.pose, b.pose, atol=1e-8)
    assert again.goal_scene.parent == plan.goal_scene.parent
    assert again.goal_scene.surface == plan.goal_scene.surface
    for i in plan.goal_scene.nodes:
        np.testing.assert_allclose(again.goal_scene.pose[i], plan.goal_scene.pose[i], atol=1e-8)
    assert (again.status, again.seed, again.timings) == (plan.status, plan.seed, plan.timings)


def test_goal_scene_meshes_are_relative_to_the_plan(tmp_path):
    import trimesh

    (tmp_path / "m").mkdir()
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(tmp_path / "m" / "b.stl")
    doc = {
        "format": "cgplus-plan/1",
        "status": "solved",
        "goal_scene": {
            "format": "cgplus-scene/1",
            "objects": [
                {
                    "id": "b",
                    "parent": "scene",
                    "surface": "ground",
                    "pose": {"xyz": [0, 0, 0.05]},
                    "geometry": [{"type": "mesh", "path": "m/b.stl"}],
                }
            ],
        },
    }
    (tmp_path / "plan.json").write_text(json.dumps(doc))
    plan = load_plan(tmp_path / "plan.json")
    assert plan.goal_scene.nodes["b"].primitives[0].volume == pytest.approx(1e-3)


def test_infeasible_plan_round_trip(tmp_path):
    plan = Plan(
        Status.INFEASIBLE,
        reason="the drawer is too small for the pot",
        seed=7,
        timings={"total": np.float64(1.5)},
        stats={"generations": np.int64(12), "best": np.array([1.0, 2.0])},
    )
    save_plan(plan, tmp_path / "p.json")
    doc = json.loads((tmp_path / "p.json").read_text())
    assert doc["status"] == "infeasible" and doc["actions"] == [] and doc["goal_scene"] is None
    assert doc["stats"] == {"generations": 12, "best": [1.0, 2.0]}
    again = load_plan(tmp_path / "p.json")
    assert again.status is Status.INFEASIBLE and again.reason == plan.reason and again.seed == 7
    assert again.timings == {"total": 1.5}


def test_timeout_plan_without_actions():
    plan = load_plan({"format": "cgplus-plan/1", "status": "timeout", "reason": None})
    assert plan.status is Status.TIMEOUT and plan.actions == []


def test_plan_to_doc_actions():
    T = tf.from_rpy([0.1, 0.2, 0.3], [0, 0, 0.5])
    plan = Plan(
        Status.SOLVED,
        [
            Action("pick", "a", source="t"),
            Action("place", "a", target="t", surface="top", pose=T),
            Action("open", "c"),
            Action("close", "c"),
        ],
    )
    doc = plan_to_doc(plan)
    assert doc["actions"][0] == {"type": "pick", "object": "a", "from": "t"}
    assert set(doc["actions"][1]) == {"type", "object", "on", "surface", "pose"}
    np.testing.assert_allclose(load_plan(doc).actions[1].pose, T, atol=1e-8)
    with pytest.raises(ValueError):
        plan_to_doc(Plan(Status.SOLVED, [Action("push", "a")]))


def test_plan_without_scene_skips_id_checks(plan_doc):
    plan_doc["actions"][0]["object"] = "fridge"
    assert load_plan(plan_doc).actions[0].object == "fridge"
    with pytest.raises(InputError):
        load_plan(plan_doc, load_scene(copy.deepcopy(SCENE)))


def test_goal_yaml_on_key_is_not_a_boolean(tmp_path, scene):
    f = tmp_path / "goal.yaml"
    f.write_text("format: cgplus-goal/1\nrelations:\n  - {object: cup, on: table}\n  - object: ball\n    on: cabinet\n")
    goal = load_goal(f, scene)
    assert goal.relations == (Relation("cup", "on", "table"), Relation("ball", "on", "cabinet"))


def test_a_goal_made_in_python_is_checked_against_the_scene_like_a_goal_file():
    import cgplus
    from cgplus.errors import InputError
    from cgplus.problem import Goal, Relation, RelationKind

    scene, _ = cgplus.load_example("motivation")
    bad = {
        "$.relations[0].object": Goal((Relation("ghost", RelationKind.ON, "table"),)),
        "$.relations[0].in": Goal((Relation("box", RelationKind.IN, "ghost"),)),
        "$.status.ghost": Goal((), {"ghost": "closed"}),
        "$.status.box": Goal((), {"box": "closed"}),
    }
    for path, goal in bad.items():
        with pytest.raises(InputError) as err:
            cgplus.plan(scene, goal, time_limit=5)
        assert err.value.path == path, (path, str(err.value))


def test_the_scene_as_a_networkx_graph():
    import networkx as nx

    import cgplus

    scene, _ = cgplus.load_example("wardrobe")
    G = scene.to_networkx()
    assert nx.is_arborescence(G) and set(G) == {"scene", *scene.nodes}
    for o in scene.nodes:
        assert (
            list(G.predecessors(o)) == [scene.parent[o]] and G.edges[scene.parent[o], o]["surface"] == scene.surface[o]
        )
    assert G.nodes["drawer"]["status"] == str(scene.status["drawer"]) and G.nodes["table"]["movable"] is False
