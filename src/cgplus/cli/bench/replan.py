"""``cgplus bench replan``: re-planning after a perturbed execution against planning from scratch."""

from __future__ import annotations

from .. import options
from . import add_csv, add_repeats, add_seed, add_time_limit, run_suite


def add_parser(command) -> None:
    s = command(
        "replan",
        "re-plan after a pushed, slid or fallen object or a new box, against planning from scratch (in-process)",
        "0 every re-planned plan passed cgplus check, 1 some did not, 2 bad input",
    )
    s.add_argument("--example", default="stacking", help="the example planned and perturbed (stacking: --sizes)")
    s.add_argument("--sizes", type=options.sizes, default="10", help="sizes N of a generated example")
    s.add_argument(
        "--kinds",
        default="displace,slide,fall,obstacle",
        help="perturbations, comma-separated (cgplus.examples.perturbed)",
    )
    add_repeats(s, 7, "instances per size, seeds SEED, SEED+1, ...")
    add_seed(s)
    add_csv(s)
    add_time_limit(s, 60.0)
    s.set_defaults(func=run_suite, plot=None)
