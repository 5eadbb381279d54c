"""``cgplus batch PROBLEMS -o DIR``: plan every problem of a folder or a generator spec, on Ray (or here)."""

from __future__ import annotations

import os
import sys

from . import options
from .output import check_directory, err, out
from .process import EXIT_INTERRUPTED, EXIT_NO, EXIT_OK


def add_parser(command) -> None:
    s = command(
        "batch",
        "plan many problems (a folder or e.g. random:n=12:seeds=0-999) on Ray",
        "0 every problem solved (and checked / simulated when asked), 1 some were not, 2 bad input",
    )
    s.add_argument("problems", help="a folder of scene/goal pairs, or a generator spec such as random:n=12:seeds=0-999")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder (resumed when it holds results)")
    s.add_argument("--workers", type=options.positive_int, default=None, help="Ray workers (default: the CPU count)")
    s.add_argument("--address", default=None, help="an existing Ray cluster instead of a local instance")
    s.add_argument("--sequential", action="store_true", help="plan here, one problem after the other, without Ray")
    s.add_argument(
        "--time-limit", type=options.seconds, default=60.0, metavar="S", help="seconds per problem; inf: no limit"
    )
    s.add_argument("--seed", type=options.seed, default=0, help="planner seed of folder problems")
    s.add_argument("--check", action="store_true", help="check every solved plan (R1-R7)")
    s.add_argument("--simulate", action="store_true", help="simulate every solved plan in PyBullet")
    s.add_argument("--execute", action="store_true", help="also execute with the scene's robot (trajectories/)")
    s.set_defaults(func=run)


def run(args) -> int:
    from rich.console import Console

    from ..batch import parse_problems, run_batch, summary_table

    problems = parse_problems(args.problems, seed=args.seed)
    folder = check_directory(args.output)
    workers = None if args.sequential else (args.workers or os.cpu_count() or 1)
    try:
        result = run_batch(problems, folder, workers=workers, address=args.address, time_limit=options.time_limit(args),
                           check=args.check, simulate=args.simulate, execute=args.execute,
                           progress=not (args.quiet or args.quiet_all))  # fmt: skip
    except KeyboardInterrupt:
        err(f"cgplus: interrupted; the rows done are in {folder / 'results.csv'}: run again to resume")
        return EXIT_INTERRUPTED
    if result.others:
        err(
            f"cgplus batch: warning: {folder} also holds the results of {result.others} problem(s) not in "
            f"{args.problems}; they are kept in {result.files['csv'].name} after this run's rows"
        )
    Console(highlight=False, width=None if sys.stdout.isatty() else 120).print(
        summary_table(result, f"batch {args.problems}")
    )
    out(f"results written to {result.files['csv']} and {result.files['parquet']}, plans in {folder / 'plans'}")
    return EXIT_OK if result.ok else EXIT_NO
