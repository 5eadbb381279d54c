"""The ``cgplus`` command line: parses arguments, calls the API, prints, picks the exit status.

Exit statuses follow formats.md: 0 success, 1 a negative answer (invalid,
infeasible, timeout or gave up, something moved), 2 bad input (one line
naming the file, the JSON path and the problem), 3 an internal error (a bug
in cgplus, never reported as infeasible), 130 interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import math
import os
import signal
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path


def _process_start() -> float:
    """``perf_counter()`` at the moment this process was started (Linux), else now.

    ``--time-limit`` counts from the start of the process, the interpreter's
    own start-up and the imports before this module included, as a caller
    timing the command sees it (issue 13).
    """
    now = time.perf_counter()
    try:
        with open("/proc/self/stat", "rb") as fh:
            ticks = int(fh.read().rsplit(b")", 1)[1].split()[19])  # field 22: start time, in clock ticks since boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - age if 0.0 <= age < 60.0 else now  # a process that exec'd long ago is a host, not the command


_STARTED = [_process_start()]  # the process's clock for --time-limit (imports count); the first main() takes it

from ._optional import MissingDependency  # noqa: E402
from .errors import CgplusError, InputError, Status  # noqa: E402

EXIT_OK, EXIT_NO, EXIT_BAD, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for every other bad input
        self.exit(EXIT_BAD, f"{self.prog}: error: {message}\n")


def _out(msg: str = "") -> None:
    print(msg, flush=True)


def _err(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b)
    except OSError:
        return False


def _refuse_overwrite(out: str, *inputs: str) -> None:
    for i in inputs:
        if i and _same_file(out, i):
            raise InputError("is also an input file; choose another output path", path="$", file=out)


def _check_output(out: str, *inputs: str) -> None:
    """Refuse an output path that cannot be written, before any long computation."""
    _refuse_overwrite(out, *inputs)
    p = Path(out)
    if p.is_dir():
        raise InputError("is a directory; the output must be a file path", path="$", file=out)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"directory {str(parent)!r} does not exist", path="$", file=out)
    if not os.access(parent, os.W_OK):
        raise InputError(f"directory {str(parent)!r} is not writable", path="$", file=out)


def _int_at_least(minimum: int, what: str):
    """An argparse type: an integer >= ``minimum``, else a one-line usage error."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or n < minimum:
            raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}")
        return n

    return parse


_positive_int = _int_at_least(1, "positive")
_seed = _int_at_least(0, "non-negative")


def _port(text: str) -> int:
    n = _seed(text)
    if n > 65535:
        raise argparse.ArgumentTypeError(f"expected a TCP port from 0 to 65535, got {text!r}")
    return n


MAX_SIZE = 500
"""Largest generated example (plates, objects): stacking N has N (N - 1) / 2 goal relations."""


MAX_EXAMPLE_SIZE = 40_000
"""Largest ``cgplus example --n``: the random generator's cap (each generator refuses what it cannot make in one
line: stacking stops at 10,000 plates, whose goal is a chain beyond 100)."""


def _example_size(text: str) -> int:
    n = _positive_int(text)
    if n > MAX_EXAMPLE_SIZE:
        raise argparse.ArgumentTypeError(f"expected a size from 1 to {MAX_EXAMPLE_SIZE}, got {text!r}")
    return n


def _size(text: str) -> int:
    n = _positive_int(text)
    if n > MAX_SIZE:
        raise argparse.ArgumentTypeError(f"expected a size from 1 to {MAX_SIZE}, got {text!r}")
    return n


def _object_counts(text: str) -> list[int]:
    """``100,1000``: scene sizes of ``bench scale``, each from 1 to the random generator's cap."""
    from .examples.random_scenes import MAX_SIZE as MAX_OBJECTS

    try:
        out = [int(t) for t in text.split(",")]
    except ValueError:
        out = []
    if not out or not all(1 <= n <= MAX_OBJECTS for n in out):
        raise argparse.ArgumentTypeError(f"expected comma-separated counts from 1 to {MAX_OBJECTS}, got {text!r}")
    return out


def _sizes(text: str) -> list[int]:
    """``2,4,6``: comma-separated sizes, each from 1 to :data:`MAX_SIZE`."""
    parts = [t.strip() for t in text.split(",")]
    if not any(parts):
        raise argparse.ArgumentTypeError(f"expected comma-separated sizes such as 2,4,6, got {text!r}")
    out = []
    for t in parts:
        if not t:
            continue
        try:
            out.append(_size(t))
        except argparse.ArgumentTypeError:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated sizes from 1 to {MAX_SIZE} such as 2,4,6, got {text!r} ({t!r})"
            ) from None
    return out


DOCUMENT_SUFFIXES = ("", ".json", ".yaml", ".yml")


def _check_suffix(out: str, allowed, what: str) -> None:
    """Refuse an output whose extension names a format that will not be written."""
    suffix = Path(out).suffix.lower()
    if suffix not in allowed:
        shown = ", ".join(a for a in allowed if a)
        raise InputError(f"cannot write {what} as {suffix or 'a file without extension'!r}; use {shown}", file=out)


def _picture_suffixes() -> tuple[str, ...]:
    """Extensions matplotlib can write here (JPEG and WebP only with Pillow)."""
    from ._optional import require

    canvas = require("matplotlib.backend_bases", extra="viz").FigureCanvasBase
    kinds = set(canvas.get_supported_filetypes()) - {"raw", "rgba"}
    return tuple(sorted(f".{k}" for k in kinds))


HELP_MARGIN = 0.005
"""``cgplus.goal.DEFAULT_MARGIN`` as the help shows it (importing the planner would slow ``--help``; a test keeps them equal)."""


def _margin(text: str) -> float:
    """A stability margin in metres, 0 to 0.1."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= v <= 0.1:  # also refuses nan
        raise argparse.ArgumentTypeError(f"must be between 0 and 0.1 m, got {text}")
    return v


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if math.isnan(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return x


def _snap_tolerance(text: str) -> float:
    """``--snap TOL``: metres (``0.005``) or millimetres with a suffix (``5mm``)."""
    t = text.strip().lower()
    scale = 1e-3 if t.endswith("mm") else 1.0
    try:
        x = float(t[:-2] if t.endswith("mm") else t.removesuffix("m")) * scale
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a tolerance in metres (0.005) or mm (5mm), got {text!r}") from None
    if not (math.isfinite(x) and 0 < x <= 0.05):
        raise argparse.ArgumentTypeError(f"expected a tolerance between 0 and 5 cm (0.005 or 5mm), got {text!r}")
    return x


def _load_frozen(load, *args, **kwargs):
    """``load(*args, **kwargs)``; run as the program, its result frozen out of the garbage collector.

    What is loaded lives as long as the process: frozen, the collector never
    walks it again. Until then no collection at all, not even when a timeout
    unwinds the loading (one pass over a 40,000-object scene takes seconds,
    and the process is about to end).
    """
    if not _is_the_program():
        return load(*args, **kwargs)
    gc.disable()
    out = load(*args, **kwargs)
    gc.freeze()
    gc.enable()
    return out


def _load_snapped(path: str, tol: float | None, deadline=None):
    """Load a scene, snapped when ``--snap`` was given; prints each correction."""
    from .io import load_scene

    scene = _load_frozen(load_scene, path, deadline=deadline)
    if tol is None:
        return scene, None
    from .graph.snap import snap_scene

    report = snap_scene(scene, tol)
    for line in report.lines():
        _out(f"snap: {line}")
    return report.scene, report


def _doc_format(path: str) -> str:
    from .io.files import read_document

    return str(read_document(path).get("format", ""))


# -- commands -------------------------------------------------------------------
class _Execute(Exception):
    """``plan --execute``: leave the loading block (and its alarm) to plan and execute."""


class _TimeUp(BaseException):
    """Raised by the alarm that backs up ``--time-limit``: a BaseException, so no ``except Exception`` eats it."""


_ALARM_GRACE_S = 0.3
"""The alarm rings this long after the deadline: the phases stop themselves first, it catches the rest."""


def _in_gc_callback(frame) -> bool:
    """Whether ``frame`` runs inside one of ``gc.callbacks`` (e.g. a profiler's or hypothesis's)."""
    codes = {getattr(cb, "__code__", None) for cb in gc.callbacks}
    while frame is not None:
        if frame.f_code in codes:
            return True
        frame = frame.f_back
    return False


class _Alarm:
    """SIGALRM at the deadline plus a grace, raising :class:`_TimeUp` wherever the process is.

    Every phase checks the deadline itself (issue 13: loading, the initial
    check, each search); the alarm is the backstop for a stretch that does
    not, so that ``--time-limit S`` answers within about S + 1 seconds.
    """

    def __init__(self, deadline, grace: float = _ALARM_GRACE_S, on_ring=None):
        self.deadline = deadline
        self.grace = grace
        self.on_ring = on_ring
        """Called first when the alarm rings (it may end the process); then :class:`_TimeUp` is raised."""
        self.armed = False

    def __enter__(self):
        if self.deadline.seconds is not None and hasattr(signal, "setitimer"):
            self.old = signal.signal(signal.SIGALRM, self._ring)
            signal.setitimer(signal.ITIMER_REAL, max(self.deadline.remaining(), 0.0) + self.grace)
            self.armed = True
        return self

    def _ring(self, signum, frame):
        if self.on_ring is not None:
            self.on_ring()
        if _in_gc_callback(frame):  # raised there, it would be printed and dropped: ring again just after
            signal.setitimer(signal.ITIMER_REAL, 0.01)
            return
        raise _TimeUp()

    def __exit__(self, *exc):
        if self.armed:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, self.old)
        return False


def cmd_plan(args) -> int:
    from .errors import PlanningTimeout
    from .io import load_goal, save_plan
    from .pipeline import plan
    from .problem import Plan
    from .utils import Deadline

    _check_output(args.output, args.scene, args.goal)
    _check_suffix(args.output, DOCUMENT_SUFFIXES, "a plan")
    if args.execute:
        _check_output(args.execute, args.scene, args.goal, args.output)
        _check_suffix(args.execute, DOCUMENT_SUFFIXES, "a trajectory")
    snapped_out = _snapped_path(args)
    time_limit = None if math.isinf(args.time_limit) else args.time_limit
    deadline = Deadline(time_limit, start=getattr(args, "started", None))  # imports and loading count

    def timeout_plan() -> Plan:
        return _timeout_plan(deadline, args.seed, f" during {deadline.phase}" if deadline.phase else "")

    def answer_now() -> None:
        # run as the program, the alarm answers at once: unwinding what loading had built (the parser's
        # half-made objects of a 40,000-object scene) would take a good part of the second of slack
        result = timeout_plan()
        save_plan(result, args.output)
        _print_plan(result)
        _out(f"plan written to {args.output}")
        _fast_exit(_plan_exit(result.status))

    try:
        try:
            with _Alarm(deadline, on_ring=answer_now if _is_the_program() else None):
                deadline.phase = "loading"
                scene, snapped = _load_snapped(args.scene, args.snap, deadline)
                if snapped is not None:
                    _save_snapped(scene, snapped, snapped_out, args.scene)
                goal = load_goal(args.goal, scene)
                if args.execute:  # planning and execution keep their own clocks
                    raise _Execute()
                with _Progress(enabled=sys.stderr.isatty() and not (args.quiet or args.quiet_all)) as prog:
                    try:
                        result = plan(
                            scene, goal, seed=args.seed, time_limit=deadline, progress=prog.update, margin=args.margin
                        )
                    except InputError as exc:  # the initial scene breaks R4-R6: name its file
                        raise exc.with_file(args.scene) from None
                if snapped is not None:
                    result.stats["snap"] = snapped.lines()
        except (PlanningTimeout, _TimeUp) as exc:
            _keep_unfreed(exc)
            result = timeout_plan()
        result = _save_in_time(result, args.output, deadline)
    except _Execute:
        return _plan_execute(args, scene, goal, time_limit)
    except KeyboardInterrupt:
        _err(f"cgplus: interrupted; {args.output} was not written")
        return EXIT_INTERRUPTED
    _print_plan(result)
    _out(f"plan written to {args.output}")
    return _plan_exit(result.status)


_SAVE_GRACE_S = 0.6
"""Writing the plan may run this long past the deadline (a 10,000-object goal scene takes seconds to write)."""

_UNFREED: list = []


def _keep_unfreed(exc: BaseException) -> None:
    """Hold on to the frames an interruption unwound, so that freeing what they built does not take the slack.

    A scene read or a goal scene half written when the clock ran out is
    millions of small objects; dropping them one by one takes a noticeable
    part of a second, and the program ends without freeing anyway
    (:func:`_fast_exit`). Only the latest is kept.
    """
    _UNFREED[:] = [exc]


def _timeout_plan(deadline, seed, when: str):
    """The plan of a spent ``deadline``: status ``timeout``, the reason saying ``when`` it ran out."""
    from .problem import Plan

    return Plan(
        Status.TIMEOUT,
        reason=f"time limit of {deadline:g} s reached{when}",
        seed=seed,
        timings={"total": time.perf_counter() - deadline.start},
    )


def _save_in_time(result, path: str, deadline):
    """Write the plan and return it; one still being written well past the deadline becomes a timeout instead.

    The plan is written atomically, so an interrupted write leaves nothing
    behind and the short timeout document takes its place (issue 13: the
    answer arrives within the limit plus 1 s, whatever the scene's size).
    """
    from .io import save_plan

    if result.status is Status.TIMEOUT and result.goal_scene is not None:
        result = replace(result, goal_scene=None)  # the search's last goal scene: not worth the time
    try:
        with _Alarm(deadline, grace=_SAVE_GRACE_S):
            save_plan(result, path)
        return result
    except _TimeUp as exc:
        _keep_unfreed(exc)
        late = _timeout_plan(deadline, result.seed, f" while writing the {result.status} plan (its goal scene)")
        save_plan(late, path)
        return late


def _plan_exit(status: Status) -> int:
    """formats.md: 0 solved, 1 infeasible, timeout or gave up; an internal error is none of these."""
    match status:
        case Status.SOLVED:
            return EXIT_OK
        case Status.INFEASIBLE | Status.TIMEOUT | Status.GAVE_UP:
            return EXIT_NO
        case Status.ERROR:
            return EXIT_INTERNAL
    raise ValueError(f"unknown status {status!r}")


def _plan_execute(args, scene, goal, time_limit) -> int:
    """``cgplus plan --execute TRAJ``: plan, execute with the robot, re-plan around unreachable actions."""
    from .io import save_plan, save_trajectory
    from .pipeline import plan_and_execute

    if scene.robot is None:
        raise InputError("--execute needs a scene with a robot (motion.md)", path="$.robot", file=args.scene)
    quiet = not sys.stderr.isatty() or args.quiet or args.quiet_all
    with _Progress(enabled=not quiet) as prog, _ActionProgress(enabled=False) as mprog:
        try:
            result, traj = plan_and_execute(
                scene, goal, seed=args.seed, time_limit=time_limit, progress=prog.update, motion_progress=mprog.update
            )
        except InputError as exc:
            raise exc.with_file(args.scene) from None
    save_plan(result, args.output)
    _print_plan(result)
    _out(f"plan written to {args.output}")
    if traj is None:
        return EXIT_NO
    save_trajectory(traj, args.execute)
    _print_trajectory(traj)
    _out(f"trajectory written to {args.execute}")
    return EXIT_OK if result.status is Status.SOLVED and traj.solved else EXIT_NO


def _snapped_path(args) -> str | None:
    """Where ``plan --snap`` writes the snapped scene (the plan starts from it): ``--snapped`` or PLAN.scene.json."""
    if args.snap is None:
        return None
    out = args.snapped or str(Path(args.output).with_suffix("")) + ".scene.json"
    _check_output(out, args.scene, args.goal)
    return out


def _save_snapped(scene, report, out: str, source: str) -> None:
    from .io import save_scene
    from .pipeline import require_valid_scene

    try:
        require_valid_scene(scene, report)
    except InputError as exc:
        raise exc.with_file(source) from None
    save_scene(scene, out)
    _out(f"snapped scene written to {out} (the plan starts from it: check the plan against it)")


def _print_plan(result) -> None:
    """The plan's summary: a rich table on a terminal, plain lines in a pipe (rich costs a tenth of a small plan)."""
    if result.status is Status.ERROR:
        _err(f"cgplus: {result.reason} (a bug in cgplus; please report it)")
        lines = []
    elif result.status is not Status.SOLVED:
        lines = [f"{result.status.file_status}: {result.reason}"]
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


class _StderrProgress:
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


class _Progress(_StderrProgress):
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


def cmd_check(args) -> int:
    from .io import load_goal, load_plan
    from .rules import check_plan, check_scene

    scene, _ = _load_snapped(args.scene, args.snap)
    if args.plan and not args.goal:
        raise InputError("--plan needs --goal (R7 checks the plan against the goal)", path="$")
    goal = load_goal(args.goal, scene) if args.goal else None
    if args.trajectory and not args.plan:
        raise InputError("--trajectory needs --plan (the trajectory executes a plan)", path="$")
    if args.plan:
        plan = _load_frozen(load_plan, args.plan, scene)
        violations = check_plan(scene, plan, goal)
        what = f"plan {args.plan} ({len(plan.actions)} actions, status {plan.status.value})"
        if args.trajectory:
            violations = violations + _check_trajectory(args, scene, plan)
            what += f" and trajectory {args.trajectory}"
    else:
        violations = check_scene(scene)
        if goal is not None:
            # R7 of the scene itself: reported at "scene", there is no plan to end
            violations += [
                replace(v, at_end=False) for v in check_plan(scene, _empty_plan(), goal, check_initial=False)
            ]
        what = f"scene {args.scene}"
    for v in violations:
        _out(str(v))
    _hint_unassigned(scene, violations)
    if violations:
        _out(f"{what}: invalid, {len(violations)} violation(s)")
        return EXIT_NO
    _out(f"{what}: valid")
    return EXIT_OK


def _hint_unassigned(scene, violations) -> None:
    """For an object that fails R4 on the ground it was put on for want of a support: what is nearest."""
    from .graph import ROOT
    from .graph.snap import unassigned_report

    far = [
        v.objects[0]
        for v in violations
        if v.action is None and v.rule == "R4" and scene.parent.get(v.objects[0]) == ROOT
    ]
    for u in unassigned_report(scene, list(dict.fromkeys(far))):
        if u.parent != ROOT:
            _out(f"hint: {u} (poses from perception? try --snap)")


def _check_trajectory(args, scene, plan) -> list:
    from .io import load_trajectory
    from .rules.motion import check_trajectory

    if scene.robot is None:
        raise InputError("the scene has no robot to check a trajectory against", path="$.robot", file=args.scene)
    traj = load_trajectory(args.trajectory, scene, plan)
    return check_trajectory(scene, plan, traj)


def _empty_plan():
    from .problem import Plan

    return Plan(Status.SOLVED)


def cmd_simulate(args) -> int:
    from .io import load_plan, load_scene
    from .sim import simulate

    scene = load_scene(args.scene)
    plan = load_plan(args.plan, scene)
    if args.gif:
        _check_output(args.gif, args.scene, args.plan)
        _check_suffix(args.gif, (".gif",), "an animation")
    try:
        if args.trajectory:
            report = _simulate_arm(args, scene, plan)
        elif args.gif:
            from .viz import animate_plan

            report = animate_plan(scene, plan, args.gif)
        else:
            report = simulate(scene, plan)
    except InputError as exc:
        raise exc.with_file(args.plan) from None
    for line in report.lines():
        _out(line)
    if args.gif:
        _out(f"animation written to {args.gif}")
    if report.drifts:
        _out(f"{len(report.drifts)} drift(s): the plan does not hold up in simulation")
        return EXIT_NO
    _out(f"simulated {len(plan.actions)} actions: nothing slid, toppled or fell")
    return EXIT_OK


def cmd_execute(args) -> int:
    from .io import load_plan, load_scene, save_trajectory
    from .motion.executor import execute

    _check_output(args.output, args.scene, args.plan)
    _check_suffix(args.output, DOCUMENT_SUFFIXES, "a trajectory")
    if args.gif:
        _check_output(args.gif, args.scene, args.plan, args.output)
        _check_suffix(args.gif, (".gif",), "an animation")
    time_limit = None if math.isinf(args.time_limit) else args.time_limit
    scene = load_scene(args.scene)
    if scene.robot is None:
        raise InputError(
            "the scene has no robot (motion.md: a top-level robot section)", path="$.robot", file=args.scene
        )
    plan = load_plan(args.plan, scene)
    try:
        with _ActionProgress(enabled=sys.stderr.isatty() and not (args.quiet or args.quiet_all)) as prog:
            try:
                traj = execute(scene, plan, seed=args.seed, time_limit=time_limit, progress=prog.update)
            except InputError as exc:
                raise exc.with_file(args.plan) from None
        save_trajectory(traj, args.output)
    except KeyboardInterrupt:
        _err(f"cgplus: interrupted; {args.output} was not written")
        return EXIT_INTERRUPTED
    _print_trajectory(traj)
    _out(f"trajectory written to {args.output}")
    if args.gif:
        from .viz.animation import animate_trajectory

        animate_trajectory(scene, plan, traj, args.gif)
        _out(f"animation written to {args.gif}")
    return EXIT_OK if traj.solved else EXIT_NO


def _print_trajectory(traj) -> None:
    if not traj.solved:
        _out(f"{traj.status.value}: {traj.reason}")
        for i, why in traj.failures:
            _out(f"  action {i}: {why}")
    kinds: dict[str, int] = {}
    for s in traj.segments:
        kinds[s.kind.value] = kinds.get(s.kind.value, 0) + 1
    _out(
        f"{len(traj.segments)} segments ({', '.join(f'{v} {k}' for k, v in kinds.items()) or 'none'}), "
        f"{traj.length():.2f} rad of joint motion, {traj.duration():.1f} s of robot time"
    )
    _out("timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in traj.timings.items()))


class _ActionProgress(_StderrProgress):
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


def _simulate_arm(args, scene, plan):
    from .io import load_trajectory
    from .sim.arm import simulate_arm

    if scene.robot is None:
        raise InputError("the scene has no robot to replay a trajectory with", path="$.robot", file=args.scene)
    traj = load_trajectory(args.trajectory, scene, plan)
    if not args.gif:
        return simulate_arm(scene, plan, traj)
    from .viz.animation import CaptionedFrames, write_gif

    frames = CaptionedFrames()
    report = simulate_arm(scene, plan, traj, recorder=frames)
    report.frames = len(frames.frames)
    write_gif(args.gif, frames.frames)
    return report


def cmd_show(args) -> int:
    from .io import load_plan, load_scene
    from .viz import show_plan, show_scene

    _check_output(args.output, args.input, args.scene or "")
    _check_suffix(args.output, _picture_suffixes(), "a picture")
    fmt = _doc_format(args.input)
    if fmt == "cgplus-plan/1":
        initial = load_scene(args.scene) if args.scene else None
        plan = load_plan(args.input, initial)
        if initial is None:
            if plan.goal_scene is None:
                raise InputError(
                    "a plan without goal_scene needs --scene to be drawn", path="$.goal_scene", file=args.input
                )
            show_scene(plan.goal_scene, args.output)
        else:
            show_plan(initial, plan, args.output)
    else:
        show_scene(load_scene(args.input), args.output)
    _out(f"picture written to {args.output}")
    return EXIT_OK


def cmd_view(args) -> int:
    """``cgplus view``: the scene (or a plan over it) in a browser, or one screenshot of that page."""
    from .io import load_goal, load_plan, load_scene
    from .viz.viewer import view

    if args.screenshot:
        _check_output(args.screenshot, args.input, args.scene or "", args.goal or "")
        _check_suffix(args.screenshot, (".png",), "a screenshot")
    plan = None
    if _doc_format(args.input) == "cgplus-plan/1":
        scene = load_scene(args.scene) if args.scene else None
        plan = load_plan(args.input, scene)
        if scene is None:
            if plan.goal_scene is None:
                raise InputError("a plan without goal_scene needs --scene", path="$.goal_scene", file=args.input)
            scene, plan = plan.goal_scene, None
    else:
        scene = load_scene(args.input)
    goal = load_goal(args.goal, scene) if args.goal else None
    trajectory = None
    if args.trajectory:
        from . import io as cgio

        if plan is None:
            raise InputError("--trajectory needs a plan (the trajectory executes its actions)", path="$")
        if not hasattr(cgio, "load_trajectory"):
            raise CgplusError("--trajectory needs cgplus.io.load_trajectory (the motion level), not in this build")
        trajectory = cgio.load_trajectory(args.trajectory, scene, plan)
    try:
        view(scene, plan, goal, trajectory=trajectory, port=args.port, host=args.host, screenshot=args.screenshot,
             step=args.step, announce=_out)  # fmt: skip
    except KeyboardInterrupt:
        _out("viewer stopped")
        return EXIT_OK
    if args.screenshot:
        _out(f"screenshot written to {args.screenshot}")
    return EXIT_OK


def cmd_batch(args) -> int:
    """``cgplus batch``: plan every problem of a folder or a generator spec, on Ray (or here with --sequential)."""
    from rich.console import Console

    from .batch import parse_problems, run_batch, summary_table

    problems = parse_problems(args.problems, seed=args.seed)
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", path="$", file=args.output)
    workers = None if args.sequential else (args.workers or os.cpu_count() or 1)
    time_limit = None if math.isinf(args.time_limit) else args.time_limit
    try:
        result = run_batch(problems, out, workers=workers, address=args.address, time_limit=time_limit,
                           check=args.check, simulate=args.simulate, execute=args.execute,
                           progress=not (args.quiet or args.quiet_all))  # fmt: skip
    except KeyboardInterrupt:
        _err(f"cgplus: interrupted; the rows done are in {out / 'results.csv'}: run again to resume")
        return EXIT_INTERRUPTED
    Console(highlight=False, width=None if sys.stdout.isatty() else 120).print(
        summary_table(result, f"batch {args.problems}")
    )
    _out(f"results written to {result.files['csv']} and {result.files['parquet']}, plans in {out / 'plans'}")
    return EXIT_OK if result.ok else EXIT_NO


def cmd_infer(args) -> int:
    from .graph.infer import infer_parents_report
    from .io import load_scene, save_scene

    _check_output(args.output, args.scene)
    _check_suffix(args.output, DOCUMENT_SUFFIXES, "a scene")
    if args.snap is not None:
        return _infer_snapped(args)
    from .io.scene import closed_configuration

    g = load_scene(args.scene)
    c = closed_configuration(g)  # where the file's poses are: a drawer's load rests in it in every configuration
    _, _, floating = infer_parents_report(c.nodes, c.pose, {o: None for o in c.nodes}, {o: None for o in c.nodes})
    save_scene(g, args.output)
    for o in g.nodes:
        _out(f"{o}: on {g.parent[o]}:{g.surface[o]}")
    _out(f"scene with parents written to {args.output}")
    if floating:
        from .graph.snap import unassigned_report

        for u in unassigned_report(g, floating):
            _out(str(u))
        _out(f"resting on nothing: {', '.join(floating)} (poses from perception? try --snap 0.005)")
        return EXIT_NO
    return EXIT_OK


def _infer_snapped(args) -> int:
    """``infer --snap TOL``: snap the scene onto its supports, report each correction, write it."""
    from .io import save_scene
    from .rules import check_scene

    g, report = _load_snapped(args.scene, args.snap)
    save_scene(g, args.output)
    for o in g.nodes:
        _out(f"{o}: on {g.parent[o]}:{g.surface[o]}")
    bad = check_scene(g)
    for v in bad:
        _out(str(v))
    _out(f"snapped scene written to {args.output}: {len(report.corrections)} correction(s)")
    if report.unassigned or bad:
        left = [u.object for u in report.unassigned]
        _out(f"still invalid: {len(bad)} violation(s)" + (f"; resting on nothing: {', '.join(left)}" if left else ""))
        return EXIT_NO
    return EXIT_OK


def cmd_import_urdf(args) -> int:
    """``import-urdf URDF -o SCENE``: links to objects, fixed joints to fixtures, doors and drawers to joints."""
    from .io import load_scene, save_scene
    from .io.files import write_document
    from .io.urdf import urdf_scene
    from .rules import check_scene

    _check_output(args.output, args.urdf)
    _check_suffix(args.output, DOCUMENT_SUFFIXES, "a scene")
    out_dir = Path(args.output).resolve().parent
    res = urdf_scene(args.urdf, out_dir=out_dir, movable=args.movable)
    try:
        g = load_scene(res.doc, base_dir=out_dir, file=args.output)
    except InputError as exc:  # what the URDF says breaks formats.md (a flat mesh, say): name the URDF
        raise InputError(f"imports as an invalid scene: {exc}", path="/robot", file=args.urdf) from None
    for note in res.notes:
        _out(f"note: {note}")
    if args.snap is not None:
        from .graph.snap import snap_scene

        report = snap_scene(g, args.snap)
        for line in report.lines():
            _out(f"snap: {line}")
        g = report.scene
        save_scene(g, args.output)
    else:
        write_document(args.output, res.doc)
    for o in g.nodes:
        kind = "movable" if g.nodes[o].movable else "fixture"
        _out(f"{o}: {kind}, on {g.parent[o]}:{g.surface[o]}")
    bad = check_scene(g)
    for v in bad:
        _out(str(v))
    _out(f"scene with {len(g.nodes)} object(s) written to {args.output}" + (": invalid" if bad else ""))
    return EXIT_NO if bad else EXIT_OK


def _movers(args) -> dict:
    m = getattr(args, "movers", None)
    return {} if m is None else {"movers": m}


def cmd_example(args) -> int:
    from .examples import EXAMPLES, get_example
    from .io.files import write_document

    if args.name not in EXAMPLES:
        _err(f"cgplus example: unknown example {args.name!r}; known: {', '.join(EXAMPLES)}")
        return EXIT_BAD
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", path="$", file=args.output)
    try:
        scene, goal = get_example(args.name, n=args.n, seed=args.seed, **_movers(args))
    except ValueError as exc:  # a size the generator does not make (stacking-panda: up to 12 blocks)
        _err(f"cgplus example: {args.name}: {exc}")
        return EXIT_BAD
    out.mkdir(parents=True, exist_ok=True)
    write_document(out / "scene.json", scene)
    write_document(out / "goal.json", goal)
    _out(f"wrote {out / 'scene.json'} and {out / 'goal.json'}")
    return EXIT_OK


def cmd_bench(args) -> int:
    from .bench import run_bench

    if args.csv:
        _check_output(args.csv)
        _check_suffix(args.csv, (".csv",), "a table")
    if args.plot:
        if args.suite not in ("stacking", "scale"):
            raise InputError("--plot draws the stacking and scale benchmarks only", file=args.plot)
        _check_output(args.plot)
        _check_suffix(args.plot, _picture_suffixes(), "a plot")
    if args.baseline != "none" and args.suite == "stacking":
        from ._optional import require

        require("unified_planning", extra="baselines")  # before the runs, not after the first cgplus one
    return run_bench(args)


def cmd_demo(args) -> int:
    from .demo import run_demo

    return run_demo(args.output, seed=args.seed)


def _add_snap_options(s, snapped: bool = False) -> None:
    s.add_argument(
        "--snap",
        type=_snap_tolerance,
        default=None,
        metavar="TOL",
        help="snap perception-grade poses onto their supports first (metres, or e.g. 5mm)",
    )
    if snapped:
        s.add_argument("--snapped", metavar="OUT", help="with --snap: where to write the snapped scene")


EXIT_STATUS = """\
exit status:
  0    success: solved, valid, nothing moved, written
  1    a negative answer: infeasible, timeout or gave up (plan; the plan file is
       still written, with its reason), invalid (check), something moved
       (simulate), an object resting on nothing (infer)
  2    bad input: one line naming the file, the JSON path of the field and what
       is wrong; also an unusable output path or a missing optional dependency
  3    internal error: a bug in cgplus (CGPLUS_DEBUG=1 shows the traceback)
  130  interrupted (Ctrl-C)
"""


class _Help(argparse.RawDescriptionHelpFormatter):
    """Each option's help ends with its default (when it has one); epilogs keep their line breaks."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or any(default is x for x in (None, False, argparse.SUPPRESS))
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


def _examples_epilog() -> str:
    from .examples import EXAMPLES, SUMMARIES

    width = max(len(n) for n in EXAMPLES)
    rows = "\n".join(f"  {n:<{width}}  {SUMMARIES.get(n, '')}".rstrip() for n in EXAMPLES)
    return f"examples:\n{rows}\n\n" + "exit status: 0 written, 2 unknown name or unusable directory\n"


class _ExampleHelp(argparse.Action):
    """``cgplus example --help``: the list of examples is read only when asked for (it imports numpy)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.epilog = _examples_epilog()
        parser.print_help()
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(
        prog="cgplus",
        description="Sequential manipulation planning on a 3D scene graph (contact graph+).",
        epilog=EXIT_STATUS + "\nformats and rules: formats.md; help on one command: cgplus COMMAND --help",
        formatter_class=_Help,
    )
    p.add_argument("--version", action="version", version=f"cgplus {__version__}")
    p.add_argument("-q", "--quiet", action="store_true", dest="quiet_all", help="print nothing but errors")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")

    def command(name: str, help: str, exits: str, **kw) -> argparse.ArgumentParser:
        return sub.add_parser(
            name,
            help=help,
            description=help[0].upper() + help[1:] + ".",
            epilog=textwrap.fill(f"exit status: {exits}", 79, subsequent_indent="  "),
            formatter_class=_Help,
            parents=[common],
            **kw,
        )

    seed_help = "the one source of randomness: the same seed gives the same result"
    s = command(
        "plan",
        "synthesise the goal configuration and the task plan",
        "0 solved, 1 infeasible, timeout or gave up (PLAN still written, with its reason), 2 bad input, 3 internal error",
    )
    s.add_argument("scene", help="scene file (cgplus-scene/1, JSON or YAML)")
    s.add_argument("goal", help="goal file (cgplus-goal/1)")
    s.add_argument("-o", "--output", required=True, metavar="PLAN", help="plan file to write (.json, .yaml or .yml)")
    s.add_argument("--seed", type=_seed, default=0, help=seed_help)
    s.add_argument(
        "--time-limit", type=_seconds, default=60.0, metavar="S", help="seconds for the whole search; inf: no limit"
    )
    s.add_argument(
        "--margin",
        type=_margin,
        default=None,
        metavar="M",
        help=f"stability margin in metres for the placements the planner chooses (default: {HELP_MARGIN:g}, 5 mm)",
    )
    s.add_argument(
        "--execute", metavar="TRAJ", help="also execute the plan with the scene's robot and write its trajectory"
    )
    _add_snap_options(s, snapped=True)
    s.set_defaults(func=cmd_plan)

    s = command(
        "check",
        "check a scene, and a plan against rules R1-R7",
        "0 valid, 1 invalid (each violation printed), 2 bad input",
    )
    s.add_argument("scene", help="scene file (the initial scene of the plan)")
    s.add_argument("--goal", help="goal file: R7 checks the end of the plan (or the scene) against it")
    s.add_argument("--plan", help="plan file to replay against R1-R7 (needs --goal)")
    s.add_argument("--trajectory", help="also check an arm trajectory of the plan (rules M1-M5 of motion.md)")
    _add_snap_options(s)
    s.set_defaults(func=cmd_check)

    s = command(
        "execute",
        "arm trajectories for a plan (the scene's robot; motion.md)",
        "0 every action executed, 1 some action could not be executed (the trajectory says which), 2 bad input",
    )
    s.add_argument("scene", help="scene file with a robot section (the initial scene of the plan)")
    s.add_argument("plan", help="plan file to execute")
    s.add_argument("-o", "--output", required=True, metavar="TRAJ", help="trajectory file (cgplus-trajectory/1)")
    s.add_argument("--gif", metavar="OUT.gif", help="also write an animation of the arm carrying out the plan")
    s.add_argument("--seed", type=_seed, default=0, help=seed_help)
    s.add_argument("--time-limit", type=_seconds, default=60.0, metavar="S", help="seconds; inf: no limit")
    s.set_defaults(func=cmd_execute)

    s = command(
        "simulate",
        "replay a plan in PyBullet and report objects that moved",
        "0 nothing moved, 1 something slid, toppled or fell, 2 bad input",
    )
    s.add_argument("scene", help="scene file (the initial scene of the plan)")
    s.add_argument("plan", help="plan file to replay")
    s.add_argument("--gif", metavar="OUT.gif", help="also write an animation of the replay (GIF)")
    s.add_argument("--trajectory", help="replay the arm along this trajectory (cgplus-trajectory/1)")
    s.set_defaults(func=cmd_simulate)

    s = command(
        "show",
        "draw the contact graph and the scene (or a plan)",
        "0 written, 2 bad input or an output format that cannot be written",
    )
    s.add_argument("input", help="scene or plan file")
    s.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT",
        help="picture to write; its extension picks the format (.png, .jpg, .pdf, .svg, ...)",
    )
    s.add_argument("--scene", help="initial scene, to draw a plan's edits against it")
    s.set_defaults(func=cmd_show)

    s = command(
        "infer",
        "fill in every parent and surface from geometry",
        "0 written, 1 some object rests on nothing, 2 bad input",
    )
    s.add_argument("scene", help="scene file; parent and surface may be missing")
    s.add_argument("-o", "--output", required=True, metavar="OUT", help="scene file to write (.json, .yaml or .yml)")
    _add_snap_options(s)
    s.set_defaults(func=cmd_infer)

    s = command(
        "import-urdf",
        "a robot's or a scene's URDF as a scene: links, fixtures, doors, drawers",
        "0 written and valid, 1 written but invalid (each violation printed), 2 bad input",
    )
    s.add_argument("urdf", help="URDF file")
    s.add_argument("-o", "--output", required=True, metavar="OUT", help="scene file to write (.json, .yaml or .yml)")
    m = s.add_mutually_exclusive_group()
    m.add_argument("--movable", dest="movable", action="store_const", const=True, help="the root link is movable")
    m.add_argument("--fixture", dest="movable", action="store_const", const=False, help="the root link is a fixture")
    _add_snap_options(s)
    s.set_defaults(func=cmd_import_urdf, movable=None)

    s = command(
        "view",
        "the scene, its contact graph and a plan's steps in a web browser (viser)",
        "0 served until Ctrl-C (or screenshot written), 2 bad input",
    )
    s.add_argument("input", help="a scene, or a plan (with --scene for its initial scene)")
    s.add_argument("--scene", help="initial scene of a plan")
    s.add_argument("--goal", help="goal, so that the check includes R7")
    s.add_argument("--trajectory", help="the arm's trajectory (cgplus-trajectory/1)")
    s.add_argument("--port", type=_port, default=8080, help="TCP port; 0: any free port")
    s.add_argument("--host", default="127.0.0.1", help="address to serve on; 0.0.0.0 to serve other machines")
    s.add_argument("--step", type=_seed, default=None, help="plan step shown first (default: 0)")
    s.add_argument("--screenshot", metavar="OUT.png", help="render one view in headless Chromium and exit")
    s.set_defaults(func=cmd_view)

    s = command(
        "batch",
        "plan many problems (a folder or e.g. random:n=12:seeds=0-999) on Ray",
        "0 every problem solved (and checked / simulated when asked), 1 some were not, 2 bad input",
    )
    s.add_argument("problems", help="a folder of scene/goal pairs, or a generator spec such as random:n=12:seeds=0-999")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder (resumed when it holds results)")
    s.add_argument("--workers", type=_positive_int, default=None, help="Ray workers (default: the CPU count)")
    s.add_argument("--address", default=None, help="an existing Ray cluster instead of a local instance")
    s.add_argument("--sequential", action="store_true", help="plan here, one problem after the other, without Ray")
    s.add_argument("--time-limit", type=_seconds, default=60.0, metavar="S", help="seconds per problem; inf: no limit")
    s.add_argument("--seed", type=_seed, default=0, help="planner seed of folder problems")
    s.add_argument("--check", action="store_true", help="check every solved plan (R1-R7)")
    s.add_argument("--simulate", action="store_true", help="simulate every solved plan in PyBullet")
    s.add_argument("--execute", action="store_true", help="also execute with the scene's robot (trajectories/)")
    s.set_defaults(func=cmd_batch)

    s = command(
        "example",
        "write a built-in example as DIR/scene.json and DIR/goal.json",
        "0 written, 2 unknown name or unusable directory",
        add_help=False,
    )
    s.add_argument(
        "-h", "--help", action=_ExampleHelp, help="show this help message, with the list of examples, and exit"
    )
    s.add_argument("name", help="which example (the list: cgplus example --help)")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="directory to write into (created if missing)")
    s.add_argument(
        "--n",
        type=_example_size,
        default=None,
        help="size of a generated example (stacking: plates; random: objects); default: 4",
    )
    s.add_argument("--seed", type=_seed, default=0, help="seed of a generated example")
    s.add_argument(
        "--movers",
        type=_positive_int,
        default=None,
        metavar="K",
        help="random: at most K objects move (default: a few)",
    )
    s.set_defaults(func=cmd_example)

    s = command(
        "bench",
        "benchmarks: stacking scaling, built-in scenarios",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
    )
    s.add_argument(
        "suite",
        choices=["stacking", "scenarios", "blocksworld", "motion", "startup", "scale"],
        help="stacking: N plates into one stack (paper V-A); scenarios: the built-in examples; "
        "startup: whole-process times of --help, check and plan; scale: random scenes of N objects, 3 move; "
        "blocksworld: N cubes on a tight table (cgplus vs Fast Downward); "
        "motion: random reachable tabletop problems executed by a Panda (vs pybullet-planning)",
    )
    s.add_argument(
        "--sizes", type=_sizes, default="2,4,6,8,10", help="sizes N (stacking, blocksworld), comma-separated"
    )
    s.add_argument(
        "--objects",
        type=_object_counts,
        default="100,1000,10000",
        metavar="N,...",
        help="scale: objects of the scenes (random: movable objects; stacking: plates), comma-separated (up to 40000)",
    )
    s.add_argument(
        "--family",
        choices=["random", "stacking"],
        default="random",
        help="scale: random scenes where 3 objects move, or N plates into one stack",
    )
    s.add_argument(
        "--repeats",
        type=_positive_int,
        default=None,
        help="runs per size (or scenario), seeds SEED, SEED+1, ... (scale: the same scene again; default: 10, scale 1)",
    )
    s.add_argument("--seed", type=_seed, default=0, help="first seed")
    s.add_argument("--csv", metavar="OUT.csv", help="write one row per run (CSV)")
    s.add_argument(
        "--plot", metavar="OUT.png", help="write violin plots of the times (stacking; format from the extension)"
    )
    s.add_argument(
        "--baseline",
        default="fast-downward",
        choices=["fast-downward", "none"],
        help="classical planner baseline, or 'none'",
    )
    s.add_argument(
        "--baseline-max-n",
        type=_seed,
        default=None,
        metavar="N",
        help="skip the baseline above this size (default: no limit)",
    )
    s.add_argument(
        "--ablation",
        action="store_true",
        help="also run cgplus-ga: the genetic algorithm from the scene as it is, without the rough goal",
    )
    s.add_argument("--time-limit", type=_seconds, default=120.0, metavar="S", help="seconds per run")
    s.add_argument("--workers", type=_positive_int, default=None, help="run the sweep on a local Ray with N workers")
    s.add_argument("--address", default=None, help="run the sweep on an existing Ray cluster")
    s.add_argument(
        "--previous", metavar="SRC", help="startup, scale: also run the code in this src directory, in the same run"
    )
    s.set_defaults(func=cmd_bench)

    s = command(
        "demo",
        "the wardrobe task end to end: plan, check, simulate, pictures",
        "0 every step succeeded, 1 a step failed",
    )
    s.add_argument("-o", "--output", default="cgplus-demo", metavar="DIR", help="directory to write into")
    s.add_argument("--seed", type=_seed, default=0, help=seed_help)
    s.set_defaults(func=cmd_demo)
    return p


def _preload() -> None:
    """Import the scientific stack with Ctrl-C held back until it is loaded.

    Some libraries swallow a ``KeyboardInterrupt`` raised while they import
    (trimesh wraps optional imports in ``except BaseException``), after which
    a long search would run on; held back, the signal arrives just after.
    """
    mask = getattr(signal, "pthread_sigmask", None)
    old = mask(signal.SIG_BLOCK, {signal.SIGINT}) if mask else None
    try:
        from . import io  # noqa: F401  numpy, scipy, trimesh, coal
    finally:
        if mask:
            mask(signal.SIG_SETMASK, old)


_FAST_EXIT = ("plan", "check", "infer", "example")
"""Commands that, run as the program, end without tearing the heap down (their files are written and synced)."""


def _is_the_program() -> bool:
    """Whether this process is ``cgplus`` itself (the console script or ``python -m cgplus.cli``), not a host."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    return Path(sys.argv[0]).name == "cgplus" or getattr(spec, "name", None) == "cgplus.cli"


def _fast_exit(code: int) -> None:
    """Flush and leave at once: freeing a 10,000-object scene object by object takes longer than planning it."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _run(args) -> int:
    if args.quiet_all or getattr(args, "quiet", False):  # nothing but errors: stdout goes nowhere, stderr stays
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            return int(args.func(args))
    return int(args.func(args))


def main(argv: list[str] | None = None) -> int:
    try:
        # run as the program, the clock started when this module was imported; called in-process, now
        started = _STARTED.pop() if (_STARTED and argv is None) else time.perf_counter()
        args = build_parser().parse_args(argv)
        args.started = started
        if argv is None and _is_the_program():
            # numpy is not loaded yet (_preload does it): one BLAS thread, as cgplus multiplies 4 x 4 matrices;
            # OpenBLAS's helper threads otherwise spin for a third of plan's CPU time on two cores
            if "numpy" not in sys.modules:
                os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
            # a short-lived process of many small objects: young collections a seventieth as often (8-19 % of
            # the CPU time of plan at 10-100 plates); cycles are still collected
            gc.set_threshold(50_000, 20, 100)
        _preload()
        code = _run(args)
        if argv is None and args.command in _FAST_EXIT and _is_the_program():
            _fast_exit(code)
        return code
    except InputError as exc:
        _err(str(exc))
        return EXIT_BAD
    except KeyboardInterrupt:
        _err("cgplus: interrupted")
        return EXIT_INTERRUPTED
    except MissingDependency as exc:  # this command cannot run here: no answer, no traceback
        _err(f"cgplus: {exc}")
        return EXIT_BAD
    except CgplusError as exc:
        _err(f"cgplus: {exc}")
        return EXIT_NO
    except (BrokenPipeError, MemoryError, RecursionError) as exc:
        _err(f"cgplus: {type(exc).__name__}: {exc}")
        return EXIT_BAD
    except OSError as exc:  # e.g. the output cannot be written (disk full, permissions)
        where = f"{exc.filename}: " if exc.filename else ""
        _err(f"cgplus: {where}{exc.strerror or exc}")
        return EXIT_BAD
    except Exception as exc:  # a bug: one line, never a traceback, and never "infeasible"
        if os.environ.get("CGPLUS_DEBUG"):
            raise
        _err(
            f"cgplus: internal error: {type(exc).__name__}: {exc} (a bug in cgplus; CGPLUS_DEBUG=1 shows the traceback)"
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
