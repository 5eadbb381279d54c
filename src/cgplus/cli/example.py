"""``cgplus example NAME -o DIR``: a built-in example as DIR/scene.json and DIR/goal.json."""

from __future__ import annotations

import argparse

from . import options
from .output import check_directory, err, out
from .process import EXIT_BAD, EXIT_OK

FAST_EXIT = True


def add_parser(command) -> None:
    s = command(
        "example",
        "write a built-in example as DIR/scene.json and DIR/goal.json",
        "0 written, 2 unknown name or unusable directory",
        add_help=False,
    )
    s.add_argument(
        "-h", "--help", action=_ExampleHelp, help="show this help message, with the list of examples, and exit"
    )
    s.add_argument("name", help="which example (the list: cgplus example --help)")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="directory to write into (created if missing)")
    s.add_argument(
        "--n",
        type=options.example_size,
        default=None,
        help="size of a generated example (stacking: plates; random: objects); default: 4",
    )
    s.add_argument("--seed", type=options.seed, default=0, help="seed of a generated example")
    s.add_argument(
        "--movers",
        type=options.positive_int,
        default=None,
        metavar="K",
        help="random: at most K objects move (default: a few)",
    )
    s.set_defaults(func=run)


def _examples_epilog() -> str:
    from ..examples import EXAMPLES, SUMMARIES

    width = max(len(n) for n in EXAMPLES)
    rows = "\n".join(f"  {n:<{width}}  {SUMMARIES.get(n, '')}".rstrip() for n in EXAMPLES)
    return f"examples:\n{rows}\n\n" + "exit status: 0 written, 2 unknown name or unusable directory\n"


class _ExampleHelp(argparse.Action):
    """``cgplus example --help``: the list of examples is read only when asked for (it imports numpy)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.epilog = _examples_epilog()
        parser.print_help()
        parser.exit()


def run(args) -> int:
    from ..examples import EXAMPLES, get_example
    from ..io.files import write_document

    if args.name not in EXAMPLES:
        err(f"cgplus example: unknown example {args.name!r}; known: {', '.join(EXAMPLES)}")
        return EXIT_BAD
    folder = check_directory(args.output)
    movers = {} if args.movers is None else {"movers": args.movers}
    try:
        scene, goal = get_example(args.name, n=args.n, seed=args.seed, **movers)
    except ValueError as exc:  # a size the generator does not make (stacking-panda: up to 12 blocks)
        err(f"cgplus example: {args.name}: {exc}")
        return EXIT_BAD
    folder.mkdir(parents=True, exist_ok=True)
    write_document(folder / "scene.json", scene)
    write_document(folder / "goal.json", goal)
    out(f"wrote {folder / 'scene.json'} and {folder / 'goal.json'}")
    return EXIT_OK
