"""What the commands write: terminal lines and progress displays, and the checks of output paths before any work."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import InputError, Status


def out(msg: str = "") -> None:
    print(msg, flush=True)


def err(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def same_file(a: str, b: str) -> bool:
    try:
        return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b)
    except OSError:
        return False


def refuse_overwrite(path: str, *inputs: str) -> None:
    for i in inputs:
        if i and same_file(path, i):
            raise InputError("is also an input file; choose another output path", path="$", file=path)


def check_output(path: str, *inputs: str) -> None:
    """Refuse an output path that cannot be written, before any long computation."""
    refuse_overwrite(path, *inputs)
    p = Path(path)
    if p.is_dir():
        raise InputError("is a directory; the output must be a file path", path="$", file=path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"directory {str(parent)!r} does not exist", path="$", file=path)
    if not os.access(parent, os.W_OK):
        raise InputError(f"directory {str(parent)!r} is not writable", path="$", file=path)


def check_directory(path: str) -> Path:
    """An output folder: refused when it exists as something else."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError("exists and is not a directory", path="$", file=path)
    return p


DOCUMENT_SUFFIXES = ("", ".json", ".yaml", ".yml")


def check_suffix(path: str, allowed, what: str) -> None:
    """Refuse an output whose extension names a format that will not be written."""
    suffix = Path(path).suffix.lower()
    if suffix not in allowed:
        shown = ", ".join(a for a in allowed if a)
        raise InputError(f"cannot write {what} as {suffix or 'a file without extension'!r}; use {shown}", file=path)


def picture_suffixes() -> tuple[str, ...]:
    """Extensions matplotlib can write here (JPEG and WebP only with Pillow)."""
    from .._optional import require

    canvas = require("matplotlib.backend_bases", extra="viz").FigureCanvasBase
    kinds = set(canvas.get_supported_filetypes()) - {"raw", "rgba"}
    return tuple(sorted(f".{k}" for k in kinds))


def print_plan(result) -> None:
    """The plan's summary: a rich table on a terminal, plain lines in a pipe (rich costs a tenth of a small plan)."""
    if result.status is Status.ERROR:
        err(f"cgplus: {result.reason} (a bug in cgplus; please report it)")
        lines = []
    elif result.status is not Status.SOLVED:
        lines = [f"{result.status.value}: {result.reason}"]  # the planner's own word (gave-up is written timeout)
    elif sys.stdout.isatty():
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"plan: {len(result.actions)} actions", show_lines=False)
        table.add_column("#", justify="right")
        table.add_column("action")
        for i, a in enumerate(result.actions):
            table.add_row(str(i), str(a))
        Console(highlight=False).print(table)
        lines = []
    else:
        width = len(str(max(len(result.actions) - 1, 0)))
        lines = [f"plan: {len(result.actions)} actions"] + [f"{i:>{width}}  {a}" for i, a in enumerate(result.actions)]
    lines.append("timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in result.timings.items()))
    print("\n".join(lines))


def print_trajectory(traj) -> None:
    if not traj.solved:
        out(f"{traj.status.value}: {traj.reason}")
        for i, why in traj.failures:
            out(f"  action {i}: {why}")
    kinds: dict[str, int] = {}
    for s in traj.segments:
        kinds[s.kind.value] = kinds.get(s.kind.value, 0) + 1
    out(
        f"{len(traj.segments)} segments ({', '.join(f'{v} {k}' for k, v in kinds.items()) or 'none'}), "
        f"{traj.length():.2f} rad of joint motion, {traj.duration():.1f} s of robot time"
    )
    out("timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in traj.timings.items()))


def shows_progress(args) -> bool:
    """Progress displays only on a terminal's stderr, and not with ``-q``."""
    return sys.stderr.isatty() and not (args.quiet or args.quiet_all)


class StderrProgress:
    """A rich progress display on a terminal's stderr (stdout stays clean for the summary); silent in pipes and tests."""

    TITLE = ""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self._p = None

    def columns(self, rich_progress) -> list:
        raise NotImplementedError

    def __enter__(self):
        if self.enabled:
            from rich import progress as rp
            from rich.console import Console

            self._p = rp.Progress(*self.columns(rp), transient=True, console=Console(stderr=True))
            self._p.__enter__()
            self._task = self._p.add_task(self.TITLE, total=None)
        return self

    def __exit__(self, *exc):
        if self._p is not None:
            self._p.__exit__(*exc)
        return False


class PlanProgress(StderrProgress):
    """The planner's phase: structure (III-A), poses (III-B), planning (IV)."""

    TITLE = "checking the scene"

    def columns(self, rp) -> list:
        return [rp.SpinnerColumn(), rp.TextColumn("{task.description}"), rp.TimeElapsedColumn()]

    PHASES = {
        "structure": "goal synthesis, structure (III-A): generation {step}, best fitness cost {value:.3f}",
        "poses": "goal synthesis, poses (III-B): attempt {step}",
        "planning": "task planning (IV)",
    }

    def update(self, phase: str, step: int, value: float) -> None:
        if self._p is not None:
            text = self.PHASES.get(phase, phase + ": step {step}").format(step=step, value=value)
            self._p.update(self._task, description=text)


class ActionProgress(StderrProgress):
    """One progress bar over the plan's actions."""

    TITLE = "execute"

    def columns(self, rp) -> list:
        return [
            rp.TextColumn("{task.description}"),
            rp.BarColumn(),
            rp.TextColumn("{task.completed}/{task.total}"),
            rp.TimeElapsedColumn(),
        ]

    def update(self, index: int, total: int, text: str) -> None:
        if self._p is not None:
            self._p.update(self._task, total=total, completed=index, description=f"action {index}: {text}")
