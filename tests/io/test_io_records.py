"""The msgspec records of the formats: what a document built in Python may hold, messages of the hard cases."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from io_docs import GOAL, PLAN, SCENE

from cgplus.errors import InputError
from cgplus.examples import get_example
from cgplus.io import load_goal, load_scene, schema
from cgplus.io.models import GoalDoc, SceneDoc, validate


def test_numpy_numbers_and_tuples_are_numbers_and_lists():
    doc = copy.deepcopy(SCENE)
    doc["objects"][2]["pose"]["xyz"] = np.array([0.1, 0.0, 0.8])
    doc["objects"][1]["geometry"][0]["size"] = (np.float64(1.2), np.float32(0.8), 0.75)
    g = load_scene(doc)
    assert np.allclose(g.pose["cup"][:3, 3], [0.1, 0.0, 0.8])
    assert validate(SceneDoc, doc).objects[1].geometry[0].size == pytest.approx([1.2, 0.8, 0.75])


def test_a_bad_numpy_value_still_names_its_field():
    doc = copy.deepcopy(SCENE)
    doc["objects"][2]["pose"]["xyz"] = np.array([0.1, np.nan, 0.8])
    with pytest.raises(InputError) as info:
        validate(SceneDoc, doc, "s.json")
    assert info.value.path == "$.objects[2].pose.xyz[1]" and "finite" in info.value.message


@pytest.mark.parametrize(
    "mutate, path, words",
    [
        (lambda d: d.update(status={"a b": "opened"}), "$.status['a b']", ["identifier"]),
        (lambda d: d.update(status={"cabinet": "open"}), "$.status.cabinet", ["'opened' or 'closed'", "'open'"]),
        (lambda d: d["relations"][0].update(on=float("inf")), "$.relations[0].on", ["string"]),
        (lambda d: d["relations"][0].update(object="cup\n"), "$.relations[0].object", ["identifier"]),
        (lambda d: d.update(relations={"object": "cup"}), "$.relations", ["list"]),
        (lambda d: d["relations"][0].update(extra=1), "$.relations[0].extra", ["unknown field"]),
    ],
)
def test_goal_messages(mutate, path, words):
    doc = copy.deepcopy(GOAL)
    mutate(doc)
    with pytest.raises(InputError) as info:
        validate(GoalDoc, doc, "g.json")
    assert info.value.path == path, str(info.value)
    for w in words:
        assert w in info.value.message, str(info.value)


def test_a_valid_document_loads_the_same_as_before_validation():
    goal = load_goal(GOAL, load_scene(SCENE))
    assert [(r.object, r.target) for r in goal.relations] == [
        (r["object"], r.get("on", r.get("in", r.get("above")))) for r in GOAL["relations"]
    ]


@pytest.mark.parametrize("name", ["stacking", "wardrobe", "door-blocked", "tabletop-panda"])
def test_the_json_schemas_accept_the_examples(name):
    jsonschema = pytest.importorskip("jsonschema")
    scene, goal = get_example(name)
    jsonschema.validate(scene, schema.schema("scene"))
    jsonschema.validate(goal, schema.schema("goal"))
    jsonschema.validate(PLAN, schema.schema("plan"))


def test_the_json_schema_refuses_what_the_records_refuse():
    jsonschema = pytest.importorskip("jsonschema")
    bad = copy.deepcopy(SCENE)
    bad["objects"][1]["geometry"][0]["size"] = [1.2, 0.0, 0.75]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema.schema("scene"))
    with pytest.raises(InputError):
        validate(SceneDoc, bad)
