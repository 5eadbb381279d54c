"""Bad input of every kind: exit 2, one line naming the file and the JSON path, never a traceback."""

from __future__ import annotations

import json

import pytest
from cli_support import (
    CONSOLE_SCRIPT,
    assert_bad_input,
    deep,
    obj,
    read_json,
    run,
    run_process,
    run_quiet,
    write_example,
    write_json,
)

from cgplus.examples import get_example


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> dict:
    """Documents of the motivation example and its solved plan."""
    d = tmp_path_factory.mktemp("good")
    scene, goal = write_example(d, "motivation")
    assert run_quiet("plan", scene, goal, "-o", d / "plan.json").rc == 0
    return {"scene": read_json(scene), "goal": read_json(goal), "plan": read_json(d / "plan.json")}


def _set(path_fn, **fields):
    def f(doc):
        path_fn(doc).update(fields)

    return f


def _pop(path_fn, key):
    def f(doc):
        path_fn(doc).pop(key)

    return f


def _box(d):
    return obj(d, "box")


def _cabinet(d):
    return obj(d, "cabinet")


def _cylinder(d):
    return obj(d, "cylinder")


def _parent_cycle(d):
    _box(d).update(parent="cylinder", surface="top")
    _cylinder(d).update(parent="box", surface="top")


def _raw_number(where, token):
    """The document as text with the number at ``where(doc)`` = (container, key) written as ``token``."""

    def f(doc):
        container, key = where(doc)
        container[key] = "@@NUMBER@@"
        return json.dumps(doc).replace('"@@NUMBER@@"', token)

    return f


# kind, case id, mutation (doc -> None, or doc -> raw text), expected JSON path
CASES = [
    ("scene", "invalid-json", lambda d: '{"format": "cgplus-scene/1", ', "$"),
    ("scene", "empty-file", lambda d: "", "$"),
    ("scene", "not-an-object", lambda d: "[1, 2, 3]", "$"),
    ("scene", "not-utf8", lambda d: b"\xff\xfe\x00{".decode("latin-1"), "$"),
    ("scene", "too-deep", lambda d: "[" * 100000 + "]" * 100000, "$"),
    ("scene", "duplicate-key", lambda d: '{"format": "cgplus-scene/1", "format": "cgplus-scene/1"}', "$"),
    ("scene", "wrong-format", _set(lambda d: d, format="cgplus-goal/1"), "$.format"),
    ("scene", "no-format", _pop(lambda d: d, "format"), "$.format"),
    ("scene", "duplicate-id", _set(_cylinder, id="box"), "$.objects[3].id"),
    ("scene", "bad-id", _set(_box, id="my box"), "$.objects[2].id"),
    ("scene", "reserved-id", _set(_box, id="scene"), "$.objects[2].id"),
    ("scene", "unknown-parent", _set(_box, parent="nowhere"), "$.objects[2].parent"),
    ("scene", "parent-cycle", _parent_cycle, "$.objects[2].parent"),
    ("scene", "unknown-surface", _set(_box, surface="shelf"), "$.objects[2].surface"),
    ("scene", "surface-without-parent", _pop(_box, "parent"), "$.objects[2].surface"),
    ("scene", "fixture-on-movable", _set(_cylinder, movable=False, parent="box", surface="top"), "$.objects[3].parent"),
    ("scene", "nan", _raw_number(lambda d: (d["objects"][0]["pose"]["xyz"], 2), "NaN"), "$.objects[0].pose.xyz[2]"),
    (
        "scene",
        "infinity",
        _raw_number(lambda d: (d["objects"][3]["geometry"][0], "radius"), "Infinity"),
        "$.objects[3].geometry[0].radius",
    ),
    (
        "scene",
        "negative-size",
        lambda d: _box(d)["geometry"][0].update(size=[0.22, -0.22, 0.08]),
        "$.objects[2].geometry[0].size[1]",
    ),
    ("scene", "zero-radius", lambda d: _cylinder(d)["geometry"][0].update(radius=0), "$.objects[3].geometry[0].radius"),
    ("scene", "string-size", lambda d: _box(d)["geometry"][0].update(size="big"), "$.objects[2].geometry[0].size"),
    (
        "scene",
        "polygon-2-points",
        lambda d: _box(d)["surfaces"][0].update(polygon=[[0, 0], [1, 1]]),
        "$.objects[2].surfaces[0].polygon",
    ),
    (
        "scene",
        "polygon-crossing",
        lambda d: _box(d)["surfaces"][0].update(polygon=[[0, 0], [1, 1], [1, 0], [0, 1]]),
        "$.objects[2].surfaces[0].polygon",
    ),
    (
        "scene",
        "contain-max-below-min",
        lambda d: _cabinet(d)["surfaces"][0]["box"].update(max=[0.1, 0.1, -0.2]),
        "$.objects[1].surfaces[0].box",
    ),
    ("scene", "rpy-and-quat", lambda d: _box(d)["pose"].update(rpy=[0, 0, 0], quat=[0, 0, 0, 1]), "$.objects[2].pose"),
    ("scene", "zero-quat", lambda d: _box(d)["pose"].update(quat=[0, 0, 0, 0]), "$.objects[2].pose.quat"),
    (
        "scene",
        "missing-mesh",
        _set(_box, geometry=[{"type": "mesh", "path": "no-such.obj"}]),
        "$.objects[2].geometry[0].path",
    ),
    (
        "scene",
        "unknown-primitive",
        _set(_box, geometry=[{"type": "torus", "radius": 1}]),
        "$.objects[2].geometry[0].type",
    ),
    ("scene", "empty-geometry", _set(_box, geometry=[]), "$.objects[2].geometry"),
    ("scene", "bad-status", _set(_cabinet, status="ajar"), "$.objects[1].status"),
    ("scene", "status-without-contain", _set(_box, status="closed"), "$.objects[2].status"),
    ("scene", "unknown-field", _set(_box, colour="red"), "$.objects[2].colour"),
    ("goal", "wrong-format", _set(lambda d: d, format="cgplus-plan/1"), "$.format"),
    ("goal", "unknown-object", lambda d: d["relations"][0].update(object="ghost"), "$.relations[0].object"),
    ("goal", "unknown-target", lambda d: d["relations"][0].update({"in": "ghost"}), "$.relations[0]"),
    ("goal", "two-kinds", lambda d: d["relations"][0].update(on="table"), "$.relations[0]"),
    ("goal", "status-of-a-box", lambda d: d["status"].update(box="closed"), "$.status.box"),
    ("goal", "relations-not-a-list", _set(lambda d: d, relations={"box": "cabinet"}), "$.relations"),
    ("plan", "wrong-format", _set(lambda d: d, format="cgplus-scene/1"), "$.format"),
    ("plan", "unknown-object", lambda d: d["actions"][1].update(object="ghost"), "$.actions[1].object"),
    ("plan", "unknown-surface", lambda d: d["actions"][2].update(surface="shelf"), "$.actions[2].surface"),
    ("plan", "unknown-action", lambda d: d["actions"][0].update(type="fly"), "$.actions[0].type"),
    ("plan", "place-without-pose", lambda d: d["actions"][2].pop("pose"), "$.actions[2].pose"),
    ("plan", "bad-status", _set(lambda d: d, status="done"), "$.status"),
    ("plan", "actions-not-a-list", _set(lambda d: d, actions={}), "$.actions"),
    ("plan", "timeout-with-actions", _set(lambda d: d, status="timeout"), "$.actions"),
    (
        "plan",
        "infinite-number",
        _raw_number(lambda d: (d["actions"][2]["pose"]["xyz"], 2), "1e400"),
        "$.actions[2].pose.xyz[2]",
    ),
    (
        "plan",
        "nan-in-quat",
        _raw_number(lambda d: (d["actions"][2]["pose"]["quat"], 0), "NaN"),
        "$.actions[2].pose.quat",
    ),
]

IDS = [f"{k}-{c}" for k, c, _, _ in CASES]


def _write_case(tmp_path, good, kind, mutate):
    files = {}
    for k in ("scene", "goal", "plan"):
        doc = deep(good[k])
        path = tmp_path / f"{k}.json"
        raw = mutate(doc) if k == kind else None
        if isinstance(raw, str):
            path.write_text(raw, encoding="latin-1" if raw.startswith("\xff") else "utf-8")
        else:
            write_json(path, doc)
        files[k] = path
    return files


def test_good_documents_pass(capsys, tmp_path, good):
    f = _write_case(tmp_path, good, None, None)
    assert run(capsys, "check", f["scene"], "--goal", f["goal"], "--plan", f["plan"]).rc == 0


@pytest.mark.parametrize("kind, case, mutate, path", CASES, ids=IDS)
def test_check_bad_input(capsys, tmp_path, good, kind, case, mutate, path):
    f = _write_case(tmp_path, good, kind, mutate)
    r = run(capsys, "check", f["scene"], "--goal", f["goal"], "--plan", f["plan"])
    assert_bad_input(r, file=f[kind], path=path)
    assert r.out == ""


@pytest.mark.parametrize(
    "kind, case, mutate, path",
    [c for c in CASES if c[0] != "plan"],
    ids=[i for i, c in zip(IDS, CASES) if c[0] != "plan"],
)
def test_plan_bad_input(capsys, tmp_path, good, kind, case, mutate, path):
    f = _write_case(tmp_path, good, kind, mutate)
    out = tmp_path / "out.json"
    assert_bad_input(run(capsys, "plan", f["scene"], f["goal"], "-o", out), file=f[kind], path=path)
    assert not out.exists()


@pytest.mark.parametrize(
    "kind, case, mutate, path",
    [c for c in CASES if c[0] != "goal"],
    ids=[i for i, c in zip(IDS, CASES) if c[0] != "goal"],
)
def test_simulate_bad_input(capsys, tmp_path, good, kind, case, mutate, path):
    f = _write_case(tmp_path, good, kind, mutate)
    assert_bad_input(run(capsys, "simulate", f["scene"], f["plan"]), file=f[kind], path=path)


@pytest.mark.parametrize(
    "kind, case, mutate, path",
    [c for c in CASES if c[0] == "scene"],
    ids=[i for i, c in zip(IDS, CASES) if c[0] == "scene"],
)
def test_show_and_infer_bad_scene(capsys, tmp_path, good, kind, case, mutate, path):
    f = _write_case(tmp_path, good, kind, mutate)
    assert_bad_input(run(capsys, "infer", f["scene"], "-o", tmp_path / "out.json"), file=f["scene"], path=path)
    assert_bad_input(run(capsys, "show", f["scene"], "-o", tmp_path / "out.png"), file=f["scene"], path=path)
    assert not (tmp_path / "out.json").exists() and not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("command", ["check", "infer", "show", "plan", "simulate"])
def test_missing_and_directory_inputs(capsys, tmp_path, command):
    for missing in (tmp_path / "no-such.json", tmp_path):
        argv = {
            "check": ["check", missing],
            "infer": ["infer", missing, "-o", tmp_path / "o.json"],
            "show": ["show", missing, "-o", tmp_path / "o.png"],
            "plan": ["plan", missing, missing, "-o", tmp_path / "o.json"],
            "simulate": ["simulate", missing, missing],
        }[command]
        assert_bad_input(run(capsys, *argv), file=missing, path="$")


def test_yaml_bad_input(capsys, tmp_path):
    f = tmp_path / "scene.yaml"
    f.write_text("format: cgplus-scene/1\nobjects: [\n")
    assert_bad_input(run(capsys, "check", f), file=f, path="$")


def test_unknown_command_and_missing_arguments_exit_2(capsys):
    for argv in (["fly"], ["plan"], ["check"], ["example"], []):
        r = run(capsys, *argv)
        assert r.rc == 2 and "Traceback" not in r.err and r.err.strip(), argv


# -- the real executable: exit statuses and stderr of a process -------------------------------


@pytest.mark.parametrize("case", ["parent-cycle", "nan", "invalid-json"])
def test_subprocess_bad_scene(tmp_path, good, case):
    kind, _, mutate, path = next(c for c in CASES if c[0] == "scene" and c[1] == case)
    f = _write_case(tmp_path, good, kind, mutate)
    r = run_process("plan", f["scene"], f["goal"], "-o", tmp_path / "out.json", timeout=60)
    assert_bad_input(r, file=f["scene"], path=path)
    assert not (tmp_path / "out.json").exists()


def test_subprocess_exit_statuses(tmp_path):
    d = tmp_path / "ex"
    script = CONSOLE_SCRIPT.exists()  # the installed entry point when there is one
    assert run_process("example", "motivation", "-o", d, script=script).rc == 0
    r = run_process("plan", d / "scene.json", d / "goal.json", "-o", tmp_path / "plan.json", "-q", script=script)
    assert r.rc == 0 and r.err == "", r.err
    r = run_process("check", d / "scene.json", "--goal", d / "goal.json", "--plan", tmp_path / "plan.json")
    assert r.rc == 0 and r.err == ""
    doc = read_json(tmp_path / "plan.json")
    doc["actions"] = doc["actions"][:-1]  # the cabinet stays open: R7
    write_json(tmp_path / "short.json", doc)
    r = run_process("check", d / "scene.json", "--goal", d / "goal.json", "--plan", tmp_path / "short.json")
    assert r.rc == 1 and ": R7:" in r.out and r.err == ""
    r = run_process("example", "nope", "-o", d)
    assert r.rc == 2 and len(r.err_lines) == 1 and "Traceback" not in r.err
    r = run_process("check", d / "scene.json", "--plan", tmp_path / "plan.json")
    assert r.rc == 2 and len(r.err_lines) == 1 and "Traceback" not in r.err


def test_subprocess_infeasible_goal(tmp_path):
    scene_doc, _ = get_example("motivation")
    scene = write_json(tmp_path / "scene.json", scene_doc)
    goal = write_json(
        tmp_path / "goal.json",
        {
            "format": "cgplus-goal/1",
            "relations": [{"object": "box", "in": "cylinder"}, {"object": "cylinder", "in": "box"}],
        },
    )
    r = run_process("plan", scene, goal, "-o", tmp_path / "plan.json", "-q")
    assert r.rc == 1 and "Traceback" not in r.err, r.err
    doc = read_json(tmp_path / "plan.json")
    assert doc["status"] == "infeasible" and "cycle" in doc["reason"]


@pytest.mark.parametrize("value", [1e308, 1e-300, 1e300])
@pytest.mark.parametrize("command", ["check", "plan", "infer", "show"])
def test_out_of_range_numbers_are_exit_2_naming_the_field_in_every_command(capsys, tmp_path, command, value):
    scene, goal = write_example(tmp_path, "motivation")
    doc = json.loads(scene.read_text())
    i = next(k for k, o in enumerate(doc["objects"]) if o["geometry"][0]["type"] == "cylinder")
    doc["objects"][i]["geometry"][0]["radius"] = value
    scene.write_text(json.dumps(doc))
    out = tmp_path / ("out.png" if command == "show" else "out.json")
    argv = {
        "check": ["check", scene],
        "plan": ["plan", scene, goal, "-o", out],
        "infer": ["infer", scene, "-o", out],
        "show": ["show", scene, "-o", out],
    }[command]
    line = assert_bad_input(run(capsys, *argv), file=scene, path=f"$.objects[{i}].geometry[0].radius")
    assert "at most" in line or "at least" in line
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["view", "{scene}", "--port", "99999"],
        ["batch", "random:n=2:seeds=0-99999999999", "-o", "{d}/out", "--sequential"],
        ["batch", "random:n=100000:seeds=0", "-o", "{d}/out", "--sequential"],
        ["example", "stacking-panda", "--n", "20", "-o", "{d}/ex"],
        ["example", "stacking", "--n", "100000", "-o", "{d}/ex"],
        ["bench", "stacking", "--sizes", "2,x"],
    ],
)
def test_numbers_out_of_range_on_the_command_line_are_one_line_exit_2(capsys, tmp_path, argv):
    scene, _ = write_example(tmp_path, "motivation")
    r = run(capsys, *[a.format(scene=scene, d=tmp_path) for a in argv])
    assert r.rc == 2 and len(r.err_lines) == 1 and "Traceback" not in r.err, (r.rc, r.err)
    assert not (tmp_path / "out").exists() and not (tmp_path / "ex").exists()


@pytest.mark.parametrize(
    "command, extra, message",
    [
        ("check", ["--plan", "{plan}"], "--plan needs --goal"),
        ("check", ["--trajectory", "{plan}"], "--trajectory needs --plan"),
        ("simulate", ["{plan}", "--goal", "{goal}"], "--goal is for --push"),
    ],
)
def test_options_that_do_not_go_together_are_usage_errors(capsys, tmp_path, good, command, extra, message):
    f = _write_case(tmp_path, good, None, None)
    r = run(capsys, command, f["scene"], *[x.format(**f) for x in extra])
    assert r.rc == 2
    assert r.err.strip().startswith(f"cgplus {command}: error: {message}"), r.err
    assert "$" not in r.err.split(":", 2)[1]
