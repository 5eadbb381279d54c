"""``cgplus plan --margin``: the planner's stability margin."""

from __future__ import annotations

import pytest
from cli_support import read_json, run, write_example


def test_plan_with_a_margin_solves_and_check_accepts(capsys, tmp_path):
    scene, goal = write_example(tmp_path, "motivation")
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json", "--margin", "0.005", "-q")
    assert r.rc == 0, r.err
    assert read_json(tmp_path / "plan.json")["status"] == "solved"
    assert run(capsys, "check", scene, "--goal", goal, "--plan", tmp_path / "plan.json").rc == 0


@pytest.mark.parametrize("bad", ["-0.01", "0.5", "nan", "lots"])
def test_a_bad_margin_is_one_line_and_exit_2(capsys, tmp_path, bad):
    scene, goal = write_example(tmp_path, "motivation")
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json", f"--margin={bad}")
    assert r.rc == 2 and "Traceback" not in r.err
    assert len(r.err_lines) == 1 and "--margin" in r.err_lines[0], r.err
