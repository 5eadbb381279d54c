"""``cgplus bench scale``: whole ``cgplus plan`` processes on scenes of N objects (random: 3 move; or stacks)."""

from __future__ import annotations

from .. import options
from . import add_csv, add_plot, add_previous, add_repeats, add_seed, add_time_limit, run_suite


def add_parser(command) -> None:
    s = command(
        "scale",
        "random scenes of N objects where 3 move (or N plates into one stack), whole processes",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
    )
    s.add_argument(
        "--objects",
        type=options.object_counts,
        default="100,1000,10000",
        metavar="N,...",
        help="objects of the scenes (random: movable objects; stacking: plates), comma-separated (up to 40000)",
    )
    s.add_argument(
        "--family",
        choices=["random", "stacking"],
        default="random",
        help="random scenes where 3 objects move, or N plates into one stack",
    )
    add_repeats(s, 1, "runs per size (the same scene again)")
    add_seed(s)
    add_csv(s)
    add_plot(s, "the times and memory against the size")
    add_time_limit(s)
    add_previous(s)
    s.set_defaults(func=run_suite)
