"""``cgplus bench SUITE``: one sub-command per benchmark, each with its own flags (one module each).

Every suite prints a summary and, with ``--csv``, writes one row per run;
the commands that regenerate the figures of BENCHMARKS.md are listed there.
"""

from __future__ import annotations

import importlib

from .. import options
from ..output import check_output, check_suffix, picture_suffixes

SUITES = ("stacking", "scenarios", "blocksworld", "motion", "startup", "scale", "replan")
"""The sub-commands of ``cgplus bench``, in the order of ``cgplus bench --help``; each is a module here."""


def add_parser(command) -> None:
    s = command(
        "bench",
        "benchmarks: stacking scaling, built-in scenarios, motion, start-up, large scenes",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
        parents=[],  # -q belongs to each suite (a sub-command's defaults would override it here)
    )
    sub = s.add_subparsers(
        dest="suite", required=True, parser_class=options.Parser, metavar="SUITE", help="the benchmark to run"
    )
    suite = options.command_factory(sub, options.quiet_parent())
    for name in SUITES:
        importlib.import_module(f"{__name__}.{name}").add_parser(suite)


# -- the flags the suites share ----------------------------------------------------
def add_repeats(s, default: int, what: str = "runs per size, seeds SEED, SEED+1, ...") -> None:
    s.add_argument("--repeats", type=options.positive_int, default=default, help=what)


def add_seed(s) -> None:
    s.add_argument("--seed", type=options.seed, default=0, help="first seed")


def add_csv(s) -> None:
    s.add_argument("--csv", metavar="OUT.csv", help="write one row per run (CSV)")


def add_time_limit(s, default: float = 120.0) -> None:
    s.add_argument("--time-limit", type=options.seconds, default=default, metavar="S", help="seconds per run")


def add_ray(s) -> None:
    s.add_argument(
        "--workers", type=options.positive_int, default=None, help="run the sweep on a local Ray with N workers"
    )
    s.add_argument("--address", default=None, help="run the sweep on an existing Ray cluster")


def add_previous(s) -> None:
    s.add_argument("--previous", metavar="SRC", help="also run the code in this src directory, in the same run")


def add_plot(s, what: str) -> None:
    s.add_argument("--plot", metavar="OUT.png", help=f"write {what} (format from the extension)")


def add_baseline(s, choices: tuple[str, ...], what: str) -> None:
    s.add_argument("--baseline", default=choices[0], choices=[*choices, "none"], help=f"{what}, or 'none'")


def run_suite(args) -> int:
    """Check the output paths before any run, then run the suite."""
    from ...bench import run_bench

    if getattr(args, "csv", None):
        check_output(args.csv)
        check_suffix(args.csv, (".csv",), "a table")
    if getattr(args, "plot", None):
        check_output(args.plot)
        check_suffix(args.plot, picture_suffixes(), "a plot")
    return run_bench(args)
