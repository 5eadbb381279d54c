"""``cgplus bench stacking``: N plates into one stack (paper V-A), cgplus against a classical planner."""

from __future__ import annotations

from .. import options
from . import add_baseline, add_csv, add_plot, add_previous, add_ray, add_repeats, add_seed, add_time_limit, run_suite


def add_parser(command, name: str = "stacking") -> None:
    s = command(
        name,
        "N plates into one stack (paper V-A): cgplus against Fast Downward",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
    )
    add_generated_flags(s)
    add_plot(s, "violin plots of the times")
    s.set_defaults(func=run)


def add_generated_flags(s) -> None:
    """The flags of the generated families (stacking, blocksworld)."""
    s.add_argument("--sizes", type=options.sizes, default="2,4,6,8,10", help="sizes N, comma-separated")
    add_repeats(s, 10)
    add_seed(s)
    add_csv(s)
    add_baseline(s, ("fast-downward",), "classical planner baseline")
    s.add_argument(
        "--baseline-max-n",
        type=options.seed,
        default=None,
        metavar="N",
        help="skip the baseline above this size (default: no limit)",
    )
    s.add_argument(
        "--ablation",
        action="store_true",
        help="also run cgplus-ga: the genetic algorithm from the scene as it is, without the rough goal",
    )
    add_time_limit(s)
    add_ray(s)
    add_previous(s)


def run(args) -> int:
    if args.previous:
        args.baseline = "none"  # side by side: the two codes only (in-process times)
    if args.baseline != "none":
        from ..._optional import require

        require("unified_planning", extra="baselines")  # before the runs, not after the first cgplus one
    return run_suite(args)
