"""``cgplus plan`` then ``cgplus check``: solved plans pass, each broken rule R1-R7 is caught."""

from __future__ import annotations

import json
import time

import pytest
from cli_support import PLANNED, assert_bad_input, deep, obj, read_json, run, run_quiet, write_example, write_json


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> dict[str, tuple]:
    """``cgplus plan`` on each example of PLANNED, once: name -> (scene, goal, plan path, Run)."""
    out = {}
    for name in PLANNED:
        d = tmp_path_factory.mktemp(name)
        scene, goal = write_example(d, name)
        r = run_quiet("plan", scene, goal, "-o", d / "plan.json", "--time-limit", 60)
        out[name] = (scene, goal, d / "plan.json", r)
    return out


@pytest.mark.parametrize("name", PLANNED)
def test_plan_solves_and_check_accepts(capsys, planned, name):
    scene, goal, plan, r = planned[name]
    assert r.rc == 0, (r.out, r.err)
    assert r.err == ""
    doc = read_json(plan)
    assert doc["format"] == "cgplus-plan/1" and doc["status"] == "solved" and doc["reason"] is None
    assert doc["actions"], "a solved plan of an unmet goal has actions"
    assert set(doc["timings"]) >= {"structure", "poses", "planning", "total"}
    assert f"plan written to {plan}" in r.out
    c = run(capsys, "check", scene, "--goal", goal, "--plan", plan)
    assert c.rc == 0, c.out
    assert "valid" in c.out and "invalid" not in c.out


@pytest.mark.parametrize("name", PLANNED)
def test_goal_scene_of_plan_is_valid_and_meets_the_goal(capsys, planned, tmp_path, name):
    scene, goal, plan, _ = planned[name]
    goal_scene = write_json(tmp_path / "goal_scene.json", read_json(plan)["goal_scene"])
    assert run(capsys, "check", goal_scene, "--goal", goal).rc == 0
    # ... while the initial scene does not meet it (R7)
    r = run(capsys, "check", scene, "--goal", goal)
    assert r.rc == 1 and ": R7:" in r.out


def _swap_first_pick_and_place(actions, scene):
    i = next(k for k, a in enumerate(actions) if a["type"] == "pick")
    actions[i], actions[i + 1] = actions[i + 1], actions[i]


def _remove_first_open(actions, scene):
    actions.remove(next(a for a in actions if a["type"] == "open"))


def _remove_last_close(actions, scene):
    actions.remove([a for a in actions if a["type"] == "close"][-1])


def _last_place(actions):
    return [a for a in actions if a["type"] == "place"][-1]


def _shift_last_place(dx):
    def f(actions, scene):
        _last_place(actions)["pose"]["xyz"][0] += dx

    return f


def _tilt_last_place(actions, scene):
    _last_place(actions)["pose"]["quat"] = [0.258819, 0.0, 0.0, 0.965926]  # 30 degrees about x


def _shift_first_place(dx):
    def f(actions, scene):
        next(a for a in actions if a["type"] == "place")["pose"]["xyz"][0] += dx

    return f


def _pick_the_table(actions, scene):
    actions[:0] = [
        {"type": "pick", "object": "table", "from": "scene"},
        {
            "type": "place",
            "object": "table",
            "on": "scene",
            "surface": "ground",
            "pose": {"xyz": [0.0, 0.0, 0.375], "quat": [0, 0, 0, 1]},
        },
    ]


def _wrong_from(actions, scene):
    a = next(a for a in actions if a["type"] == "pick")
    a["from"] = "cabinet" if a["from"] != "cabinet" else "table"


def _drop_last_place(actions, scene):
    actions.remove(_last_place(actions))


def _drop_last_pick_and_place(actions, scene):
    del actions[-2:]


def _place_onto_plate_3(actions, scene):
    # stacking: put plate_2 down on the table where plate_3 stands
    a = next(a for a in actions if a["type"] == "place" and a["object"] == "plate_2")
    a.update(on="table", surface="top")
    a["pose"]["xyz"] = list(obj(scene, "plate_3")["pose"]["xyz"])


def _keep_the_box_in_the_swing(actions, scene):
    # door-blocked: drop the move that takes the box out of the door's swing
    i = next(k for k, a in enumerate(actions) if a["type"] == "pick" and a["object"] == "box")
    del actions[i : i + 2]


def _cylinder_into_the_swing(actions, scene):
    # motivation: before the door opens, stand the cylinder on the table in front of it
    cab = obj(scene, "cabinet")
    hinge = [c + o for c, o in zip(cab["pose"]["xyz"], cab["joint"]["origin"])]
    z = obj(scene, "cylinder")["pose"]["xyz"][2]
    i = next(k for k, a in enumerate(actions) if a["type"] == "open")
    actions[i:i] = [
        {"type": "pick", "object": "cylinder", "from": "table"},
        {
            "type": "place",
            "object": "cylinder",
            "on": "table",
            "surface": "top",
            "pose": {"xyz": [hinge[0] - 0.145, hinge[1] - 0.12, z], "quat": [0, 0, 0, 1]},
        },
    ]


CORRUPTIONS = [
    # (example, corruption, rule it breaks)
    ("motivation", _swap_first_pick_and_place, "R1"),
    ("stacking", _drop_last_place, "R1"),
    ("motivation", _remove_first_open, "R3"),  # places into the closed cabinet
    ("two-boxes-cabinet", _remove_first_open, "R3"),
    ("stacking", _pick_the_table, "R2"),
    ("motivation", _wrong_from, "R2"),
    ("stacking", _shift_last_place(0.2), "R4"),  # plate_4 centred off plate_3
    ("stacking", _tilt_last_place, "R4"),
    ("motivation", _shift_first_place(0.2), "R5"),  # the box half out of the cabinet
    ("two-boxes-cabinet", _shift_first_place(0.2), "R5"),
    ("stacking", _place_onto_plate_3, "R6"),
    ("door-blocked", _keep_the_box_in_the_swing, "R6"),  # the door opened through the box
    ("motivation", _cylinder_into_the_swing, "R6"),
    ("motivation", _remove_last_close, "R7"),
    ("stacking", _drop_last_pick_and_place, "R7"),
]


@pytest.mark.parametrize(
    "name, corrupt, rule",
    CORRUPTIONS,
    ids=[f"{r}-{n}-{getattr(f, '__qualname__', 'f').split('.')[0]}" for n, f, r in CORRUPTIONS],
)
def test_corrupted_plan_breaks_its_rule(capsys, planned, tmp_path, name, corrupt, rule):
    scene, goal, plan, _ = planned[name]
    doc = deep(read_json(plan))
    corrupt(doc["actions"], read_json(scene))
    bad = write_json(tmp_path / "bad.json", doc)
    r = run(capsys, "check", scene, "--goal", goal, "--plan", bad)
    assert r.rc == 1, r.out
    assert f": {rule}:" in r.out, r.out
    assert "invalid" in r.out and r.err == ""
    if corrupt in (_keep_the_box_in_the_swing, _cylinder_into_the_swing):
        assert "open cabinet: its door passes through" in r.out and "of the sweep" in r.out, r.out


def test_check_plan_without_goal_exits_2(capsys, planned):
    scene, _, plan, _ = planned["motivation"]
    r = run(capsys, "check", scene, "--plan", plan)
    assert r.rc == 2 and len(r.err_lines) == 1 and "--goal" in r.err


def test_plan_with_actions_but_not_solved_is_bad_input(capsys, planned, tmp_path):
    scene, goal, plan, _ = planned["motivation"]
    doc = read_json(plan)
    doc["status"] = "infeasible"
    bad = write_json(tmp_path / "bad.json", doc)
    assert_bad_input(run(capsys, "check", scene, "--goal", goal, "--plan", bad), file=bad, path="$.actions")


# -- goals that cannot be reached ---------------------------------------------------


INFEASIBLE_GOALS = [
    ("motivation", [{"object": "box", "on": "cylinder"}, {"object": "cylinder", "on": "box"}], ("box", "cylinder")),
    ("four-objects", [{"object": "box", "on": "cone_1"}], ("box", "cone_1")),
    ("motivation", [{"object": "box", "on": "cylinder"}, {"object": "box", "on": "table"}], ("box", "cylinder")),
]


@pytest.mark.parametrize("name, relations, named", INFEASIBLE_GOALS)
def test_infeasible_goal_exits_1_and_writes_the_reason(capsys, tmp_path, name, relations, named):
    scene, _ = write_example(tmp_path, name)
    goal = write_json(tmp_path / "impossible.json", {"format": "cgplus-goal/1", "relations": relations})
    out = tmp_path / "plan.json"
    t = time.perf_counter()
    r = run(capsys, "plan", scene, goal, "-o", out, "--time-limit", 20)
    assert time.perf_counter() - t < 10
    assert r.rc == 1, (r.out, r.err)
    doc = read_json(out)
    assert doc["status"] == "infeasible" and doc["actions"] == []
    assert all(o in doc["reason"] for o in named), doc["reason"]
    assert "infeasible" in r.out
    # the written plan is itself a valid plan file
    assert run(capsys, "check", scene, "--goal", goal, "--plan", out).rc in (0, 1)


@pytest.mark.parametrize("name, n", [("stacking", 50), ("random", 40)])
def test_time_limit_is_kept_on_a_large_problem(capsys, tmp_path, name, n):
    # stacking n=100 overshoots the limit by 1-3 s: see tests/robustness/test_robust_time_limit.py
    scene, goal = write_example(tmp_path, name, n=n)
    out = tmp_path / "plan.json"
    t = time.perf_counter()
    r = run(capsys, "plan", scene, goal, "-o", out, "--time-limit", 0.5)
    elapsed = time.perf_counter() - t
    assert elapsed < 0.5 + 2.0, elapsed
    doc = read_json(out)
    if r.rc == 0:
        assert doc["status"] == "solved"
    else:
        assert r.rc == 1 and doc["status"] == "timeout" and doc["actions"] == [], (r.rc, doc["status"])
        assert "0.5" in doc["reason"]


@pytest.mark.parametrize("value", ["nan", "-1", "0", "soon"])
def test_bad_time_limit_exits_2(capsys, tmp_path, value):
    scene, goal = write_example(tmp_path, "motivation")
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json", "--time-limit", value)
    assert r.rc == 2 and len(r.err_lines) == 1, r.err
    assert not (tmp_path / "plan.json").exists()


def test_negative_seed_exits_2(capsys, tmp_path):
    scene, goal = write_example(tmp_path, "motivation")
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json", "--seed", "-1")
    assert r.rc == 2 and len(r.err_lines) == 1, r.err


# -- the initial scene itself breaks a rule -------------------------------------------


def _floating(doc):
    box = obj(doc, "box")
    box["pose"]["xyz"][2] += 0.05
    box.update(parent="table", surface="top")


def _interpenetrating(doc):
    obj(doc, "cylinder")["pose"]["xyz"][:2] = obj(doc, "box")["pose"]["xyz"][:2]


@pytest.mark.parametrize("break_scene, rule", [(_floating, "R4"), (_interpenetrating, "R6")])
def test_invalid_initial_scene(capsys, tmp_path, break_scene, rule):
    scene, goal = write_example(tmp_path, "motivation")
    doc = read_json(scene)
    break_scene(doc)
    write_json(scene, doc)
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json")
    line = assert_bad_input(r, file=scene, path=None)
    assert rule in line, line
    assert not (tmp_path / "plan.json").exists()
    c = run(capsys, "check", scene)  # for check it is an answer, not bad input
    assert c.rc == 1 and f"scene: {rule}:" in c.out


# -- outputs -------------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["scene", "goal"])
def test_plan_refuses_to_overwrite_an_input(capsys, tmp_path, which):
    scene, goal = write_example(tmp_path, "motivation")
    target = scene if which == "scene" else goal
    before = target.read_bytes()
    aliased = tmp_path / "." / target.name
    assert_bad_input(run(capsys, "plan", scene, goal, "-o", aliased), file=aliased)
    assert target.read_bytes() == before


def test_show_and_infer_refuse_to_overwrite_an_input(capsys, planned):
    scene, _, plan, _ = planned["motivation"]
    before = scene.read_bytes(), plan.read_bytes()
    assert_bad_input(run(capsys, "infer", scene, "-o", scene), file=scene)
    assert_bad_input(run(capsys, "show", plan, "-o", plan), file=plan)
    assert_bad_input(run(capsys, "show", plan, "--scene", scene, "-o", scene), file=scene)
    assert (scene.read_bytes(), plan.read_bytes()) == before


@pytest.mark.parametrize("where", ["missing-dir", "is-a-dir"])
def test_plan_output_that_cannot_be_written_exits_2_before_planning(capsys, tmp_path, where):
    scene, goal = write_example(tmp_path, "motivation")
    out = tmp_path / "no" / "such" / "plan.json" if where == "missing-dir" else tmp_path
    t = time.perf_counter()
    assert_bad_input(run(capsys, "plan", scene, goal, "-o", out), file=out)
    assert time.perf_counter() - t < 1.0  # refused before the search


def test_plan_output_replaces_an_old_plan_file(capsys, tmp_path):
    scene, goal = write_example(tmp_path, "motivation")
    out = tmp_path / "plan.json"
    out.write_text("old")
    assert run(capsys, "plan", scene, goal, "-o", out).rc == 0
    assert json.loads(out.read_text())["status"] == "solved"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary left


def test_an_internal_error_is_exit_3_and_never_infeasible(capsys, tmp_path, monkeypatch):
    from cgplus import pipeline
    from cgplus.errors import Status
    from cgplus.problem import Plan

    scene, goal = write_example(tmp_path, "motivation")
    monkeypatch.setattr(pipeline, "plan", lambda *a, **k: Plan(Status.ERROR, reason="internal error: lost a box"))
    out = tmp_path / "plan.json"
    r = run(capsys, "plan", scene, goal, "-o", out)
    assert r.rc == 3 and read_json(out)["status"] == "timeout"
    assert r.err_lines == ["cgplus: internal error: lost a box (a bug in cgplus; please report it)"]
    assert "infeasible" not in r.out + r.err


def test_an_unexpected_exception_is_one_line_exit_3(capsys, tmp_path, monkeypatch):
    from cgplus import pipeline

    def boom(*a, **k):
        raise ZeroDivisionError("oops")

    scene, goal = write_example(tmp_path, "motivation")
    monkeypatch.setattr(pipeline, "plan", boom)
    monkeypatch.delenv("CGPLUS_DEBUG", raising=False)
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json")
    assert r.rc == 3 and len(r.err_lines) == 1 and "internal error: ZeroDivisionError: oops" in r.err


def test_gave_up_is_exit_1_with_status_timeout(capsys, tmp_path, monkeypatch):
    from cgplus import pipeline
    from cgplus.errors import Status
    from cgplus.problem import Plan

    scene, goal = write_example(tmp_path, "motivation")
    monkeypatch.setattr(pipeline, "plan", lambda *a, **k: Plan(Status.GAVE_UP, reason="gave up: budget spent"))
    out = tmp_path / "plan.json"
    r = run(capsys, "plan", scene, goal, "-o", out)
    assert r.rc == 1 and read_json(out)["status"] == "timeout" and read_json(out)["reason"] == "gave up: budget spent"
    assert read_json(out)["outcome"] == "gave-up"  # formats.md's word in status, the planner's in outcome
    assert "gave-up: gave up: budget spent" in r.out
