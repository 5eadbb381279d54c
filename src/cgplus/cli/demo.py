"""``cgplus demo``: the wardrobe task end to end (plan, check, simulate, pictures)."""

from __future__ import annotations

from . import options


def add_parser(command) -> None:
    s = command(
        "demo",
        "the wardrobe task end to end: plan, check, simulate, pictures",
        "0 every step succeeded, 1 a step failed",
    )
    s.add_argument("-o", "--output", default="cgplus-demo", metavar="DIR", help="directory to write into")
    s.add_argument("--seed", type=options.seed, default=0, help=options.SEED_HELP)
    s.set_defaults(func=run)


def run(args) -> int:
    from ..demo import run_demo

    return run_demo(args.output, seed=args.seed)
