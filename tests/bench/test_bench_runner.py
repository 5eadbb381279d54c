"""``cgplus bench`` at a tiny size: it runs, writes the CSV columns of formats.md, plots, and checks plans."""

from __future__ import annotations

import csv

from cgplus.bench.plots import violin_plot
from cgplus.bench.runner import COLUMNS, run_scenarios, run_stacking, summary, write_csv
from cgplus.cli import main


def test_stacking_rows_csv_and_plot(tmp_path):
    rows = run_stacking([2, 3], repeats=1, seed=0, baseline="fast-downward", time_limit=60, ablation=True)
    methods = {r.method for r in rows}
    assert methods == {"cgplus", "cgplus-ga", "fast-downward"}
    assert len(rows) == 2 * 3
    for r in rows:
        assert r.success, r
        if r.method.startswith("cgplus"):
            assert r.checked is True
            assert r.actions == 2 * (r.n - 1) or r.actions == 2 * r.n  # plate_1 may have to move
            assert abs(r.structure_s + r.poses_s + r.planning_s - r.total_s) < r.total_s
    path = tmp_path / "s.csv"
    write_csv(rows, str(path))
    with open(path) as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames[: len(COLUMNS)] == COLUMNS
        got = list(reader)
    assert len(got) == len(rows)
    assert {g["success"] for g in got} == {"true"}
    png = tmp_path / "s.png"
    violin_plot(rows, str(png))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    s = summary(rows)
    assert {x["group"] for x in s} == {(m, n) for m in methods for n in (2, 3)}


def test_scenarios_bench_runs_every_example():
    rows = run_scenarios(repeats=1, seed=0, time_limit=60)
    assert {r.scenario for r in rows} == {"wardrobe", "two-boxes-cabinet", "motivation", "four-objects"}
    assert all(r.success and r.checked for r in rows)


def test_bench_command(tmp_path, capsys):
    out = tmp_path / "b.csv"
    code = main(["bench", "stacking", "--sizes", "2", "--repeats", "1", "--baseline", "none", "--csv", str(out)])
    assert code == 0
    assert "stacking" in capsys.readouterr().out
    assert out.read_text().splitlines()[0].startswith(",".join(COLUMNS))
