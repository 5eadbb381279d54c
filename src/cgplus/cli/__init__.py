"""The ``cgplus`` command line: parses arguments, runs one command, prints, picks the exit status.

One module per command (its arguments and its run): :mod:`.plan`,
:mod:`.replan`, :mod:`.check`, :mod:`.execute`, :mod:`.simulate`, :mod:`.show`, :mod:`.view`,
:mod:`.infer`, :mod:`.import_urdf`, :mod:`.compose`, :mod:`.batch`, :mod:`.example`,
:mod:`.demo`, and :mod:`.bench` (one module per suite). :mod:`.process` holds
the exit statuses, the clock and alarm of ``--time-limit``, signals and the
collector's settings; :mod:`.options` the argument types; :mod:`.output` what
is printed and the checks of output paths.

A command module has ``add_parser(command)``, which declares its arguments
and sets ``func`` to its ``run(args) -> int``; ``FAST_EXIT = True`` when, run
as the program, it may end without tearing the heap down. Modules import
only the standard library at the top, so that ``cgplus --help`` stays fast.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
import time

from . import process

COMMANDS = {
    "plan": "synthesise the goal configuration and the task plan",
    "replan": "re-plan the rest of a plan from the scene as observed after its first K actions",
    "check": "check a scene, and a plan against rules R1-R7",
    "execute": "arm trajectories for a plan with the scene's robot (docs/motion.md)",
    "simulate": "replay a plan in PyBullet and report objects that moved",
    "show": "draw the contact graph and the scene (or a plan)",
    "infer": "fill in every parent and surface from geometry",
    "import_urdf": "a robot's or a scene's URDF as a scene: links, fixtures, doors, drawers",
    "compose": "a scene from assets: URDFs, meshes and primitives at poses or on surfaces (a YAML or JSON recipe)",
    "view": "the scene, its contact graph and a plan's steps in a web browser (viser)",
    "batch": "plan many problems (a folder or e.g. random:n=12:seeds=0-999) on Ray",
    "example": "write a built-in example as DIR/scene.json and DIR/goal.json",
    "bench": "benchmarks: stacking scaling, built-in scenarios, motion, start-up, large scenes",
    "demo": "the wardrobe task end to end: plan, check, simulate, pictures",
}
"""The command modules, in the order of ``cgplus --help``, with the summary that help lists (``import_urdf`` is
the ``import-urdf`` command). A module gives the same summary to its own parser (a test keeps them equal);
the summary is here so that ``cgplus --help`` and ``cgplus plan ...`` import no other command's module."""


def _chosen(argv: list[str] | None) -> str | None:
    """The command ``argv`` names (its first word that is not an option), or ``None``."""
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    return words[0] if words else None


def build_parser(only: str | None = None, *, all_commands: bool = True) -> argparse.ArgumentParser:
    """The ``cgplus`` parser; with ``all_commands=False`` only command ``only`` gets its arguments (the others
    just their name and summary, for the help and the error messages)."""
    from .. import __version__
    from . import options

    p = options.Parser(
        prog="cgplus",
        description="Sequential manipulation planning on a 3D scene graph (contact graph+).",
        epilog=process.EXIT_STATUS
        + "\nfiles, rules and commands: docs/ (formats.md, motion.md, rules.md, cli.md); help on one command: cgplus COMMAND --help",
        formatter_class=options.HelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"cgplus {__version__}")
    p.add_argument("-q", "--quiet", action="store_true", dest="quiet_all", help="print nothing but errors")
    sub = p.add_subparsers(dest="command", required=True, parser_class=options.Parser, metavar="COMMAND")
    command = options.command_factory(sub, options.quiet_parent())

    for module, summary in COMMANDS.items():
        name = module.replace("_", "-")
        if all_commands or name == only:
            importlib.import_module(f"{__name__}.{module}").add_parser(command)
        else:  # a command this run does not use: its name and summary only
            sub.add_parser(name, help=summary, add_help=False)
    return p


def _fast_exit_allowed(args) -> bool:
    module = sys.modules.get(getattr(args.func, "__module__", ""))
    return bool(getattr(module, "FAST_EXIT", False))


def _run(args) -> int:
    if args.quiet_all or getattr(args, "quiet", False):  # nothing but errors: stdout goes nowhere, stderr stays
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            return int(args.func(args))
    return int(args.func(args))


def main(argv: list[str] | None = None) -> int:
    try:
        # run as the program, the clock started with the process; called in-process, now
        started = process.STARTED.pop() if (process.STARTED and argv is None) else time.perf_counter()
        args = build_parser(_chosen(argv), all_commands=False).parse_args(argv)
        args.started = started
        if argv is None and process.is_the_program():
            process.tune_for_the_program()
        process.preload()
        code = _run(args)
        if argv is None and _fast_exit_allowed(args) and process.is_the_program():
            process.fast_exit(code)
        return code
    except (Exception, KeyboardInterrupt) as exc:  # each failure: one line and its exit status
        code = process.exit_status(exc)
        if code is None:
            raise
        return code
