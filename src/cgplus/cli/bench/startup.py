"""``cgplus bench startup``: whole-process times of ``--help``, ``check`` and ``plan``."""

from __future__ import annotations

from . import add_csv, add_previous, add_repeats, add_seed, run_suite


def add_parser(command) -> None:
    s = command(
        "startup",
        "whole-process times of --help, check and plan",
        "0 measured, 2 bad input",
    )
    add_repeats(s, 10, "runs of each command")
    add_seed(s)
    add_csv(s)
    add_previous(s)
    s.set_defaults(func=run_suite, plot=None)
