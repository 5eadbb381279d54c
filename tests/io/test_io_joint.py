"""The ``joint`` field of motion.md: read, written back closed, and every bad input as one line with its path."""

from __future__ import annotations

import copy
import json

import pytest

from cgplus.errors import InputError
from cgplus.examples.articulated import door_scene, drawer_scene
from cgplus.io import load_scene, save_scene


def _door(mutate):
    doc = door_scene()
    mutate(doc["objects"][1])
    return doc


def _drawer(mutate):
    doc = drawer_scene()
    mutate(doc["objects"][2])
    return doc


def _set(key, value):
    def m(o):
        o["joint"][key] = value

    return m


def _del_status(o):
    del o["status"]


def _no_contain(o):
    o["surfaces"] = "auto"
    del o["status"]


def _auto_drawer(o):
    o["surfaces"] = "auto"


BAD = [
    (_door(_del_status), "$.objects[1].joint", "needs a status"),
    (_door(_set("part", [6])), "$.objects[1].joint.part[0]", "out of range"),
    (_door(_set("part", [0, -1])), "$.objects[1].joint.part[1]", "out of range"),
    (_door(_set("part", [])), "$.objects[1].joint.part", "at least 1"),
    (_door(_set("part", "some")), "$.objects[1].joint.part", "all"),
    (_door(_set("axis", [0, 0, 0])), "$.objects[1].joint.axis", "non-zero"),
    (_door(_set("axis", [0, 1])), "$.objects[1].joint.axis", "3 numbers"),
    (_door(_set("opened", 0)), "$.objects[1].joint.opened", "non-zero"),
    (_door(_set("opened", 3.3)), "$.objects[1].joint.opened", "at most pi"),
    (_door(_set("opened", -3.3)), "$.objects[1].joint.opened", "at most pi"),
    (_door(_set("type", "ball")), "$.objects[1].joint.type", "revolute"),
    (_door(_set("handle", [0, 0, 0])), "$.objects[1].joint.handle", "object"),
    (_door(_set("hinge", 1)), "$.objects[1].joint.hinge", "unknown field"),
    (_drawer(_auto_drawer), "$.objects[2].joint.part", "contain surface"),
]


@pytest.mark.parametrize("doc, path, words", BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_joint_is_one_line_naming_the_path(tmp_path, doc, path, words):
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(doc))
    with pytest.raises(InputError) as e:
        load_scene(f)
    assert e.value.path == path
    assert words in e.value.message
    assert "\n" not in str(e.value)


def test_prismatic_may_slide_further_than_pi():
    doc = _drawer(_set("opened", 4.0))
    doc["objects"][2]["joint"]["opened"] = 4.0
    assert load_scene(doc).nodes["drawer"].joint.opened == 4.0


def test_round_trip_keeps_the_joint_and_closed_poses(tmp_path):
    for doc in (door_scene(status="opened"), drawer_scene(status="opened")):
        g = load_scene(copy.deepcopy(doc))
        f = tmp_path / "s.json"
        save_scene(g, f)
        back = json.loads(f.read_text())
        given = {o["id"]: o for o in doc["objects"]}
        for o in back["objects"]:
            if "joint" in given[o["id"]]:
                j = dict(given[o["id"]]["joint"])
                assert o["joint"]["type"] == j["type"] and o["joint"]["opened"] == j["opened"]
                assert o["status"] == "opened"
            assert o["pose"]["xyz"] == pytest.approx(given[o["id"]]["pose"]["xyz"])
        again = load_scene(f)
        for o in g.nodes:
            assert again.pose[o] == pytest.approx(g.pose[o])
