"""The argument types and shared options of the commands: each bad value is a one-line usage error, exit 2."""

from __future__ import annotations

import argparse
import math
import textwrap

from ..errors import InputError
from .process import EXIT_BAD


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for every other bad input
        self.exit(EXIT_BAD, f"{self.prog}: error: {message}\n")


class UsageError(InputError):
    """Options that do not go together: printed as argparse prints a usage error (``cgplus CMD: error: ...``),
    exit 2; no file or JSON path, since no file is at fault."""

    def __init__(self, command: str, message: str):
        self.command = command
        super().__init__(message)

    def __str__(self) -> str:
        return f"cgplus {self.command}: error: {self.message}"


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Each option's help ends with its default (when it has one); epilogs keep their line breaks."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or any(default is x for x in (None, False, argparse.SUPPRESS))
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


def command_factory(sub, common):
    """``command(name, help, exits, **kw)``: a sub-command of ``sub`` with its description and exit statuses."""

    def command(name: str, help: str, exits: str, **kw) -> argparse.ArgumentParser:
        kw.setdefault("parents", [common])
        return sub.add_parser(
            name,
            help=help,
            description=help[0].upper() + help[1:] + ".",
            epilog=textwrap.fill(f"exit status: {exits}", 79, subsequent_indent="  "),
            formatter_class=HelpFormatter,
            **kw,
        )

    return command


def quiet_parent() -> argparse.ArgumentParser:
    """The options every command has: ``-q``."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    return common


def int_at_least(minimum: int, what: str):
    """An argparse type: an integer >= ``minimum``, else a one-line usage error."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = None
        if n is None or n < minimum:
            raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}")
        return n

    return parse


positive_int = int_at_least(1, "positive")
seed = int_at_least(0, "non-negative")

SEED_HELP = "the one source of randomness: the same seed gives the same result"


def port(text: str) -> int:
    n = seed(text)
    if n > 65535:
        raise argparse.ArgumentTypeError(f"expected a TCP port from 0 to 65535, got {text!r}")
    return n


MAX_SIZE = 500
"""Largest generated example (plates, objects): stacking N has N (N - 1) / 2 goal relations."""


MAX_EXAMPLE_SIZE = 40_000
"""Largest ``cgplus example --n``: the random generator's cap (each generator refuses what it cannot make in one
line: stacking stops at 10,000 plates, whose goal is a chain beyond 100)."""


def example_size(text: str) -> int:
    n = positive_int(text)
    if n > MAX_EXAMPLE_SIZE:
        raise argparse.ArgumentTypeError(f"expected a size from 1 to {MAX_EXAMPLE_SIZE}, got {text!r}")
    return n


def size(text: str) -> int:
    n = positive_int(text)
    if n > MAX_SIZE:
        raise argparse.ArgumentTypeError(f"expected a size from 1 to {MAX_SIZE}, got {text!r}")
    return n


def object_counts(text: str) -> list[int]:
    """``100,1000``: scene sizes of ``bench scale``, each from 1 to the random generator's cap."""
    from ..examples.random_scenes import MAX_SIZE as MAX_OBJECTS

    try:
        out = [int(t) for t in text.split(",")]
    except ValueError:
        out = []
    if not out or not all(1 <= n <= MAX_OBJECTS for n in out):
        raise argparse.ArgumentTypeError(f"expected comma-separated counts from 1 to {MAX_OBJECTS}, got {text!r}")
    return out


def sizes(text: str) -> list[int]:
    """``2,4,6``: comma-separated sizes, each from 1 to :data:`MAX_SIZE`."""
    parts = [t.strip() for t in text.split(",")]
    if not any(parts):
        raise argparse.ArgumentTypeError(f"expected comma-separated sizes such as 2,4,6, got {text!r}")
    out = []
    for t in parts:
        if not t:
            continue
        try:
            out.append(size(t))
        except argparse.ArgumentTypeError:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated sizes from 1 to {MAX_SIZE} such as 2,4,6, got {text!r} ({t!r})"
            ) from None
    return out


HELP_MARGIN = 0.005
"""``cgplus.goal.DEFAULT_MARGIN`` as the help shows it (importing the planner would slow ``--help``; a test keeps them equal)."""


def margin(text: str) -> float:
    """A stability margin in metres, 0 to 0.1."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0.0 <= v <= 0.1:  # also refuses nan
        raise argparse.ArgumentTypeError(f"must be between 0 and 0.1 m, got {text}")
    return v


def seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if math.isnan(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return x


def point3(text: str) -> tuple[float, float, float]:
    """``X,Y,Z``: a finite point in metres."""
    try:
        xyz = tuple(float(t) for t in text.split(","))
    except ValueError:
        xyz = ()
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z in metres, got {text!r}")
    return xyz


def time_limit(args) -> float | None:
    """``--time-limit`` as the API takes it: ``None`` for ``inf``."""
    return None if math.isinf(args.time_limit) else args.time_limit


def snap_tolerance(text: str) -> float:
    """``--snap TOL``: metres (``0.005``) or millimetres with a suffix (``5mm``)."""
    t = text.strip().lower()
    scale = 1e-3 if t.endswith("mm") else 1.0
    try:
        x = float(t[:-2] if t.endswith("mm") else t.removesuffix("m")) * scale
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a tolerance in metres (0.005) or mm (5mm), got {text!r}") from None
    if not (math.isfinite(x) and 0 < x <= 0.05):
        raise argparse.ArgumentTypeError(f"expected a tolerance between 0 and 5 cm (0.005 or 5mm), got {text!r}")
    return x


def add_snap_options(s, snapped: bool = False) -> None:
    s.add_argument(
        "--snap",
        type=snap_tolerance,
        default=None,
        metavar="TOL",
        help="snap perception-grade poses onto their supports first (metres, or e.g. 5mm)",
    )
    if snapped:
        s.add_argument("--snapped", metavar="OUT", help="with --snap: where to write the snapped scene")
