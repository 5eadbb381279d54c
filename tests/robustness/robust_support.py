"""Shared pieces of the robustness tests: solved example problems, JSON mutations, CLI runs."""

from __future__ import annotations

import contextlib
import copy
import functools
import io
import json
from dataclasses import dataclass
from pathlib import Path

from hypothesis import strategies as st

import cgplus
from cgplus import cli
from cgplus.examples import get_example
from cgplus.io import load_goal, load_scene, plan_to_doc

FUZZED = ("motivation", "four-objects", "wardrobe", "door-blocked")
"""Examples whose documents are mutated: containers with a status, auto surfaces and cones, nesting."""


@functools.cache
def _solved(name: str) -> tuple[str, str, str]:
    scene_doc, goal_doc = get_example(name)
    scene = load_scene(scene_doc)
    result = cgplus.plan(scene, load_goal(goal_doc, scene), seed=0, time_limit=60)
    assert result.status is cgplus.Status.SOLVED, (name, result.reason)
    return json.dumps(scene_doc), json.dumps(goal_doc), json.dumps(plan_to_doc(result))


def documents(name: str) -> tuple[dict, dict, dict]:
    """Fresh scene, goal and solved plan documents of example ``name``."""
    return tuple(json.loads(t) for t in _solved(name))


# -- mutations at random JSON paths ----------------------------------------------------------

JSON_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**20), max_value=10**20)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([0, -1, 0.0, -0.0, 1e308, -1e308, 5e-324, 1e-12, 1e9])
    | st.text(max_size=8)
    | st.sampled_from(["scene", "table", "top", "inside", "box", "auto", "opened", "closed", "0:+z", "pick", "place"])
)
JSON_VALUES = st.recursive(
    JSON_SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


def json_paths(doc) -> list[tuple]:
    """Every path (tuple of keys and indices) to a value below the root of ``doc``."""
    out: list[tuple] = []

    def walk(node, prefix):
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for k, v in items:
            out.append((*prefix, k))
            walk(v, (*prefix, k))

    walk(doc, ())
    return out


def _at(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def ids_of(scene_doc: dict) -> list[str]:
    objs = scene_doc.get("objects", []) if isinstance(scene_doc, dict) else []
    return [o["id"] for o in objs if isinstance(o, dict) and isinstance(o.get("id"), str)]


@st.composite
def mutated(draw, doc: dict, ids: list[str], max_edits: int = 3):
    """``doc`` after 1..max_edits random edits: replace a value, delete a key or item, duplicate a list
    item, or change a string (an id, a parent, a surface name) to another id."""
    doc = copy.deepcopy(doc)
    for _ in range(draw(st.integers(1, max_edits))):
        paths = json_paths(doc)
        op = draw(st.sampled_from(["replace", "delete", "duplicate", "rename"]))
        if op == "duplicate":
            paths = [p for p in paths if isinstance(_at(doc, p[:-1]), list)]
        elif op == "rename":
            paths = [p for p in paths if isinstance(_at(doc, p), str)]
        if not paths:
            continue
        path = draw(st.sampled_from(paths))
        parent, key = _at(doc, path[:-1]), path[-1]
        if op == "replace":
            parent[key] = draw(JSON_VALUES)
        elif op == "delete":
            del parent[key]
        elif op == "duplicate":
            parent.insert(key, copy.deepcopy(parent[key]))
        else:
            parent[key] = draw(st.sampled_from([*ids, "scene", "ghost", "", "a b"]))
    return doc


def write(path: Path, doc) -> Path:
    path.write_text(json.dumps(doc, allow_nan=True), encoding="utf-8")
    return path


# -- in-process command line ------------------------------------------------------------------


@dataclass
class Run:
    rc: int
    out: str
    err: str


def cgplus_cli(*argv) -> Run:
    """``cgplus ARGV`` in this process; exceptions other than argparse's exit propagate."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main([str(a) for a in argv])
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 2
    return Run(rc, out.getvalue(), err.getvalue())


def assert_well_behaved(r: Run) -> None:
    """An exit status of the contract; bad input is one line on stderr; never a traceback."""
    assert r.rc in (0, 1, 2), r
    assert "Traceback" not in r.err and "Traceback" not in r.out, r.err
    lines = [line for line in r.err.splitlines() if line.strip()]
    if r.rc == 2:
        assert len(lines) == 1, r.err
        assert "$" in lines[0], lines[0]  # a JSON path
    else:
        assert lines == [], r.err
