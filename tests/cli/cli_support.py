"""Helpers of the command-line tests: example files on disk, in-process and subprocess runs."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from cgplus import cli
from cgplus.examples import get_example

PLANNED = ("motivation", "two-boxes-cabinet", "four-objects", "stacking", "door-blocked")
"""Examples that ``cgplus plan`` solves in about a second (stacking with n = 4)."""

SIZES = {"stacking": 4}


@dataclass
class Run:
    """Outcome of one command: exit status and the two streams."""

    rc: int
    out: str
    err: str

    @property
    def err_lines(self) -> list[str]:
        return [line for line in self.err.splitlines() if line.strip()]


def run(capsys, *argv) -> Run:
    """``cgplus ARGV`` in this process (argparse exits are turned into statuses)."""
    capsys.readouterr()
    try:
        rc = cli.main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        rc = exc.code if isinstance(exc.code, int) else 2
    cap = capsys.readouterr()
    return Run(rc, cap.out, cap.err)


CONSOLE_SCRIPT = Path(sys.executable).with_name("cgplus")
"""The installed ``cgplus`` executable next to this interpreter (the venv's bin/)."""


def run_process(*argv, timeout: float = 120.0, script: bool = False, **kw) -> Run:
    """``python -m cgplus.cli ARGV`` (or the ``cgplus`` console script) in a subprocess: real exit statuses."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "COLUMNS": "120"}
    cmd = [str(CONSOLE_SCRIPT)] if script else [sys.executable, "-m", "cgplus.cli"]
    p = subprocess.run([*cmd, *map(str, argv)], capture_output=True, text=True, timeout=timeout, env=env, **kw)
    return Run(p.returncode, p.stdout, p.stderr)


def write_json(path: Path, doc) -> Path:
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")
    return path


def write_example(directory: Path, name: str, n: int | None = None) -> tuple[Path, Path]:
    """Write example ``name`` as ``directory/scene.json`` and ``directory/goal.json``."""
    directory.mkdir(parents=True, exist_ok=True)
    scene, goal = get_example(name, n=n if n is not None else SIZES.get(name))
    return write_json(directory / "scene.json", scene), write_json(directory / "goal.json", goal)


def read_json(path: Path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def obj(doc: dict, oid: str) -> dict:
    """The object ``oid`` of a scene document."""
    return next(o for o in doc["objects"] if o["id"] == oid)


def deep(doc):
    return copy.deepcopy(doc)


def assert_bad_input(r: Run, file: str | os.PathLike | None = None, path: str | None = "$") -> str:
    """Exit 2 with exactly one line on stderr, naming ``file`` and a JSON path, no traceback."""
    assert r.rc == 2, (r.rc, r.out, r.err)
    assert "Traceback" not in r.err and "Traceback" not in r.out, r.err
    assert len(r.err_lines) == 1, r.err
    line = r.err_lines[0]
    if file is not None:
        assert str(file) in line, line
    if path is not None:
        assert f": {path}" in line, line
    return line


def run_quiet(*argv) -> Run:
    """Like :func:`run` without pytest's capsys (for module-scoped fixtures and hypothesis)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main([str(a) for a in argv])
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 2
    return Run(rc, out.getvalue(), err.getvalue())
