"""Work counters against the committed table: a change that doubles a phase's work fails here.

The table is ``tests/data/work_counters.json``; regenerate it with
``python -m cgplus.bench.work --write tests/data/work_counters.json`` when a
change is meant to change the work (and say why in the commit).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cgplus.bench import work

TABLE = Path(__file__).resolve().parents[1] / "data" / "work_counters.json"


def _table() -> dict:
    return json.loads(TABLE.read_text(encoding="utf-8"))


def test_the_table_covers_every_problem_and_counter():
    doc = _table()
    assert doc["counters"] == {k: list(v) for k, v in work.COUNTERS.items()}
    names = {work.problem_name(*p) for p in work.PROBLEMS}
    assert set(doc["problems"]) == names
    for row in doc["problems"].values():
        assert row["status"] == "solved"
        assert set(row) == {"status", *(c for cs in work.COUNTERS.values() for c in cs)}


def test_the_work_of_every_problem_stays_within_the_table():
    now = work.measure()
    assert work.exceeded(_table()["problems"], now) == []


def test_the_counts_are_the_same_in_every_run():
    problems = [("four-objects", None, 0), ("stacking", 10, 1)]
    assert work.measure(problems) == work.measure(problems)


def test_doubled_collision_queries_fail_the_comparison(monkeypatch):
    """The comparison can fail: every narrow-phase query asked twice (the answers unchanged) exceeds the table."""
    from cgplus.geometry.collision import DistanceQuery

    real = DistanceQuery.__call__

    def twice(self, *a):
        real(self, *a)
        return real(self, *a)

    monkeypatch.setattr(DistanceQuery, "__call__", twice)
    problems = [("four-objects", None, 0), ("wardrobe", None, 0)]
    now = work.measure(problems)
    table = {k: v for k, v in _table()["problems"].items() if k in now}
    bad = work.exceeded(table, now)
    assert any("collision_queries" in line for line in bad), bad
    assert all("collision_queries" in line for line in bad), "only the doubled counter grew"


@pytest.mark.parametrize(
    ("got", "expect_bad"),
    [({"status": "solved", "evaluations": 18}, False), ({"status": "solved", "evaluations": 19}, True),
     ({"status": "timeout", "evaluations": 10}, True)],
)  # fmt: skip
def test_exceeded_is_tolerance_times_the_table_plus_slack(got, expect_bad):
    table = {"p": {"status": "solved", "evaluations": 10}}
    assert bool(work.exceeded(table, {"p": got}, tolerance=1.5, slack=3)) is expect_bad
    assert work.exceeded(table, {}) == ["p: not measured"]
