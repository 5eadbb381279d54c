"""Moving containers with their contents out of and into others."""

from __future__ import annotations

import task_scenes as S

from cgplus.errors import Status
from cgplus.pipeline import plan
from cgplus.problem import Goal, Relation
from cgplus.rules import check_plan, check_scene
from cgplus.task import plan_task


def _steps(p):
    return [str(a) for a in p.actions]


def _solved(g0, gg, goal):
    assert check_scene(g0) == [] and check_scene(gg) == []
    p = plan_task(g0, gg, goal)
    assert p.status is Status.SOLVED, p.reason
    assert [str(v) for v in check_plan(g0, p, goal)] == []
    return _steps(p)


def test_a_closed_lunchbox_is_taken_out_of_a_closed_cabinet_then_filled():
    steps = _solved(*S.lunchbox("out"))
    out = steps.index("place lunchbox on table:top")
    assert steps.index("open cabinet") < steps.index("pick lunchbox from cabinet") < out
    assert out < steps.index("place apple on lunchbox:inside") < steps.index("close lunchbox")
    assert steps[-2:] == ["close cabinet", "close lunchbox"] or steps[-2:] == ["close lunchbox", "close cabinet"]


def test_a_lunchbox_goes_into_the_cabinet_with_its_content():
    steps = _solved(*S.lunchbox("in"))
    assert "pick apple from lunchbox" not in steps  # the apple rides along
    assert steps == ["open cabinet", "pick lunchbox from table", "place lunchbox on cabinet:inside", "close cabinet"]


def test_an_open_lunchbox_is_closed_inside_the_cabinet_before_the_cabinet():
    g0, gg, goal = S.lunchbox("in")
    g0.status["lunchbox"] = "opened"
    steps = _solved(g0, gg, goal)
    assert (
        steps.index("place lunchbox on cabinet:inside") < steps.index("close lunchbox") < steps.index("close cabinet")
    )


def test_the_content_with_a_goal_of_its_own_leaves_before_the_lunchbox_moves():
    g0, gg, goal = S.lunchbox("in")
    S.move(gg, "apple", "table", "top", -0.3, 0.2)
    goal = Goal((Relation("lunchbox", "in", "cabinet"), Relation("apple", "on", "table")), goal.status)
    steps = _solved(g0, gg, goal)
    assert steps.index("place apple on table:top") < steps.index("pick lunchbox from table")
    assert steps.index("open lunchbox") < steps.index("pick apple from lunchbox")


def test_the_whole_pipeline_takes_the_lunchbox_out_when_the_goal_says_so():
    g0, _, _ = S.lunchbox("out")
    goal = Goal((Relation("apple", "in", "lunchbox"), Relation("lunchbox", "on", "table")), {"cabinet": "closed"})
    p = plan(g0, goal, seed=0, time_limit=30)
    assert p.status is Status.SOLVED, p.reason
    assert [str(v) for v in check_plan(g0, p, goal)] == []
    assert "place lunchbox on table:top" in _steps(p)


def test_a_lunchbox_that_cannot_open_in_the_cabinet_is_taken_out_first(monkeypatch):
    # stands in for an articulated lid whose sweep hits the cabinet: opening it there fails the geometric check
    from cgplus.task.feasibility import PlacementChecker, Verdict

    def lid(self, before, after, kind, c):
        if c == "lunchbox" and kind == "open" and before.is_ancestor("cabinet", "lunchbox"):
            return Verdict("its lid hits the cabinet", {"cabinet"})
        return Verdict()

    monkeypatch.setattr(PlacementChecker, "after_status", lid)
    steps = _solved(*S.lunchbox("out"))
    assert steps.index("place lunchbox on table:top") < steps.index("open lunchbox")
