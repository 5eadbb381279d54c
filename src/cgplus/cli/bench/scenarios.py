"""``cgplus bench scenarios``: the built-in examples, each planned and checked."""

from __future__ import annotations

from . import add_csv, add_previous, add_ray, add_repeats, add_seed, add_time_limit, run_suite


def add_parser(command) -> None:
    s = command(
        "scenarios",
        "the built-in examples, each planned and checked",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
    )
    add_repeats(s, 10, "runs per scenario, seeds SEED, SEED+1, ...")
    add_seed(s)
    add_csv(s)
    add_time_limit(s)
    add_ray(s)
    add_previous(s)
    s.add_argument(
        "--examples",
        metavar="NAMES",
        default=None,
        help="comma-separated examples, or all (default: the four scenarios)",
    )
    s.set_defaults(func=run_suite, plot=None)
