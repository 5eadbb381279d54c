"""Every built-in example's plan holds up in PyBullet; a plan edited to overhang is caught."""

from __future__ import annotations

import pytest

import cgplus
from cgplus.errors import Status
from cgplus.problem import Action, Plan
from cgplus.sim import simulate


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["motivation", "two-boxes-cabinet", "four-objects", "wardrobe", "stacking", "door-blocked"]
)
def test_example_plans_simulate_without_drift(name):
    scene, goal = cgplus.load_example(name)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    report = simulate(scene, plan)
    assert report.ok, report.lines()


def test_a_place_half_off_its_support_is_caught():
    scene, goal = cgplus.load_example("two-boxes-cabinet")
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    # move the small box's final place so that its centre lies beyond the large box's edge
    i = max(k for k, a in enumerate(plan.actions) if a.type == "place" and a.object == "small_box")
    a = plan.actions[i]
    T = a.pose.copy()
    large = plan.goal_scene.world_aabb("large_box")
    T[0, 3] = large[1, 0] + 0.01  # 1 cm past the edge: more than half of it hangs in the air
    bad = Plan(
        Status.SOLVED,
        [
            *plan.actions[:i],
            Action("place", a.object, target=a.target, surface=a.surface, pose=T),
            *plan.actions[i + 1 :],
        ],
    )
    report = simulate(scene, bad)
    assert not report.ok
    assert any(d.object == "small_box" for d in report.drifts)
    # and the checker names R4 for it
    from cgplus.rules import check_plan

    assert any(v.rule == "R4" and "small_box" in v.objects for v in check_plan(scene, bad, goal))
