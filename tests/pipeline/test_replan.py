"""Re-planning from an observed scene: perturbed executions, each re-planned and checked from what is seen.

The observed scenes come from :mod:`cgplus.examples.perturbed`: after ``k``
actions an object is pushed, a placement slides, an object falls onto a
fixture or a box appears (on a goal placement half the time); every one is
a valid scene from which the goal is reachable, so a correct re-planner
answers each with a plan that ``cgplus check`` accepts from that scene.
"""

from __future__ import annotations

import numpy as np
import pytest

from cgplus import load_example
from cgplus.errors import InputError, Status
from cgplus.examples.perturbed import KINDS, perturb
from cgplus.pipeline import plan
from cgplus.problem import ActionType
from cgplus.replanning import TIERS, expected_scene, replan
from cgplus.rules import check_plan

_PLANS: dict = {}


def _planned(name: str, n: int | None = None, seed: int = 0):
    key = (name, n, seed)
    if key not in _PLANS:
        scene, goal = load_example(name, n=n, seed=seed) if n else load_example(name)
        p = plan(scene, goal, seed=seed, time_limit=60)
        assert p.status is Status.SOLVED
        _PLANS[key] = (scene, goal, p)
    return _PLANS[key]


CASES = [("stacking", 6, 0), ("stacking", 10, 1), ("motivation", None, 0), ("four-objects", None, 0),
         ("door-blocked", None, 0), ("two-boxes-cabinet", None, 0), ("wardrobe", None, 0)]  # fmt: skip


@pytest.mark.parametrize(("name", "n", "seed"), CASES)
@pytest.mark.parametrize("kind", KINDS)
def test_every_perturbed_execution_is_replanned_with_a_plan_check_accepts_from_the_observed_scene(name, n, seed, kind):
    scene, goal, p = _planned(name, n, seed)
    rng = np.random.default_rng([seed, KINDS.index(kind), 7])
    made = 0
    for _ in range(3):
        pt = perturb(scene, p, kind, rng)
        if pt is None:
            continue
        made += 1
        out = replan(scene, p, pt.done, pt.observed, goal, seed=seed, time_limit=60)
        assert out.status is Status.SOLVED, (pt.what, out.reason)
        assert check_plan(pt.observed, out, goal) == [], pt.what
        info = out.stats["replan"]
        assert info["tier"] in TIERS and info["done"] == pt.done
        assert out.timings["replan"] > 0
    assert made or kind in ("slide", "obstacle"), f"no {kind} perturbation could be made"


def test_an_unchanged_observation_keeps_the_rest_of_the_plan():
    scene, goal, p = _planned("stacking", 6, 0)
    for done in (0, 2, len(p.actions)):
        observed = expected_scene(scene, p, done)
        out = replan(scene, p, done, observed, goal)
        assert out.stats["replan"]["tier"] == "unchanged"
        assert [str(a) for a in out.actions] == [str(a) for a in p.actions[done:]]
        assert check_plan(observed, out, goal) == []


def test_a_pushed_plate_is_repaired_locally_not_replanned_from_scratch():
    """Ten plates, one of them pushed: the rest of the plan is kept or the plate put back (no goal synthesis)."""
    scene, goal, p = _planned("stacking", 10, 1)
    rng = np.random.default_rng(3)
    for _ in range(5):
        pt = perturb(scene, p, "displace", rng)
        out = replan(scene, p, pt.done, pt.observed, goal)
        assert out.stats["replan"]["tier"] in ("kept", "put-back"), pt.what
        assert check_plan(pt.observed, out, goal) == []


def test_a_plate_fallen_off_the_stack_is_put_back_before_the_rest():
    scene, goal, p = _planned("stacking", 6, 0)
    done = 6  # three plates on the base
    g = expected_scene(scene, p, done)
    pt = perturb(scene, p, "fall", np.random.default_rng(0), done=done)
    fallen = pt.what.split()[0]
    assert pt.observed.parent[fallen] == "table"
    out = replan(scene, p, done, pt.observed, goal)
    assert out.actions[0].type == ActionType.PICK and out.actions[0].object == fallen
    assert out.stats["replan"]["tier"] == "put-back"
    assert check_plan(pt.observed, out, goal) == []
    assert g.parent[fallen] != "table"


def test_without_the_goal_the_plan_s_own_configuration_is_the_goal():
    scene, goal, p = _planned("motivation")
    pt = perturb(scene, p, "displace", np.random.default_rng(1))
    out = replan(scene, p, pt.done, pt.observed)
    assert out.status is Status.SOLVED
    assert check_plan(pt.observed, out, goal) == []


def test_bad_arguments_are_named():
    scene, goal, p = _planned("stacking", 6, 0)
    g = expected_scene(scene, p, 0)
    with pytest.raises(ValueError, match="done"):
        replan(scene, p, len(p.actions) + 1, g, goal)
    with pytest.raises(ValueError, match="done"):
        replan(scene, p, True, g, goal)
    with pytest.raises(TypeError):
        replan(scene, p, 0, 42, goal)
    with pytest.raises(TypeError):
        replan(scene, b"not a plan", 0, g, goal)


def test_files_are_read_like_cgplus_plan_reads_them(tmp_path):
    from cgplus import save_plan, save_scene
    from cgplus.io import save_goal

    scene, goal, p = _planned("motivation")
    pt = perturb(scene, p, "displace", np.random.default_rng(4))
    for name, obj, save in (("scene", scene, save_scene), ("observed", pt.observed, save_scene)):
        save(obj, tmp_path / f"{name}.json")
    save_plan(p, tmp_path / "plan.json")
    save_goal(goal, tmp_path / "goal.json")
    out = replan(tmp_path / "scene.json", tmp_path / "plan.json", pt.done, tmp_path / "observed.json",
                 tmp_path / "goal.json")  # fmt: skip
    assert out.status is Status.SOLVED
    assert check_plan(pt.observed, out, goal) == []


def test_an_observed_scene_that_breaks_the_rules_is_bad_input():
    scene, goal, p = _planned("stacking", 6, 0)
    g = expected_scene(scene, p, 2)
    o = p.actions[1].object
    T = g.pose[o].copy()
    T[2, 3] += 0.05  # floating above its support
    g.pose[o] = T
    with pytest.raises(InputError):
        replan(scene, p, 2, g, goal)


@pytest.mark.parametrize(("name", "n"), [("stacking", 8), ("wardrobe", None), ("four-objects", None)])
def test_several_disturbances_at_once_are_replanned_and_checked(name, n):
    """Two or three perturbations on top of each other (a push, then a fall, then a box) after the same action."""
    from cgplus.examples.perturbed import Perturbed

    scene, goal, p = _planned(name, n, 0)
    rng = np.random.default_rng(11)
    for trial in range(3):
        done = int(rng.choice([k for k in range(len(p.actions) + 1) if k == 0 or p.actions[k - 1].type != "pick"]))
        first = perturb(scene, p, "displace", rng, done=done)
        if first is None:
            continue
        observed = first.observed
        for kind in ("fall", "obstacle")[: 1 + trial % 2]:
            # the next disturbance applies to what is observed now: a plan with no actions carried out from it
            from cgplus.problem import Plan

            nxt = perturb(observed, Plan(p.status, []), kind, rng, done=0)
            if nxt is not None:
                observed = nxt.observed
        out = replan(scene, p, done, observed, goal)
        assert out.status is Status.SOLVED, out.reason
        assert check_plan(observed, out, goal) == []
        assert isinstance(first, Perturbed)


def test_an_object_gone_from_the_observed_scene():
    """Named by the goal: infeasible, saying so; without the goal: the rest without it, checked."""
    from cgplus import load_scene
    from cgplus.io import scene_to_doc
    from cgplus.replanning import goal_of_configuration

    scene, goal, p = _planned("stacking", 6, 0)
    doc = scene_to_doc(expected_scene(scene, p, 2))
    doc["objects"] = [o for o in doc["objects"] if o["id"] != "plate_6"]
    observed = load_scene(doc)
    out = replan(scene, p, 2, observed, goal)
    assert out.status is Status.INFEASIBLE and out.reason.startswith("proof (goal): ") and "plate_6" in out.reason
    out = replan(scene, p, 2, observed)
    assert out.status is Status.SOLVED and out.stats["replan"]["removed"] == ["plate_6"]
    assert all(a.object != "plate_6" for a in out.actions)
    derived = goal_of_configuration(out.goal_scene)
    assert check_plan(observed, out, derived) == []
    assert out.stats["replan"]["tier"] == "kept"


def test_observed_right_after_a_pick_does_the_pick_again():
    """A scene has no hand: the object picked last is seen where it rests, and the pick counts as not done."""
    scene, goal, p = _planned("stacking", 6, 0)
    assert p.actions[2].type == ActionType.PICK
    observed = expected_scene(scene, p, 2)  # the robot dropped it back, or perception came before the pick
    out = replan(scene, p, 3, observed, goal)
    assert out.stats["replan"]["done"] == 2 and out.stats["replan"]["held"] == p.actions[2].object
    assert out.actions[0].type == ActionType.PICK and out.actions[0].object == p.actions[2].object
    assert check_plan(observed, out, goal) == []
