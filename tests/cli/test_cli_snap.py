"""``cgplus infer/check/plan --snap TOL`` on perception-grade scenes."""

from __future__ import annotations

import pytest
from cli_support import assert_bad_input, read_json, run, write_json

from cgplus.examples import get_example
from cgplus.io import load_scene, scene_to_doc

FLOAT = {
    "format": "cgplus-scene/1",
    "objects": [
        {
            "id": "table",
            "movable": False,
            "pose": {"xyz": [0, 0, 0.375]},
            "geometry": [{"type": "box", "size": [1.2, 0.8, 0.75]}],
            "surfaces": [
                {
                    "name": "top",
                    "type": "support",
                    "z": 0.375,
                    "polygon": [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]],
                }
            ],
        },
        {
            "id": "cup",
            "pose": {"xyz": [0.1, 0, 0.8025]},
            "geometry": [{"type": "cylinder", "radius": 0.04, "height": 0.1}],
        },
        {"id": "box", "pose": {"xyz": [0.3, 0, 0.798]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]},
    ],
}
GOAL = {"format": "cgplus-goal/1", "relations": [{"object": "cup", "on": "box"}]}


@pytest.fixture
def files(tmp_path):
    return write_json(tmp_path / "scene.json", FLOAT), write_json(tmp_path / "goal.json", GOAL)


def test_infer_without_snap_names_the_nearest_surface(capsys, files, tmp_path):
    scene, _ = files
    r = run(capsys, "infer", scene, "-o", tmp_path / "out.json")
    assert r.rc == 1
    assert "cup: rests on nothing within 2.0 mm; nearest surface table:top" in r.out
    assert "2.5 mm above" in r.out and "--snap" in r.out


def test_infer_snap_reports_each_correction_and_writes_a_valid_scene(capsys, files, tmp_path):
    scene, _ = files
    out = tmp_path / "out.json"
    r = run(capsys, "infer", scene, "-o", out, "--snap", "5mm")
    assert r.rc == 0, r.out
    assert "snap: cup: onto table:top (was scene:ground): lowered 2.5 mm" in r.out
    assert "snap: box: onto table:top: raised 2.0 mm" in r.out
    doc = read_json(out)
    assert {o["id"]: o["parent"] for o in doc["objects"]} == {"table": "scene", "cup": "table", "box": "table"}
    assert run(capsys, "check", out).rc == 0


def test_infer_snap_too_small_exits_1_naming_the_gap(capsys, files, tmp_path):
    scene, _ = files
    r = run(capsys, "infer", scene, "-o", tmp_path / "out.json", "--snap", "0.002")
    assert r.rc == 1
    assert "cup: rests on nothing within 2.0 mm; nearest surface table:top, its lowest point 2.5 mm above" in r.out


def test_plan_lists_every_violation_of_a_bad_initial_scene(capsys, files, tmp_path):
    scene, goal = files
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json", "-q")
    line = assert_bad_input(r, scene, "$.objects")
    assert "2 violation(s)" in line and "R4: cup" in line and "R6: box, table" in line
    assert "nearest surface table:top" in line and "--snap" in line


def test_plan_snap_writes_the_snapped_scene_that_the_plan_checks_against(capsys, files, tmp_path):
    scene, goal = files
    plan = tmp_path / "plan.json"
    r = run(capsys, "plan", scene, goal, "-o", plan, "--snap", "0.005")  # not -q: it would print nothing
    assert r.rc == 0, (r.out, r.err)
    snapped = tmp_path / "plan.scene.json"
    assert snapped.is_file() and f"snapped scene written to {snapped}" in r.out
    assert any("lowered 2.5 mm" in line for line in read_json(plan)["stats"]["snap"])
    assert run(capsys, "check", snapped, "--goal", goal, "--plan", plan).rc == 0
    assert run(capsys, "check", scene, "--snap", "5mm", "--goal", goal, "--plan", plan).rc == 0
    assert run(capsys, "check", scene, "--goal", goal, "--plan", plan).rc == 1


def test_plan_snap_on_a_noisy_builtin_scene(capsys, tmp_path):
    scene_doc, goal_doc = get_example("motivation")
    doc = scene_to_doc(load_scene(scene_doc))
    for k, o in enumerate(doc["objects"]):  # heights off by 2 mm, up and down in turn; supports to infer
        del o["parent"], o["surface"]
        o["pose"]["xyz"][2] += 0.002 * (-1) ** k
    noisy = write_json(tmp_path / "noisy.json", doc)
    goal = write_json(tmp_path / "goal.json", goal_doc)
    plan = tmp_path / "plan.json"
    assert run(capsys, "check", noisy).rc == 1
    r = run(capsys, "plan", noisy, goal, "-o", plan, "-q", "--snap", "5mm", "--snapped", tmp_path / "s.json")
    assert r.rc == 0, (r.out, r.err)
    assert run(capsys, "check", tmp_path / "s.json", "--goal", goal, "--plan", plan).rc == 0


@pytest.mark.parametrize("bad", ["0", "-1", "abc", "1m", "nan"])
def test_bad_snap_tolerance_is_a_usage_error(capsys, files, tmp_path, bad):
    scene, _ = files
    r = run(capsys, "infer", scene, "-o", tmp_path / "o.json", "--snap", bad)
    assert r.rc == 2 and len(r.err_lines) == 1 and "--snap" in r.err


def test_check_lists_every_violation_of_a_bad_scene(capsys, files):
    scene, _ = files
    r = run(capsys, "check", scene)
    assert r.rc == 1
    assert "R4: cup:" in r.out and "R6: box, table:" in r.out and "2 violation(s)" in r.out
    assert "hint: cup: rests on nothing within 2.0 mm; nearest surface table:top" in r.out
