"""``cgplus bench replan``: every row is a re-plan checked from its observed scene, beside planning from scratch."""

from __future__ import annotations

from cgplus.bench.replan import run_replan, summary


def test_replan_rows_are_checked_and_summarised():
    rows = run_replan("stacking", [4], 1, 0, ["displace", "fall"], 30.0)
    assert {r.kind for r in rows} == {"displace", "fall"}
    assert all(r.replan_ok and r.scratch_ok for r in rows)
    assert all(r.replan_s > 0 and r.scratch_s > 0 for r in rows)
    s = summary(rows)
    assert [x["kind"] for x in s] == ["displace", "fall", "all"]
    assert s[-1]["runs"] == len(rows)


def test_the_replan_suite_runs_from_the_command_line(capsys, tmp_path):
    from cgplus.cli import main

    out = tmp_path / "replan.csv"
    rc = main(["bench", "replan", "--sizes", "3", "--repeats", "1", "--kinds", "slide", "--csv", str(out)])
    assert rc == 0
    text = out.read_text()
    assert text.splitlines()[0].startswith("example,n,seed,kind")
    assert "scratch / replan" in capsys.readouterr().out


def test_side_by_side_workers_answer_each_job_for_both_codes():
    """``--previous``: this code against itself as the 'previous' src, alternating; every plan checked."""
    from cgplus.bench.inprocess import run_side_by_side, this_src
    from cgplus.bench.runner import Job

    jobs = [Job("stacking", 3, s, "cgplus", 30.0) for s in range(2)] + [Job("motivation", None, 0, "cgplus", 30.0)]
    rows = run_side_by_side(jobs, this_src())
    assert [r.method for r in rows] == ["cgplus", "previous", "previous", "cgplus", "cgplus", "previous"]
    assert all(r.success and r.checked for r in rows)
    assert all(r.total_s > 0 and r.cpu_s > 0 for r in rows)
