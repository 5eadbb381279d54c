"""The committed JSON Schemas are exactly what the records of cgplus.io.models generate."""

from __future__ import annotations

import json

import pytest
from io_docs import GOAL, PLAN, SCENE

from cgplus.io import schema


def test_committed_schemas_are_current():
    assert schema.stale_schemas() == [], "run: python -m cgplus.io.schema"
    for name in schema.MODELS:
        committed = json.loads((schema.SCHEMA_DIR / f"{name}.schema.json").read_text())
        assert committed == schema.schema(name)


def test_regenerate_and_check(tmp_path, capsys):
    assert schema.main(["--dir", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "goal.schema.json",
        "plan.schema.json",
        "scene.schema.json",
        "trajectory.schema.json",
    ]
    assert schema.main(["--check", "--dir", str(tmp_path)]) == 0
    (tmp_path / "goal.schema.json").write_text("{}")
    assert schema.main(["--check", "--dir", str(tmp_path)]) == 1
    assert "goal.schema.json is stale" in capsys.readouterr().err


@pytest.mark.parametrize("name, doc", [("scene", SCENE), ("goal", GOAL), ("plan", PLAN)])
def test_schema_describes_the_documents(name, doc):
    s = schema.schema(name)
    assert s["title"] == doc["format"]
    assert s["additionalProperties"] is False
    assert set(doc) <= set(s["properties"])
    assert "format" in s["required"]


def test_object_schema_fields():
    defs = schema.schema("scene")["$defs"]
    obj = defs["ObjectDoc"]["properties"]
    assert set(SCENE["objects"][0]) | {"com", "mass", "description"} <= set(obj)
    assert "class" in obj and "cls" not in obj
    assert defs["ObjectDoc"]["required"] == ["id", "geometry"]
    assert defs["Pose"]["not"] == {"required": ["quat", "rpy"]}
    size = defs["BoxDoc"]["properties"]["size"]["items"]
    assert (size["minimum"], size["maximum"]) == (1e-4, 1e3)  # a physical range, > 0
