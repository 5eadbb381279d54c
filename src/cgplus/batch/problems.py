"""What a batch plans: problem specs from a folder of scene/goal pairs or from a generator spec.

A generator spec names one of :data:`GENERATORS` and its parameters, separated
by colons; each parameter is one value, a comma list or an inclusive range
``a-b``, and the problems are every combination::

    random:n=12:seeds=0-999        1000 random problems with 12 objects
    stacking:n=2,4,6:seeds=0-9     30 stacking problems
    shuffle:n=6:moves=6:seeds=0-4  5 shuffled rearrangements

A folder holds ``NAME.scene.json`` with ``NAME.goal.json`` side by side, or
sub-folders ``NAME/`` with ``scene.json`` and ``goal.json`` (what ``cgplus
example`` writes); each problem is planned with the batch's ``--seed``.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError

GENERATORS = ("random", "stacking", "shuffle")
"""Generators of src/cgplus/examples usable in a spec."""
PARAMETERS = {"n": "size", "seeds": "seed", "seed": "seed", "moves": "moves"}
"""Spec keys and the problem field each sets."""
DEFAULT_N = {"random": 4, "stacking": 4, "shuffle": 6}

_ID = re.compile(r"[^A-Za-z0-9_.-]+")


@dataclass(frozen=True)
class Problem:
    """One problem of a batch: a generated instance or a scene/goal file pair, and the planner's seed.

    ``id`` is unique within the batch and names its files in the output folder.
    """

    id: str
    seed: int
    generator: str | None = None
    size: int | None = None
    moves: int | None = None
    scene: str | None = None
    goal: str | None = None

    def documents(self) -> tuple[dict | str, dict | str]:
        """Scene and goal: generated documents, or the two file paths."""
        if self.generator is None:
            return self.scene, self.goal
        from ..examples import get_example

        if self.generator == "shuffle":
            from ..examples.rearrange import shuffle_problem

            return shuffle_problem(self.size, self.seed, self.moves)
        return get_example(self.generator, n=self.size, seed=self.seed)


def _values(text: str, key: str, spec: str) -> list[int]:
    """``3``, ``1,2,5`` or ``0-999`` (inclusive), or any comma mix of them, as a list of non-negative integers."""
    out: list[int] = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not m:
            raise InputError(f"{key}={text!r}: expected integers, lists a,b,c or ranges a-b", path="$", file=spec)
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if hi < lo:
            raise InputError(f"{key}={text!r}: the range {lo}-{hi} is empty", path="$", file=spec)
        if len(out) + hi - lo + 1 > MAX_VALUES:
            raise InputError(f"{key}={text!r}: more than {MAX_VALUES} values", path="$", file=spec)
        out.extend(range(lo, hi + 1))
    if key == "n" and max(out) > MAX_SIZE:
        raise InputError(f"{key}={text!r}: sizes go up to {MAX_SIZE}", path="$", file=spec)
    return out


MAX_VALUES = 1_000_000
"""Most values one parameter of a generator spec may list (seeds=0-999999)."""
MAX_SIZE = 500
"""Largest generated problem (as ``cgplus example --n``)."""


def parse_generator(spec: str) -> list[Problem]:
    """The problems of a generator spec such as ``random:n=12:seeds=0-999`` (see the module docstring)."""
    name, *params = spec.split(":")
    if name not in GENERATORS:
        raise InputError(f"unknown generator {name!r}; known: {', '.join(GENERATORS)}", path="$", file=spec)
    fields: dict[str, list[int]] = {"size": [DEFAULT_N[name]], "seed": [0], "moves": [None]}
    for p in params:
        key, eq, value = p.partition("=")
        if not eq or key not in PARAMETERS:
            raise InputError(
                f"expected key=value with a key among {', '.join(PARAMETERS)}, got {p!r}", path="$", file=spec
            )
        if key == "moves" and name != "shuffle":
            raise InputError("moves= is a parameter of the shuffle generator only", path="$", file=spec)
        fields[PARAMETERS[key]] = _values(value, key, spec)
    if 0 in fields["size"]:
        raise InputError("n must be at least 1", path="$", file=spec)
    out = []
    for size, seed, moves in itertools.product(fields["size"], fields["seed"], fields["moves"]):
        pid = f"{name}-n{size}-s{seed}" + ("" if moves is None else f"-m{moves}")
        out.append(Problem(pid, seed, generator=name, size=size, moves=moves))
    return out


def parse_folder(folder: Path, seed: int = 0) -> list[Problem]:
    """The scene/goal pairs of ``folder`` in name order (see the module docstring)."""
    out = []
    for scene in sorted(folder.glob("*.scene.json")):
        goal = scene.with_name(scene.name[: -len(".scene.json")] + ".goal.json")
        if goal.is_file():
            out.append(Problem(_ID.sub("_", scene.name[: -len(".scene.json")]), seed, scene=str(scene), goal=str(goal)))
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        if (sub / "scene.json").is_file() and (sub / "goal.json").is_file():
            out.append(
                Problem(_ID.sub("_", sub.name), seed, scene=str(sub / "scene.json"), goal=str(sub / "goal.json"))
            )
    ids = [p.id for p in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise InputError(f"problem names occur twice: {', '.join(dup)}", path="$", file=str(folder))
    if not out:
        raise InputError("holds no NAME.scene.json + NAME.goal.json pair nor NAME/{scene,goal}.json", path="$",
                         file=str(folder))  # fmt: skip
    return out


def parse_problems(spec: str, seed: int = 0) -> list[Problem]:
    """A folder path or a generator spec, as a list of problems."""
    path = Path(spec)
    if path.is_dir():
        return parse_folder(path, seed)
    if ":" in spec or spec in GENERATORS:
        return parse_generator(spec)
    raise InputError(
        f"is neither a folder nor a generator spec such as random:n=12:seeds=0-999 ({', '.join(GENERATORS)})",
        path="$",
        file=spec,
    )
