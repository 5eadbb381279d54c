"""Work counters: how much each phase of the planner did, counted, not timed.

A plan's ``stats`` carry deterministic counts per phase (the same for a
seed on any machine, however loaded): structure synthesis's generations and
fitness evaluations, pose synthesis's attempts, optimiser iterations,
packing samples, inner-fit and no-fit polygons and narrow-phase collision queries, the task planner's sort
expansions, sorts and repairs. :data:`PROBLEMS` is a fixed set of problems;
``tests/data/work_counters.json`` holds their counts, and a test fails when
a change makes any count exceed the table by more than its tolerance, so
doubling the work fails CI on a fast machine as on a slow one. Times stay
with ``cgplus bench ... --previous``.

Regenerate the table after a change that is meant to change the work::

    python -m cgplus.bench.work --write tests/data/work_counters.json
"""

from __future__ import annotations

import argparse
import json
import sys

COUNTERS: dict[str, tuple[str, ...]] = {
    "structure": ("generations", "evaluations"),
    "poses": ("pose_attempts", "pose_iterations", "pose_samples", "pose_polygons", "collision_queries"),
    "planning": ("nodes_expanded", "sorts", "repairs"),
}
"""The counters of each phase, as keys of a plan's ``stats``."""

TOLERANCE = 1.5
"""A count may grow to this many times the table's before the test fails."""
SLACK = 3
"""... plus this much, so that a count of 1 may become 4 (small counts move by whole steps)."""

PROBLEMS: tuple[tuple[str, int | None, int], ...] = (
    *(("stacking", n, s) for n in (4, 10) for s in range(3)),
    ("stacking", 30, 0),
    ("blocksworld", 4, 0),
    *((name, None, s) for name in ("wardrobe", "two-boxes-cabinet", "motivation", "four-objects") for s in range(2)),
    ("door-blocked", None, 0),
    ("random", None, 0),
    ("tabletop-panda", None, 0),
)
"""``(example, size or None, seed)``: the problems whose work is counted."""


def problem_name(example: str, n: int | None, seed: int) -> str:
    return f"{example} n={n} seed={seed}" if n is not None else f"{example} seed={seed}"


def counters(stats: dict) -> dict[str, int]:
    """The work counters of a plan's ``stats``, flat (missing ones 0)."""
    return {c: int(stats.get(c, 0) or 0) for cs in COUNTERS.values() for c in cs}


def measure(problems=PROBLEMS, time_limit: float = 120.0) -> dict[str, dict]:
    """Plan each problem: ``{name: {"status": ..., counter: count, ...}}``."""
    from .. import load_example
    from ..pipeline import plan

    out = {}
    for example, n, seed in problems:
        scene, goal = load_example(example, n=n, seed=seed) if n is not None else load_example(example)
        result = plan(scene, goal, seed=seed, time_limit=time_limit)
        out[problem_name(example, n, seed)] = {"status": str(result.status), **counters(result.stats)}
    return out


def exceeded(table: dict, now: dict, tolerance: float = TOLERANCE, slack: int = SLACK) -> list[str]:
    """What grew past the table: one line per counter of a problem that exceeds ``tolerance`` x its count + ``slack``.

    A problem whose status changed is a line too.
    """
    bad = []
    for name, ref in table.items():
        got = now.get(name)
        if got is None:
            bad.append(f"{name}: not measured")
            continue
        if got.get("status") != ref.get("status"):
            bad.append(f"{name}: status {got.get('status')}, was {ref.get('status')}")
        for c, v in ref.items():
            if c == "status":
                continue
            limit = tolerance * v + slack
            if got.get(c, 0) > limit:
                bad.append(f"{name}: {c} {got.get(c)} > {limit:g} ({tolerance:g} x {v} + {slack})")
    return bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cgplus.bench.work", description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", metavar="TABLE.json", help="write the counts of this code as the new table")
    ap.add_argument("--check", metavar="TABLE.json", help="compare the counts of this code with the table")
    args = ap.parse_args(argv)
    now = measure()
    if args.write:
        head = {"tolerance": TOLERANCE, "slack": SLACK, "counters": COUNTERS}
        rows = ",\n".join(f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in now.items())
        text = json.dumps(head)[:-1] + ', "problems": {\n' + rows + "\n}}\n"  # one line per problem
        json.loads(text)
        with open(args.write, "w", encoding="utf-8") as f:
            f.write(text)
        print(f"{len(now)} problems written to {args.write}")
    if args.check:
        with open(args.check, encoding="utf-8") as f:
            table = json.load(f)["problems"]
        bad = exceeded(table, now)
        for line in bad:
            print(line)
        return 1 if bad else 0
    if not args.write:
        json.dump(now, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
