"""``cgplus bench startup`` and ``cgplus bench scale`` at a tiny size: fresh processes, their peak memory, the CSV."""

from __future__ import annotations

import csv
import sys

import pytest

from cgplus.bench.scale import run_scale
from cgplus.bench.startup import _env, _run_once, import_costs
from cgplus.cli import main


def test_peak_memory_is_the_child_s_own():
    small = _run_once([sys.executable, "-c", "pass"], _env())
    big = _run_once([sys.executable, "-c", "b = bytearray(200 * 2**20); b[::4096] = b'x' * len(b[::4096])"], _env())
    assert big[2] > small[2] + 150  # the 200 MB are seen...
    assert small[2] < 100  # ...and the (larger) test process is not


def test_a_failing_command_is_reported():
    with pytest.raises(RuntimeError, match="exited 3"):
        _run_once([sys.executable, "-c", "import sys; sys.exit(3)"], _env())


def test_import_costs_name_the_heavy_packages():
    costs = import_costs([sys.executable, "-c", "import numpy"], _env())
    assert set(costs) == {"numpy"} and costs["numpy"] > 0


@pytest.mark.slow
def test_scale_rows_and_csv(tmp_path, capsys):
    rows = run_scale([5], time_limit=30)
    (r,) = rows
    assert r.status == "solved" and r.objects >= 6 and r.peak_mb > 0 and r.wall_s >= r.total_s
    out = tmp_path / "scale.csv"
    assert main(["bench", "scale", "--objects", "5", "--time-limit", "30", "--csv", str(out)]) == 0
    with open(out) as f:
        got = list(csv.DictReader(f))
    assert [g["status"] for g in got] == ["solved"]
    assert [g["valid"] for g in got] == ["yes"]


@pytest.mark.slow
def test_scale_of_stacks_checks_every_plan(tmp_path):
    rows = run_scale([3], time_limit=30, family="stacking", previous=None)
    (r,) = rows
    assert r.status == "solved" and r.valid == "yes" and r.movers >= 2 and r.objects == 4


def test_medians_of_repeated_runs_per_code_and_size():
    from cgplus.bench.scale import ScaleRow, medians

    def row(code, wall, status="solved", valid="yes"):
        return ScaleRow(code, 10, 12, 3, status, wall, wall / 2, 100.0 + wall, 0.5, wall - 0.5, 50.0, valid)

    rows = [row("this", 1.0), row("this", 3.0), row("this", 2.0), row("previous", 9.0, "timeout", "")]
    got = {r.code: r for r in medians(rows)}
    assert got["this"].wall_s == 2.0 and got["this"].peak_mb == 102.0 and got["this"].valid == "yes"
    assert got["previous"].status == "timeout" and got["previous"].valid == ""
    assert medians([row("this", 1.0), row("this", 2.0, valid="no")])[0].valid == "no/yes"
