"""A command line that explains itself: help with defaults, exit statuses, --version, -q, output formats."""

from __future__ import annotations

import argparse
import json

import pytest
from cli_support import assert_bad_input, run, run_quiet, write_example

import cgplus
from cgplus import cli
from cgplus.cli import options, output
from cgplus.examples import EXAMPLES


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.fixture(scope="module")
def motivation(tmp_path_factory):
    d = tmp_path_factory.mktemp("motivation")
    scene, goal = write_example(d, "motivation")
    assert run_quiet("plan", scene, goal, "-o", d / "plan.json").rc == 0
    return scene, goal, d / "plan.json"


def _commands(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    """Every command and sub-command (``bench stacking``) by its name."""
    out = {}
    for name, sub in _subparsers(parser).items():
        out[prefix + name] = sub
        if any(isinstance(a, argparse._SubParsersAction) for a in sub._actions):
            out.update(_commands(sub, f"{prefix}{name} "))
    return out


def test_every_argument_has_help_and_every_default_is_shown(monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")  # no line breaks inside a default
    commands = _commands(cli.build_parser())
    assert {"plan", "bench", "bench stacking", "bench scale"} <= set(commands)
    for name, sub in commands.items():
        text = sub.format_help()
        for a in sub._actions:
            assert a.help, (name, a.dest)
            if a.option_strings and a.default not in (None, False, argparse.SUPPRESS) and a.dest != "help":
                assert f"(default: {a.default})" in text, (name, a.dest, a.default)
        assert "exit status:" in text, name


def test_top_level_help_lists_the_exit_statuses(capsys):
    r = run(capsys, "--help")
    assert r.rc == 0
    for code in ("0 ", "1 ", "2 ", "3 ", "130"):
        assert f"\n  {code}" in r.out, code


def test_version(capsys):
    r = run(capsys, "--version")
    assert r.rc == 0 and r.out.strip() == f"cgplus {cgplus.__version__}"


def test_example_help_lists_every_example(capsys):
    r = run(capsys, "example", "--help")
    assert r.rc == 0
    listed = r.out.split("examples:")[1]
    for name in EXAMPLES:
        assert f"\n  {name} " in listed, name


@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_prints_nothing_but_errors(capsys, tmp_path, where):
    scene, goal = write_example(tmp_path, "motivation")
    q = ["-q"]
    argv = [*q, "plan", scene, goal] if where == "before" else ["plan", "-q", scene, goal]
    r = run(capsys, *argv, "-o", tmp_path / "plan.json")
    assert r.rc == 0 and r.out == "" and r.err == ""
    assert json.loads((tmp_path / "plan.json").read_text())["status"] == "solved"
    r = run(capsys, "check", "-q", scene, "--goal", goal)
    assert r.rc == 1 and r.out == ""  # the answer is the exit status
    r = run(capsys, "check", "-q", tmp_path / "missing.json")
    assert r.rc == 2 and r.out == "" and len(r.err_lines) == 1


def test_show_writes_the_format_its_extension_names(capsys, tmp_path, motivation):
    scene, _, plan = motivation
    for name, magic in (("x.jpg", b"\xff\xd8\xff"), ("x.pdf", b"%PDF"), ("x.svg", b"<?xml")):
        r = run(capsys, "show", plan, "--scene", scene, "-o", tmp_path / name)
        assert r.rc == 0, r.err
        assert (tmp_path / name).read_bytes()[: len(magic)] == magic, name


@pytest.mark.parametrize(
    "argv, out",
    [
        (["show", "{plan}", "-o", "{d}/x.bmp"], "x.bmp"),
        (["show", "{plan}", "-o", "{d}/x.json"], "x.json"),
        (["plan", "{scene}", "{goal}", "-o", "{d}/plan.txt"], "plan.txt"),
        (["infer", "{scene}", "-o", "{d}/scene.png"], "scene.png"),
        (["simulate", "{scene}", "{plan}", "--gif", "{d}/replay.png"], "replay.png"),
        (["bench", "stacking", "--sizes", "2", "--repeats", "1", "--csv", "{d}/rows.txt"], "rows.txt"),
        (["bench", "stacking", "--sizes", "2", "--repeats", "1", "--plot", "{d}/plot.csv"], "plot.csv"),
    ],
)
def test_an_extension_that_will_not_be_written_is_refused(capsys, tmp_path, motivation, argv, out):
    scene, goal, plan = motivation
    argv = [a.format(scene=scene, goal=goal, plan=plan, d=tmp_path) for a in argv]
    line = assert_bad_input(run(capsys, *argv), file=tmp_path / out)
    assert "cannot write" in line
    assert not (tmp_path / out).exists()


@pytest.mark.parametrize("sizes", ["2,x", "0", "2,,-4", "", "1e3", "100000"])
def test_bench_sizes_that_are_not_sizes_are_a_usage_error(capsys, sizes):
    r = run(capsys, "bench", "stacking", "--sizes", sizes)
    assert r.rc == 2 and len(r.err_lines) == 1 and "--sizes" in r.err and "Traceback" not in r.err


def test_r7_is_reported_at_the_end_of_the_plan(capsys, tmp_path, motivation):
    scene, goal, plan = motivation
    doc = json.loads(plan.read_text())
    doc["actions"] = doc["actions"][:-1]  # the cabinet is left open
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(doc))
    r = run(capsys, "check", scene, "--goal", goal, "--plan", broken)
    assert r.rc == 1
    r7 = [line for line in r.out.splitlines() if ": R7:" in line]
    assert r7 and all(line.startswith("end of plan: R7:") for line in r7)


def test_progress_names_each_phase():
    scene, goal = cgplus.load_example("motivation")
    phases = []
    cgplus.plan(scene, goal, seed=0, progress=lambda phase, step, value: phases.append(phase))
    assert phases[0] == "structure" and phases[-1] == "planning" and "poses" in phases
    assert set(phases) <= {"structure", "poses", "planning"}
    for phase in set(phases):
        assert output.PlanProgress.PHASES[phase].format(step=1, value=0.5)


def test_the_margin_the_help_names_is_the_planner_default():
    from cgplus.goal.synthesize import DEFAULT_MARGIN

    assert options.HELP_MARGIN == DEFAULT_MARGIN


@pytest.mark.parametrize("exc", [RecursionError("maximum recursion depth exceeded"), MemoryError()])
def test_running_out_of_recursion_or_memory_is_an_internal_error(capsys, monkeypatch, tmp_path, exc):
    scene, goal = write_example(tmp_path, "motivation")

    def boom(*args, **kwargs):
        raise exc

    monkeypatch.setattr("cgplus.pipeline.plan", boom)
    r = run(capsys, "plan", scene, goal, "-o", tmp_path / "plan.json")
    assert r.rc == 3 and len(r.err_lines) == 1 and "internal error" in r.err and type(exc).__name__ in r.err


def test_the_summaries_of_the_top_level_help_are_the_commands_own():
    import argparse

    action = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    own = {c.dest: c.help for c in action._choices_actions}
    assert own == {m.replace("_", "-"): summary for m, summary in cli.COMMANDS.items()}


def test_a_command_builds_only_its_own_arguments():
    import subprocess
    import sys

    probe = (
        "import sys; from cgplus.cli import main\n"
        "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in sys.modules if m.startswith('cgplus.cli.') and m.count('.') == 2))"
    )
    for argv, wanted in ((["--help"], set()), (["plan", "--help"], {"cgplus.cli.plan"})):
        out = subprocess.run([sys.executable, "-c", probe, *argv], capture_output=True, text=True, check=True).stdout
        modules = set(eval(out.strip().splitlines()[-1]))
        commands = {m for m in modules if m.rsplit(".", 1)[1] in cli.COMMANDS}
        assert commands == wanted, (argv, commands)
