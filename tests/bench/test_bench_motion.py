"""``cgplus bench motion`` at a tiny size: random reachable problems are valid, the run reports and writes CSV."""

from __future__ import annotations

import csv

from cgplus.bench.motion import random_problem
from cgplus.io import load_plan, load_scene
from cgplus.problem import Goal
from cgplus.rules import check_plan, check_scene


def test_random_problems_are_valid_plans():
    for seed in range(3):
        scene_doc, plan_doc = random_problem(5, seed)
        g = load_scene(scene_doc)
        assert check_scene(g) == []
        plan = load_plan(plan_doc, g)
        assert len(plan.actions) == 10
        assert check_plan(g, plan, Goal()) == []


def test_bench_motion_tiny(tmp_path, capsys):
    from cgplus import cli

    out = tmp_path / "motion.csv"
    rc = cli.main(["bench", "motion", "--repeats", "1", "--sizes", "2", "--baseline", "none", "--csv", str(out)])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "success: 1/1 solved, 1/1 pass M1-M5" in text
    with out.open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and rows[0]["actions"] == "4" and rows[0]["success"] == "True"
