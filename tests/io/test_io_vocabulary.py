"""The typed vocabulary at the file boundary: enums inside, the same strings in the files."""

from __future__ import annotations

import copy
import json

import pytest
from io_docs import SCENE

from cgplus.errors import Status
from cgplus.graph import ContainerStatus
from cgplus.io import load_goal, load_plan, load_scene, plan_to_doc, save_plan
from cgplus.io.goal import goal_to_doc
from cgplus.problem import ActionType, Plan, RelationKind


@pytest.fixture
def scene():
    return load_scene(copy.deepcopy(SCENE))


def test_loaded_documents_carry_enum_members(scene, goal_doc, plan_doc):
    assert all(isinstance(s, ContainerStatus) for s in scene.status.values()) and scene.status
    goal = load_goal(goal_doc, scene)
    assert {type(r.kind) for r in goal.relations} == {RelationKind}
    assert all(isinstance(s, ContainerStatus) for s in goal.status.values())
    plan = load_plan(plan_doc, scene)
    assert plan.actions and all(isinstance(a.type, ActionType) for a in plan.actions)


def test_above_is_read_as_in_and_written_as_in(scene):
    doc = {"format": "cgplus-goal/1", "relations": [{"object": "cup", "above": "cabinet"}]}
    goal = load_goal(doc, scene)
    assert goal.relations[0].kind is RelationKind.IN
    assert goal_to_doc(goal)["relations"] == [{"object": "cup", "in": "cabinet"}]


def test_written_documents_hold_plain_strings(scene, goal_doc, plan_doc):
    goal = load_goal(goal_doc, scene)
    plan = load_plan(plan_doc, scene)
    text = json.dumps({"goal": goal_to_doc(goal), "plan": plan_to_doc(plan)})
    back = json.loads(text)
    assert back["plan"]["actions"] == json.loads(json.dumps(plan_doc["actions"]))[: len(back["plan"]["actions"])]
    assert back["goal"]["status"] == goal_doc["status"]


@pytest.mark.parametrize(
    "status, written",
    [
        (Status.SOLVED, "solved"),
        (Status.INFEASIBLE, "infeasible"),
        (Status.TIMEOUT, "timeout"),
        (Status.GAVE_UP, "timeout"),  # no answer and no proof: formats.md has no other word for it
        (Status.ERROR, "timeout"),  # an internal error is never reported as infeasible
    ],
)
def test_every_status_is_written_with_a_format_word(tmp_path, scene, status, written):
    plan = Plan(status, reason=None if status is Status.SOLVED else f"because of {status}")
    out = tmp_path / "plan.json"
    save_plan(plan, out)
    doc = json.loads(out.read_text())
    assert doc["status"] == written and doc["reason"] == plan.reason
    assert doc["outcome"] == status.value  # the optional field keeps the planner's own word (issue 20)
    assert load_plan(out, scene).status is status
    del doc["outcome"]  # a plan file without it (another writer's) reads as its status says
    assert load_plan(doc, scene).status is Status(written)


def test_an_outcome_that_contradicts_the_status_is_bad_input(scene):
    from cgplus.errors import InputError

    doc = {"format": "cgplus-plan/1", "status": "infeasible", "outcome": "gave-up", "reason": "x"}
    with pytest.raises(InputError, match=r"\$\.outcome"):
        load_plan(doc, scene)


def test_status_file_words_are_the_schema_enum():
    assert {s.file_status for s in Status} == {"solved", "infeasible", "timeout"}
