"""``cgplus replan``: the rest of a plan from an observed scene; ``cgplus check`` accepts what it writes."""

from __future__ import annotations

import numpy as np
import pytest
from cli_support import read_json, run, write_example

from cgplus import load_plan, load_scene, save_scene
from cgplus.examples.perturbed import perturb


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    d = tmp_path_factory.mktemp("replan")
    scene, goal = write_example(d, "stacking")
    from cgplus.cli import main

    assert main(["-q", "plan", str(scene), str(goal), "-o", str(d / "plan.json")]) == 0
    return d, scene, goal, d / "plan.json"


@pytest.mark.parametrize("kind", ["displace", "fall", "obstacle"])
def test_replan_writes_a_plan_check_accepts_from_the_observed_scene(capsys, stack, tmp_path, kind):
    d, scene, goal, plan = stack
    sc = load_scene(scene)
    p = load_plan(plan, sc)
    pt = None
    rng = np.random.default_rng(5)
    while pt is None:
        pt = perturb(sc, p, kind, rng, done=2)
    observed = tmp_path / "observed.json"
    save_scene(pt.observed, observed)
    new = tmp_path / "new.json"
    r = run(capsys, "replan", scene, plan, observed, "--done", 2, "--goal", goal, "-o", new)
    assert r.rc == 0, (r.out, r.err)
    assert "re-planned after 2 actions" in r.out and f"plan written to {new}" in r.out
    doc = read_json(new)
    assert doc["status"] == "solved" and doc["stats"]["replan"]["done"] == 2
    c = run(capsys, "check", observed, "--plan", new, "--goal", goal)
    assert c.rc == 0, c.out


def test_replan_refuses_a_count_past_the_plan_and_redoes_a_pick(capsys, stack, tmp_path):
    d, scene, goal, plan = stack
    n = len(read_json(plan)["actions"])
    r = run(capsys, "replan", scene, plan, scene, "--done", n + 1, "-o", tmp_path / "x.json")
    assert r.rc == 2
    assert len(r.err_lines) == 1 and str(plan) in r.err and "$.actions" in r.err, r.err
    r = run(capsys, "replan", scene, plan, scene, "--done", 1, "-o", tmp_path / "x.json")  # right after a pick
    assert r.rc == 0 and "the pick is done again" in r.out, (r.out, r.err)
    r = run(capsys, "replan", scene, plan, scene, "--done", -1, "-o", tmp_path / "x.json")
    assert r.rc == 2


def test_simulate_push_shows_the_old_plan_breaking_and_the_replanned_one_holding_up(capsys, stack):
    from cgplus.examples.perturbed import shifted
    from cgplus.replanning import expected_scene

    d, scene, goal, plan = stack
    sc = load_scene(scene)
    p = load_plan(plan, sc)
    g = expected_scene(sc, p, 2)
    push = next(
        f"plate_1:{dx},{dy}@2"
        for dx, dy in ((0.3, 0), (-0.3, 0), (0, 0.3), (0, -0.3), (0.25, 0.25), (-0.25, -0.25))
        if shifted(g, "plate_1", dx, dy) is not None
    )
    r = run(capsys, "simulate", scene, plan, "--push", push, "--goal", goal)
    assert r.rc == 0, (r.out, r.err)
    assert "the rest of the old plan from there: 0 violation" not in r.out, "the push breaks the old plan"
    assert "cgplus check: valid" in r.out and "recovered:" in r.out


@pytest.mark.parametrize("push", ["plate_1", "plate_1:0.1@2", "plate_1:x,0@2", "nothing:0.1,0@2", "plate_1:0,0@1"])
def test_simulate_push_refuses_what_it_cannot_do(capsys, stack, push):
    d, scene, goal, plan = stack
    r = run(capsys, "simulate", scene, plan, "--push", push)
    assert r.rc == 2 and len(r.err_lines) == 1 and "--push" in r.err, r.err


def test_replan_snaps_a_perception_grade_observation(capsys, stack, tmp_path):
    """Poses 4 mm above their supports and no parents given: exit 2 as they are, solved with --snap 5mm."""
    import json

    d, scene, goal, plan = stack
    sc = load_scene(scene)
    p = load_plan(plan, sc)
    pt = perturb(sc, p, "displace", np.random.default_rng(2), done=2)
    observed = tmp_path / "observed.json"
    save_scene(pt.observed, observed)
    doc = json.loads(observed.read_text())
    for o in doc["objects"]:
        if o.get("movable", True):
            o["pose"]["xyz"][2] += 0.004
            o.pop("parent", None)
            o.pop("surface", None)
    observed.write_text(json.dumps(doc))
    new = tmp_path / "new.json"
    r = run(capsys, "replan", scene, plan, observed, "--done", 2, "--goal", goal, "-o", new)
    assert r.rc == 2 and str(observed) in r.err and "--snap" in r.err
    r = run(capsys, "replan", scene, plan, observed, "--done", 2, "--goal", goal, "-o", new, "--snap", "5mm")
    assert r.rc == 0, (r.out, r.err)
    snapped = tmp_path / "new.scene.json"
    c = run(capsys, "check", snapped, "--plan", new, "--goal", goal)
    assert c.rc == 0, c.out
