"""Optional heavy dependencies that are not installed: one line naming the extra, exit 2, never a traceback.

A missing module is simulated by putting ``None`` in ``sys.modules`` for it and
its submodules, which makes every import of it fail as if it were absent.
"""

from __future__ import annotations

import sys

import pytest
from robust_support import documents, write

from cgplus import cli
from cgplus._optional import MissingDependency, require


def _hide(monkeypatch, top: str) -> None:
    for name in [m for m in sys.modules if m == top or m.startswith(top + ".")] or [top]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, top, None)


def _run(capsys, *argv) -> tuple[int, list[str]]:
    capsys.readouterr()
    rc = cli.main([str(a) for a in argv])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    return rc, err


def test_require_names_the_extra(monkeypatch):
    _hide(monkeypatch, "pybullet")
    with pytest.raises(MissingDependency, match=r"pip install 'cgplus\[sim\]'"):
        require("pybullet", extra="sim")


def test_require_shows_a_broken_dependency_of_a_present_module(monkeypatch, tmp_path):
    # the module is there but something it imports is missing: that is not "install the extra"
    (tmp_path / "cgplus_probe_module.py").write_text("import cgplus_probe_absent\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as err:
        require("cgplus_probe_module", extra="sim")
    assert not isinstance(err.value, MissingDependency) and err.value.name == "cgplus_probe_absent"


@pytest.mark.parametrize(
    "module, extra, command",
    [
        ("pybullet", "sim", "simulate"),
        ("matplotlib", "viz", "show"),
        ("PIL", "viz", "gif"),
    ],
)
def test_commands_name_the_missing_extra(capsys, tmp_path, monkeypatch, module, extra, command):
    scene_doc, _, plan_doc = documents("motivation")
    scene, plan = write(tmp_path / "scene.json", scene_doc), write(tmp_path / "plan.json", plan_doc)
    _hide(monkeypatch, module)
    if command == "simulate":
        rc, err = _run(capsys, "simulate", scene, plan)
    elif command == "show":
        rc, err = _run(capsys, "show", scene, "-o", tmp_path / "out.png")
    else:
        rc, err = _run(capsys, "simulate", scene, plan, "--gif", tmp_path / "out.gif")
    assert rc == 2, err
    assert len(err) == 1 and f"cgplus[{extra}]" in err[0] and repr(module) in err[0], err
    assert not (tmp_path / "out.png").exists() and not (tmp_path / "out.gif").exists()


def test_the_pddl_baseline_names_its_extra(monkeypatch):
    from cgplus import load_example
    from cgplus.bench.pddl_baseline import solve_with_pddl

    scene, goal = load_example("stacking", n=2)
    _hide(monkeypatch, "unified_planning")
    with pytest.raises(MissingDependency, match=r"cgplus\[baselines\]"):
        solve_with_pddl(scene, goal, time_limit=5)


def test_the_benchmark_plot_names_its_extra(tmp_path, monkeypatch):
    from cgplus.bench.plots import violin_plot

    _hide(monkeypatch, "matplotlib")
    with pytest.raises(MissingDependency, match=r"cgplus\[viz\]"):
        violin_plot([], str(tmp_path / "plot.png"))
