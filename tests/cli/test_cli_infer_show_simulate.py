"""``cgplus infer``, ``show`` and ``simulate`` end to end."""

from __future__ import annotations

import pytest
from cli_support import assert_bad_input, obj, read_json, run, write_example, write_json

from cgplus.examples import get_example

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _tree(doc: dict) -> dict[str, tuple[str, str]]:
    return {o["id"]: (o["parent"], o["surface"]) for o in doc["objects"]}


@pytest.mark.parametrize(
    "name", ["motivation", "wardrobe", "two-boxes-cabinet", "four-objects", "stacking", "door-blocked"]
)
def test_infer_recovers_the_parse_tree(capsys, tmp_path, name):
    scene_doc, _ = get_example(name)
    given = _tree(scene_doc)
    for o in scene_doc["objects"]:
        o.pop("parent", None), o.pop("surface", None)
    src = write_json(tmp_path / "bare.json", scene_doc)
    r = run(capsys, "infer", src, "-o", tmp_path / "inferred.json")
    assert r.rc == 0, r.out
    assert _tree(read_json(tmp_path / "inferred.json")) == given
    for oid, (parent, surface) in given.items():
        assert f"{oid}: on {parent}:{surface}" in r.out


def test_infer_reports_a_floating_object(capsys, tmp_path):
    scene_doc, _ = get_example("motivation")
    for o in scene_doc["objects"]:
        o.pop("parent", None), o.pop("surface", None)
    obj(scene_doc, "cylinder")["pose"]["xyz"][2] += 0.05
    src = write_json(tmp_path / "floating.json", scene_doc)
    r = run(capsys, "infer", src, "-o", tmp_path / "inferred.json")
    assert r.rc == 1, r.out
    assert "resting on nothing: cylinder" in r.out
    assert "box" not in r.out.split("resting on nothing:")[1]


def test_infer_bad_input_exits_2(capsys, tmp_path):
    src = tmp_path / "broken.json"
    src.write_text('{"format": "cgplus-scene/1", "objects": [{"id": "a"}]}')
    assert_bad_input(run(capsys, "infer", src, "-o", tmp_path / "out.json"), file=src, path="$.objects[0].geometry")
    assert not (tmp_path / "out.json").exists()


@pytest.fixture(scope="module")
def motivation_plan(tmp_path_factory):
    from cli_support import run_quiet

    d = tmp_path_factory.mktemp("motivation")
    scene, goal = write_example(d, "motivation")
    assert run_quiet("plan", scene, goal, "-o", d / "plan.json").rc == 0
    return scene, goal, d / "plan.json"


def test_show_scene_writes_a_png(capsys, tmp_path, motivation_plan):
    scene, _, _ = motivation_plan
    r = run(capsys, "show", scene, "-o", tmp_path / "scene.png")
    assert r.rc == 0, r.err
    assert (tmp_path / "scene.png").read_bytes()[:8] == PNG_MAGIC


def test_show_plan_writes_a_png(capsys, tmp_path, motivation_plan):
    scene, _, plan = motivation_plan
    assert run(capsys, "show", plan, "-o", tmp_path / "goal.png").rc == 0
    assert run(capsys, "show", plan, "--scene", scene, "-o", tmp_path / "edits.png").rc == 0
    for f in ("goal.png", "edits.png"):
        assert (tmp_path / f).read_bytes()[:8] == PNG_MAGIC


def test_show_bad_input_exits_2(capsys, tmp_path):
    src = write_json(tmp_path / "goal.json", get_example("motivation")[1])  # a goal is not drawable
    assert_bad_input(run(capsys, "show", src, "-o", tmp_path / "x.png"), file=src, path="$.format")
    assert not (tmp_path / "x.png").exists()


def test_simulate_a_good_plan_exits_0(capsys, motivation_plan):
    scene, _, plan = motivation_plan
    r = run(capsys, "simulate", scene, plan)
    assert r.rc == 0, r.out
    assert "nothing slid, toppled or fell" in r.out


def test_simulate_a_plan_that_topples_exits_1(capsys, tmp_path):
    # stacking: plate_4 put down far off plate_3's centre (broken R4) falls in the simulator
    scene, goal = write_example(tmp_path, "stacking")
    assert run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json").rc == 0
    doc = read_json(tmp_path / "plan.json")
    doc["actions"][-1]["pose"]["xyz"][0] += 0.25
    bad = write_json(tmp_path / "bad.json", doc)
    assert run(capsys, "check", scene, "--goal", goal, "--plan", bad).rc == 1
    r = run(capsys, "simulate", scene, bad)
    assert r.rc == 1, r.out
    assert "plate_4" in r.out


def test_simulate_refuses_gif_over_an_input(capsys, motivation_plan):
    scene, _, plan = motivation_plan
    before = plan.read_bytes()
    assert_bad_input(run(capsys, "simulate", scene, plan, "--gif", plan), file=plan)
    assert plan.read_bytes() == before


@pytest.mark.slow
def test_simulate_a_place_onto_its_own_subtree_terminates(tmp_path, motivation_plan):
    import subprocess

    from cli_support import run_process

    scene, goal, plan = motivation_plan
    doc = read_json(plan)
    # after action 4 the cylinder stands on the box: pick the box, with it, and put it on the cylinder
    doc["actions"][5:5] = [
        {"type": "pick", "object": "box", "from": "cabinet"},
        {
            "type": "place",
            "object": "box",
            "on": "cylinder",
            "surface": "top",
            "pose": {"xyz": [0.3, 0.17, 1.0], "quat": [0, 0, 0, 1]},
        },
    ]
    bad = write_json(tmp_path / "cycle.json", doc)
    assert run_process("check", scene, "--goal", goal, "--plan", bad, timeout=30).rc == 1
    try:
        r = run_process("simulate", scene, bad, timeout=15)
    except subprocess.TimeoutExpired:
        pytest.fail("simulate did not finish in 15 s")
    assert r.rc in (1, 2) and "Traceback" not in r.err


def test_infer_keeps_joints_and_an_opened_drawers_load_in_it(capsys, tmp_path):
    from cgplus.examples.articulated import drawer_scene

    doc = drawer_scene(status="opened")
    joints = {o["id"]: o["joint"] for o in doc["objects"] if "joint" in o}
    for o in doc["objects"]:
        o.pop("parent", None), o.pop("surface", None)
    src = write_json(tmp_path / "bare.json", doc)
    r = run(capsys, "infer", src, "-o", tmp_path / "inferred.json")
    assert r.rc == 0, r.out
    out = read_json(tmp_path / "inferred.json")
    assert _tree(out)["cup"] == ("drawer", "tray") and _tree(out)["drawer"] == ("carcass", "inside")
    assert {o["id"]: o["joint"] for o in out["objects"] if "joint" in o} == joints
    assert {o["id"]: o["pose"]["xyz"] for o in out["objects"]}["cup"] == [0.0, 0.0, 0.48]
