"""``cgplus batch``: rows, tables, plans, resuming, failures that stay local, and Ray = sequential."""

from __future__ import annotations

import csv
import json
import os
import shutil
import socket

import pytest

from cgplus.batch import COLUMNS, parse_problems, read_results, run_batch
from cgplus.cli import main
from cgplus.examples import get_example
from cgplus.io import load_goal, load_plan, load_scene
from cgplus.rules import check_plan


def _agrees_with_check(row: dict) -> None:
    """The row's verdict is what ``cgplus check`` says of its files."""
    scene = load_scene(row["scene"])
    violations = check_plan(scene, load_plan(row["plan"], scene), load_goal(row["goal"], scene))
    assert (row["check"] == "valid") == (not violations), row


def test_sequential_batch_rows_tables_and_resume(tmp_path):
    problems = parse_problems("random:n=3:seeds=0-3")
    res = run_batch(problems, tmp_path, check=True, progress=False)
    assert res.ran == 4 and res.skipped == 0 and res.ok
    assert [r["problem"] for r in res.rows] == [p.id for p in problems]
    for r in res.rows:
        assert r["status"] == "solved" and r["actions"] > 0 and r["total_s"] > 0
        _agrees_with_check(r)
    with open(tmp_path / "results.csv") as f:
        assert tuple(csv.DictReader(f).fieldnames) == COLUMNS
    pd = pytest.importorskip("pandas")
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert list(df.columns) == list(COLUMNS) and len(df) == 4 and (df["check"] == "valid").all()
    # resumed: nothing to do, except a problem whose plan went missing
    (tmp_path / "plans" / f"{problems[2].id}.plan.json").unlink()
    again = run_batch(problems, tmp_path, check=True, progress=False)
    assert again.ran == 1 and again.skipped == 3
    assert [r["plan_sha256"] for r in again.rows] == [r["plan_sha256"] for r in res.rows]
    assert len(read_results(tmp_path / "results.csv")) == 4


def _folder_with_a_broken_problem(tmp_path):
    src = tmp_path / "problems"
    src.mkdir()
    for name in ("motivation", "four-objects"):
        scene, goal = get_example(name)
        (src / f"{name}.scene.json").write_text(json.dumps(scene))
        (src / f"{name}.goal.json").write_text(json.dumps(goal))
    (src / "broken.scene.json").write_text('{"format": "cgplus-scene/1", "objects": [{"id": 3}]}')
    (src / "broken.goal.json").write_text(json.dumps(get_example("motivation")[1]))
    return src


def test_one_failure_never_stops_the_others(tmp_path, capsys):
    src = _folder_with_a_broken_problem(tmp_path)
    code = main(["batch", str(src), "-o", str(tmp_path / "out"), "--sequential", "--check"])
    out = capsys.readouterr().out
    assert code == 1 and "error" in out and "results written to" in out
    rows = read_results(tmp_path / "out" / "results.csv")
    assert rows["broken"]["status"] == "error" and "InputError" in rows["broken"]["error"]
    assert rows["motivation"]["status"] == rows["four-objects"]["status"] == "solved"
    # the broken problem is tried again on the next run; the others are done
    assert main(["batch", str(src), "-o", str(tmp_path / "out"), "--sequential"]) == 1
    assert "1 run now, 2 done before" in capsys.readouterr().out
    # -q: nothing but errors, the exit status still tells
    assert main(["batch", str(src), "-o", str(tmp_path / "out"), "--sequential", "-q"]) == 1
    assert capsys.readouterr().out == ""


@pytest.mark.slow
def test_ray_batch_equals_the_sequential_one(tmp_path):
    pytest.importorskip("ray")
    src = _folder_with_a_broken_problem(tmp_path)
    shutil.copytree(src, tmp_path / "copy")
    problems = parse_problems(str(src)) + parse_problems("random:n=5:seeds=0-3")
    seq = run_batch(problems, tmp_path / "seq", progress=False)
    par = run_batch(problems, tmp_path / "ray", workers=2, check=True, progress=False)
    assert par.workers == 2 and par.ran == len(problems)
    for a, b in zip(seq.rows, par.rows, strict=True):
        assert (a["problem"], a["status"], a["actions"], a["plan_sha256"]) == (
            b["problem"],
            b["status"],
            b["actions"],
            b["plan_sha256"],
        )
    assert {r["status"] for r in par.rows} == {"solved", "error"}
    here = f"{socket.gethostname()}:{os.getpid()}"
    assert {r["worker"] for r in seq.rows if r["status"] == "solved"} == {here}  # the sequential run: this process
    ray_workers = {r["worker"] for r in par.rows if r["status"] == "solved"}
    assert ray_workers and here not in ray_workers  # Ray's: other processes (its workers), never the driver
    for r in par.rows:
        if r["status"] == "solved":
            _agrees_with_check(r)


@pytest.mark.slow
def test_execute_writes_trajectories_for_scenes_with_a_robot(tmp_path):
    pytest.importorskip("pytracik")
    from cgplus.io import load_trajectory

    src = tmp_path / "problems"
    src.mkdir()
    for name in ("tabletop-panda", "motivation"):
        scene, goal = get_example(name)
        (src / f"{name}.scene.json").write_text(json.dumps(scene))
        (src / f"{name}.goal.json").write_text(json.dumps(goal))
    # a generous limit: the arm's motion planning shares a busy machine
    res = run_batch(
        parse_problems(str(src)), tmp_path / "out", time_limit=600, check=True, execute=True, progress=False
    )
    rows = {r["problem"]: r for r in res.rows}
    assert rows["motivation"]["execute"] == "no robot" and not rows["motivation"]["trajectory"]
    arm = rows["tabletop-panda"]
    assert arm["status"] == "solved" and arm["check"] == "valid" and arm["execute"] == "solved", arm
    scene = load_scene(arm["scene"])
    traj = load_trajectory(arm["trajectory"], scene, load_plan(arm["plan"], scene))
    assert traj.solved and traj.segments


def test_another_problem_set_in_the_same_folder_is_kept_and_warned_about(tmp_path, capsys):
    first = run_batch(parse_problems("random:n=3:seeds=0-2"), tmp_path, progress=False)
    assert first.ran == 3 and first.others == 0
    code = main(["batch", "random:n=3:seeds=3-4", "-o", str(tmp_path), "--sequential"])
    captured = capsys.readouterr()
    assert code == 0 and "warning" in captured.err and "3 problem(s)" in captured.err
    rows = read_results(tmp_path / "results.csv")
    assert len(rows) == 5 and {r["status"] for r in rows.values()} == {"solved"}  # 3 + 2: nothing dropped
    pd = pytest.importorskip("pandas")
    assert len(pd.read_parquet(tmp_path / "results.parquet")) == 5


def test_a_step_asked_for_now_or_a_longer_time_limit_runs_rows_again(tmp_path):
    problems = parse_problems("random:n=3:seeds=0-1")
    assert run_batch(problems, tmp_path, progress=False).ran == 2
    checked = run_batch(problems, tmp_path, check=True, progress=False)
    assert checked.ran == 2 and all(r["check"] == "valid" for r in checked.rows)  # --check was not done before
    assert run_batch(problems, tmp_path, check=True, progress=False).ran == 0
    short = run_batch(parse_problems("stacking:n=8:seeds=0"), tmp_path / "t", time_limit=1e-3, progress=False)
    assert [r["status"] for r in short.rows] == ["timeout"]
    longer = run_batch(parse_problems("stacking:n=8:seeds=0"), tmp_path / "t", time_limit=60, progress=False)
    assert longer.ran == 1 and [r["status"] for r in longer.rows] == ["solved"]
    assert run_batch(parse_problems("stacking:n=8:seeds=0"), tmp_path / "t", time_limit=60, progress=False).ran == 0


def test_blank_cells_are_nulls_in_the_parquet_table(tmp_path):
    pd = pytest.importorskip("pandas")
    src = _folder_with_a_broken_problem(tmp_path)
    run_batch(parse_problems(str(src)), tmp_path / "out", progress=False)
    df = pd.read_parquet(tmp_path / "out" / "results.parquet").set_index("problem")
    assert df.loc["motivation", "reason"] is pd.NA and df.loc["motivation", "generator"] is pd.NA
    assert df.loc["motivation", "check"] is pd.NA  # not asked for
    assert df.loc["broken", "error"] is not pd.NA and "InputError" in df.loc["broken", "error"]
    assert not (df.select_dtypes("string") == "").any().any()
