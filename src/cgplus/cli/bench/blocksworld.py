"""``cgplus bench blocksworld``: N cubes on a tight table, cgplus against Fast Downward."""

from __future__ import annotations

from . import run_suite
from .stacking import add_generated_flags


def add_parser(command) -> None:
    s = command(
        "blocksworld",
        "N cubes on a tight table: cgplus against Fast Downward",
        "0 every cgplus plan passed cgplus check, 1 some did not, 2 bad input",
    )
    add_generated_flags(s)
    s.set_defaults(func=run_suite, plot=None)
