"""Large scenes where a few objects move: the work follows what moves, the plans stay valid.

The timing itself is measured by ``cgplus bench scale`` (BENCHMARKS.md); here
the invariants: only what the goal touches is searched, what stays put keeps
its very pose, every returned plan passes the check, and a short time limit
gives a ``timeout`` plan file in time whatever the scene's size.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from cgplus.errors import Status
from cgplus.examples import get_example
from cgplus.goal.problem import FREE_ALL, SynthesisProblem, free_objects
from cgplus.graph import ROOT
from cgplus.graph.contact_graph import changed_objects
from cgplus.io import load_goal, load_scene
from cgplus.io.files import write_document
from cgplus.pipeline import plan
from cgplus.rules import check_plan


@pytest.fixture(scope="module")
def thousand():
    scene, goal = get_example("random", n=1000, seed=2, movers=3)
    g = load_scene(scene)
    return g, load_goal(goal, g)


def test_only_what_the_goal_touches_is_searched(thousand):
    g, goal = thousand
    free = free_objects(g, goal)
    named = {x for r in goal.relations for x in (r.object, r.target) if x != ROOT and g.nodes[x].movable}
    assert named <= set(free)
    inside = {o for c in goal.status for o in g.descendants(c) if g.nodes[o].movable}
    assert inside <= set(free)  # what a container the goal opens or closes holds may have to make room
    assert len(free) < 40 < FREE_ALL < sum(n.movable for n in g.nodes.values())
    sp = SynthesisProblem.build(g, goal)
    assert sp.movable == free
    described = {o for o, _ in sp.fp_area}
    assert described <= set(free)  # resting faces of the others were never asked for
    assert sp.slots_of("table", None) == ["top"] and all(sp.slots_of(o, None) for o in list(g.nodes)[-5:])


def test_a_thousand_objects_three_move_plan_is_valid(thousand):
    g, goal = thousand
    r = plan(g, goal, seed=0, time_limit=60)
    assert r.status is Status.SOLVED, r.reason
    assert check_plan(g, r, goal) == []
    moved = {a.object for a in r.actions if a.type == "place"}
    free = set(free_objects(g, goal))
    assert moved <= free
    # everything else is untouched: the goal scene shares its very pose arrays with the initial one
    assert set(changed_objects(g, r.goal_scene)) <= {d for o in free for d in g.subtree(o)}


def test_small_scenes_search_every_movable_object():
    scene, goal = get_example("random", n=40, seed=1)
    g = load_scene(scene)
    assert free_objects(g, load_goal(goal, g)) == [o for o, n in g.nodes.items() if n.movable]


@pytest.fixture(scope="module")
def ten_thousand(tmp_path_factory):
    d = tmp_path_factory.mktemp("ten-thousand")
    scene, goal = get_example("random", n=10_000, seed=0, movers=3)
    write_document(d / "scene.json", scene)
    write_document(d / "goal.json", goal)
    return d


@pytest.mark.slow
@pytest.mark.parametrize("limit", [2.0, 5.0])
def test_a_short_time_limit_on_ten_thousand_objects_answers_in_time(ten_thousand, tmp_path, limit):
    d = ten_thousand
    out = tmp_path / "plan.json"
    t0 = time.perf_counter()
    argv = ["plan", d / "scene.json", d / "goal.json", "-o", out, "--time-limit", str(limit), "-q"]
    r = subprocess.run(
        [sys.executable, "-m", "cgplus.cli", *map(str, argv)], capture_output=True, text=True, timeout=120
    )
    wall = time.perf_counter() - t0
    assert r.returncode in (0, 1), r.stderr
    doc = json.loads(out.read_text())
    assert wall < limit + 10.0  # generous: the machine is shared; BENCHMARKS.md has the measured figures
    if r.returncode == 1:
        assert doc["status"] == "timeout" and f"time limit of {limit:g} s" in doc["reason"]
    else:
        assert doc["status"] == "solved"


def test_onto_a_table_holding_a_thousand_objects_packs_a_window_near_the_children(thousand, monkeypatch):
    # the objects the goal put in containers come back onto the crowded table: the packing looks at a
    # square around where they are, not at the thousand outlines on the table
    from cgplus.goal import poses
    from cgplus.problem import Goal, Relation, RelationKind

    g, goal = thousand
    there = plan(g, goal, seed=0, time_limit=60)
    assert there.solved
    g1 = there.goal_scene
    back = Goal(tuple(Relation(r.object, RelationKind.ON, "table") for r in goal.relations))
    windows = []
    real = poses.SurfaceProblem.__init__

    def spy(self, *a, window=None, **kw):
        windows.append(window)
        real(self, *a, window=window, **kw)

    monkeypatch.setattr(poses.SurfaceProblem, "__init__", spy)
    r = plan(g1, back, seed=0, time_limit=60)
    assert r.status is Status.SOLVED, r.reason
    assert check_plan(g1, r, back) == []
    assert any(w is not None for w in windows)
    table = g1.nodes["table"].surface("top").region.polygon
    assert all(w is None or w.area < table.area / 4 for w in windows)


def test_what_stands_on_a_target_is_free_to_make_room(thousand):
    from cgplus.problem import Goal, Relation, RelationKind

    g, goal = thousand
    r = plan(g, goal, seed=0, time_limit=60)
    g1 = r.goal_scene
    on = next(rel for rel in goal.relations if rel.kind == RelationKind.ON)
    other = next(o for o in g1.nodes if g1.nodes[o].movable and g1.parent[o] == "table" and o != on.target)
    free = free_objects(g1, Goal((Relation(other, RelationKind.ON, on.target),)))
    assert {other, on.target, on.object} <= set(free) and len(free) < 10
