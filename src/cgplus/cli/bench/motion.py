"""``cgplus bench motion``: random reachable tabletop problems executed by a Panda, against pybullet-planning."""

from __future__ import annotations

from .. import options
from . import add_baseline, add_csv, add_repeats, add_seed, add_time_limit, run_suite


def add_parser(command) -> None:
    s = command(
        "motion",
        "random reachable tabletop problems executed by a Panda (vs pybullet-planning)",
        "0 every trajectory passed check --trajectory, 1 some did not, 2 bad input",
    )
    s.add_argument(
        "--sizes",
        type=options.sizes,
        default="10",
        metavar="BLOCKS",
        help="blocks per problem (the first size; 2 actions each)",
    )
    add_repeats(s, 10, "problems, seeds SEED, SEED+1, ...")
    add_seed(s)
    add_csv(s)
    add_baseline(s, ("pybullet-planning",), "motion planner baseline on the same queries")
    add_time_limit(s)
    s.set_defaults(func=run_suite, plot=None)
