"""The ``cgplus`` command line: parses arguments, calls the API, prints, picks the exit status.

Exit statuses follow formats.md: 0 success, 1 a negative answer (invalid,
infeasible, something moved), 2 bad input (one line naming the file, the
JSON path and the problem), 130 interrupted.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

from .errors import CgplusError, InputError, Status

EXIT_OK, EXIT_NO, EXIT_BAD, EXIT_INTERRUPTED = 0, 1, 2, 130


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


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if math.isnan(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return x


def _doc_format(path: str) -> str:
    from .io.files import read_document

    return str(read_document(path).get("format", ""))


# -- commands -------------------------------------------------------------------
def cmd_plan(args) -> int:
    from .io import load_goal, load_scene, save_plan
    from .pipeline import plan

    _check_output(args.output, args.scene, args.goal)
    time_limit = None if math.isinf(args.time_limit) else args.time_limit
    try:
        scene = load_scene(args.scene)
        goal = load_goal(args.goal, scene)
        with _Progress(enabled=sys.stderr.isatty() and not args.quiet) as prog:
            try:
                result = plan(scene, goal, seed=args.seed, time_limit=time_limit, progress=prog.update)
            except InputError as exc:  # the initial scene breaks R4-R6: name its file
                raise exc.with_file(args.scene) from None
        save_plan(result, args.output)  # atomic: interrupted, it leaves the old file as it was
    except KeyboardInterrupt:
        _err(f"cgplus: interrupted; {args.output} was not written")
        return EXIT_INTERRUPTED
    _print_plan(result)
    _out(f"plan written to {args.output}")
    return EXIT_OK if result.status is Status.SOLVED else EXIT_NO


def _print_plan(result) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(highlight=False)
    if result.status is not Status.SOLVED:
        console.print(f"{result.status.value}: {result.reason}")
    else:
        table = Table(title=f"plan: {len(result.actions)} actions", show_lines=False)
        table.add_column("#", justify="right")
        table.add_column("action")
        for i, a in enumerate(result.actions):
            table.add_row(str(i), str(a))
        console.print(table)
    t = result.timings
    console.print("timings: " + ", ".join(f"{k} {v:.3f} s" for k, v in t.items()))


class _Progress:
    """A rich progress line on a terminal; silent in pipes and tests."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self._p = None

    def __enter__(self):
        if self.enabled:
            from rich.console import Console
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            # on stderr, the terminal that enabled it; stdout stays clean for the plan summary
            self._p = Progress(
                SpinnerColumn(),
                TextColumn("{task.description}"),
                TimeElapsedColumn(),
                transient=True,
                console=Console(stderr=True),
            )
            self._p.__enter__()
            self._task = self._p.add_task("goal synthesis", total=None)
        return self

    def update(self, phase: str, step: int, value: float) -> None:
        if self._p is not None:
            self._p.update(self._task, description=f"{phase}: generation {step}, best fitness cost {value:.3f}")

    def __exit__(self, *exc):
        if self._p is not None:
            self._p.__exit__(*exc)
        return False


def cmd_check(args) -> int:
    from .io import load_goal, load_plan, load_scene
    from .rules import check_plan, check_scene

    scene = load_scene(args.scene)
    if args.plan and not args.goal:
        raise InputError("--plan needs --goal (R7 checks the plan against the goal)", path="$")
    goal = load_goal(args.goal, scene) if args.goal else None
    if args.plan:
        plan = load_plan(args.plan, scene)
        violations = check_plan(scene, plan, goal)
        what = f"plan {args.plan} ({len(plan.actions)} actions, status {plan.status.value})"
    else:
        violations = check_scene(scene)
        if goal is not None:
            violations += [v for v in check_plan(scene, _empty_plan(), goal, check_initial=False)]
        what = f"scene {args.scene}"
    for v in violations:
        _out(str(v))
    if violations:
        _out(f"{what}: invalid, {len(violations)} violation(s)")
        return EXIT_NO
    _out(f"{what}: valid")
    return EXIT_OK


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
    try:
        report = simulate(scene, plan, gif=args.gif)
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


def cmd_show(args) -> int:
    from .io import load_plan, load_scene
    from .viz import show_plan, show_scene

    _check_output(args.output, args.input, args.scene or "")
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


def cmd_infer(args) -> int:
    from .graph.infer import infer_parents_report
    from .io import load_scene, save_scene

    _check_output(args.output, args.scene)
    from .io.scene import closed_configuration

    g = load_scene(args.scene)
    c = closed_configuration(g)  # where the file's poses are: a drawer's load rests in it in every configuration
    _, _, floating = infer_parents_report(c.nodes, c.pose, {o: None for o in c.nodes}, {o: None for o in c.nodes})
    save_scene(g, args.output)
    for o in g.nodes:
        _out(f"{o}: on {g.parent[o]}:{g.surface[o]}")
    _out(f"scene with parents written to {args.output}")
    if floating:
        _out(f"resting on nothing: {', '.join(floating)}")
        return EXIT_NO
    return EXIT_OK


def cmd_example(args) -> int:
    from .examples import EXAMPLES, get_example
    from .io.files import write_document

    if args.name not in EXAMPLES:
        _err(f"cgplus example: unknown example {args.name!r}; known: {', '.join(EXAMPLES)}")
        return EXIT_BAD
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", path="$", file=args.output)
    scene, goal = get_example(args.name, n=args.n, seed=args.seed)
    out.mkdir(parents=True, exist_ok=True)
    write_document(out / "scene.json", scene)
    write_document(out / "goal.json", goal)
    _out(f"wrote {out / 'scene.json'} and {out / 'goal.json'}")
    return EXIT_OK


def cmd_bench(args) -> int:
    from .bench import run_bench

    return run_bench(args)


def cmd_demo(args) -> int:
    from .demo import run_demo

    return run_demo(args.output, seed=args.seed)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="cgplus", description="Sequential manipulation planning on a 3D scene graph (contact graph+).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("plan", help="synthesise the goal configuration and the task plan")
    s.add_argument("scene"), s.add_argument("goal")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--seed", type=_seed, default=0)
    s.add_argument("--time-limit", type=_seconds, default=60.0, help="seconds (inf: no limit)")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress display")
    s.set_defaults(func=cmd_plan)

    s = sub.add_parser("check", help="check a scene, and a plan against rules R1-R7")
    s.add_argument("scene")
    s.add_argument("--goal"), s.add_argument("--plan")
    s.set_defaults(func=cmd_check)

    s = sub.add_parser("simulate", help="replay a plan in PyBullet and report objects that moved")
    s.add_argument("scene"), s.add_argument("plan")
    s.add_argument("--gif", help="write an animation of the plan")
    s.set_defaults(func=cmd_simulate)

    s = sub.add_parser("show", help="draw the contact graph and the scene (or a plan)")
    s.add_argument("input")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--scene", help="initial scene, to draw a plan's edits against it")
    s.set_defaults(func=cmd_show)

    s = sub.add_parser("infer", help="fill in every parent and surface from geometry")
    s.add_argument("scene")
    s.add_argument("-o", "--output", required=True)
    s.set_defaults(func=cmd_infer)

    s = sub.add_parser("example", help="write a built-in example as DIR/scene.json and DIR/goal.json")
    s.add_argument("name")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--n", type=_positive_int, default=None)
    s.add_argument("--seed", type=_seed, default=0)
    s.set_defaults(func=cmd_example)

    s = sub.add_parser("bench", help="benchmarks: stacking scaling, built-in scenarios")
    s.add_argument("suite", choices=["stacking", "scenarios"])
    s.add_argument("--sizes", default="2,4,6,8,10")
    s.add_argument("--repeats", type=_positive_int, default=10)
    s.add_argument("--seed", type=_seed, default=0)
    s.add_argument("--csv"), s.add_argument("--plot")
    s.add_argument(
        "--baseline",
        default="fast-downward",
        choices=["fast-downward", "none"],
        help="classical planner baseline, or 'none'",
    )
    s.add_argument("--baseline-max-n", type=int, default=None, help="skip the baseline above this size")
    s.add_argument(
        "--ablation",
        action="store_true",
        help="also run cgplus-ga: the genetic algorithm from the scene as it is, without the rough goal",
    )
    s.add_argument("--time-limit", type=_seconds, default=120.0)
    s.set_defaults(func=cmd_bench)

    s = sub.add_parser("demo", help="the wardrobe task end to end: plan, check, simulate, pictures")
    s.add_argument("-o", "--output", default="cgplus-demo")
    s.add_argument("--seed", type=_seed, default=0)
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


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        _preload()
        return int(args.func(args))
    except InputError as exc:
        _err(str(exc))
        return EXIT_BAD
    except KeyboardInterrupt:
        _err("cgplus: interrupted")
        return EXIT_INTERRUPTED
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


if __name__ == "__main__":
    sys.exit(main())
