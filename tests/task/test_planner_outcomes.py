"""What the task planner's status says: a proof, a spent budget and an internal error differ."""

from __future__ import annotations

import task_scenes as S

from cgplus.errors import Status
from cgplus.task import plan_task, planner


def test_spent_repair_budget_is_gave_up_not_infeasible(monkeypatch):
    monkeypatch.setattr(planner.greedy, "applicable", lambda *a: False)  # the sort alone
    g0, gg, goal = S.occupied_goal()  # needs one repair (the blocker first)
    plan = plan_task(g0, gg, goal, max_repairs=0)
    assert plan.status is Status.GAVE_UP and not plan.actions
    assert "budget of 0 repairs" in plan.reason
    assert plan_task(g0, gg, goal, max_repairs=1).status is Status.SOLVED


def test_a_sorted_plan_that_misses_the_goal_is_an_internal_error(monkeypatch):
    monkeypatch.setattr(planner, "_reaches_goal", lambda *a: "b does not end at its goal pose")
    plan = plan_task(*S.two_boxes())
    assert plan.status is Status.ERROR and not plan.actions
    assert plan.reason.startswith("internal error") and "b does not end" in plan.reason


def test_an_unorderable_configuration_is_never_infeasible():
    plan = plan_task(*S.nested("opened"))  # R3 forbids this configuration; another might not be forbidden
    assert plan.status is Status.GAVE_UP


def test_the_forward_search_solves_what_the_sort_has_no_budget_for():
    from cgplus.rules import check_plan

    g0, gg, goal = S.occupied_goal()
    plan = plan_task(g0, gg, goal, max_repairs=0)
    assert plan.status is Status.SOLVED and plan.stats.get("forward_search")
    assert check_plan(g0, plan, goal) == []
