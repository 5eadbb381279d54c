"""``cgplus plan --time-limit``: one deadline from process start, a timeout plan file whatever the phase."""

from __future__ import annotations

import json

import pytest
from cli_support import run

from cgplus.cli import plan as plan_command
from cgplus.cli import process
from cgplus.errors import InputError, PlanningTimeout
from cgplus.examples import get_example
from cgplus.io.files import write_document
from cgplus.io.models import SceneDoc, validate
from cgplus.io.scene import load_scene, validate_scene
from cgplus.utils import Deadline


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    d = tmp_path_factory.mktemp("big")
    scene, goal = get_example("random", n=60, seed=1, movers=2)
    write_document(d / "scene.json", scene)
    write_document(d / "goal.json", goal)
    return d, scene


def test_a_tiny_limit_writes_a_timeout_plan_while_loading(capsys, big):
    d, _ = big
    r = run(capsys, "plan", d / "scene.json", d / "goal.json", "-o", d / "plan.json", "--time-limit", "1e-6")
    assert r.rc == 1
    doc = json.loads((d / "plan.json").read_text())
    assert doc["status"] == "timeout" and doc["actions"] == []
    assert "1e-06 s" in doc["reason"] and "loading" in doc["reason"]


def test_the_alarm_turns_a_stretch_without_checks_into_a_timeout(capsys, big, monkeypatch):
    d, _ = big

    def never_checks(*a, **kw):  # a phase that ignores the deadline: only the alarm ends it
        while True:
            pass

    monkeypatch.setattr(process, "ALARM_GRACE_S", 0.0)
    monkeypatch.setattr("cgplus.pipeline.plan", never_checks)
    r = run(capsys, "plan", d / "scene.json", d / "goal.json", "-o", d / "plan.json", "--time-limit", "0.5", "-q")
    assert r.rc == 1
    assert json.loads((d / "plan.json").read_text())["status"] == "timeout"


def test_deadline_passes_through_and_formats_as_its_budget():
    dl = Deadline(2.5)
    assert Deadline.of(dl) is dl and Deadline.of(3.0).seconds == 3.0
    assert f"{dl:g}" == "2.5" and f"{Deadline(None):g}" == "inf"
    dl.phase = "poses"
    spent = Deadline(1e-9, start=0.0)
    spent.phase = "poses"
    with pytest.raises(PlanningTimeout, match="during poses"):
        spent.check()


def test_validation_watches_the_deadline_and_reports_the_same_error(big):
    _, scene = big
    never = Deadline(None)
    assert validate_scene(scene, "s.json", never) == validate(SceneDoc, scene, "s.json")
    assert len(load_scene(scene, deadline=never)) == len(scene["objects"])
    spent = Deadline(1e-9, start=0.0)
    spent.phase = "loading"
    with pytest.raises(PlanningTimeout, match="loading"):
        validate_scene(scene, "s.json", spent)
    bad = json.loads(json.dumps(scene))
    bad["objects"][45]["geometry"][0]["type"] = "blob"
    with pytest.raises(InputError) as whole:
        validate(SceneDoc, bad, "s.json")
    with pytest.raises(InputError) as watched:
        validate_scene(bad, "s.json", never)
    assert str(watched.value) == str(whole.value) and f"objects[{45}]" in str(whole.value)


def test_a_plan_still_being_written_past_the_deadline_is_written_as_a_timeout(tmp_path, monkeypatch):
    # the goal scene of a 10,000-object plan takes seconds to write: past the deadline the short timeout
    # document takes its place, so the answer still arrives within the limit plus 1 s
    import time as _time

    from cgplus import io as cg_io
    from cgplus.errors import Status
    from cgplus.problem import Plan

    real = cg_io.save_plan
    calls = []

    def slow_save(plan, path):
        calls.append(plan.status)
        if plan.status is Status.SOLVED:
            _time.sleep(5.0)  # the alarm ends this
        real(plan, path)

    monkeypatch.setattr(cg_io, "save_plan", slow_save)
    monkeypatch.setattr(plan_command, "SAVE_GRACE_S", 0.05)
    out = tmp_path / "plan.json"
    t0 = _time.perf_counter()
    late = plan_command.save_in_time(Plan(Status.SOLVED, [], seed=3), str(out), Deadline(0.01))
    assert _time.perf_counter() - t0 < 4.0
    assert calls == [Status.SOLVED, Status.TIMEOUT] and late.status is Status.TIMEOUT
    doc = json.loads(out.read_text())
    assert doc["status"] == "timeout" and "writing the solved plan" in doc["reason"] and doc["seed"] == 3


def test_a_timeout_plan_is_written_without_its_goal_scene(tmp_path):
    from cgplus.errors import Status
    from cgplus.problem import Plan

    scene = load_scene(get_example("motivation")[0])
    out = tmp_path / "plan.json"
    plan_command.save_in_time(Plan(Status.TIMEOUT, [], "out of time", goal_scene=scene), str(out), Deadline(None))
    doc = json.loads(out.read_text())
    assert doc["status"] == "timeout" and doc["goal_scene"] is None
