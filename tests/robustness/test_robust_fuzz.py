"""Fuzzing the loaders, ``cgplus check`` and ``cgplus plan`` with mutated documents.

Valid scene, goal and plan documents (the built-in examples and plans that
:func:`cgplus.plan` made for them) are mutated at random JSON paths. Whatever
the mutation, the command line must answer with a status of the contract (0,
1, 2), one line on stderr for bad input, no exception, in bounded time.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from robust_support import FUZZED, assert_well_behaved, cgplus_cli, documents, ids_of, mutated, write

from cgplus.io import load_scene, scene_to_doc
from cgplus.rules import check_scene

FAST = settings(
    max_examples=40,
    deadline=60_000,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
# every run shares two cores with the rest of the suite: one example of ~0.1 s was seen to take 11 s, a simulate
# of a mutated plan 18 s; the deadline only has to tell a hang from a slow machine
THOROUGH = settings(FAST, max_examples=400)
THOROUGH_PLANNING = settings(FAST, max_examples=150)  # each may plan for its 0.5 s time limit


def _verdict(g) -> list[tuple[str, tuple[str, ...]]]:
    return sorted((v.rule, v.objects) for v in check_scene(g))


def _scene_case(data, name):
    scene, goal, plan = documents(name)
    return data.draw(mutated(scene, ids_of(scene)), label="scene"), goal, plan


def _fuzz_scene(data):
    name = data.draw(st.sampled_from(FUZZED), label="example")
    scene, goal, plan = _scene_case(data, name)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        s, g, p = write(d / "scene.json", scene), write(d / "goal.json", goal), write(d / "plan.json", plan)
        r = cgplus_cli("check", s)
        assert_well_behaved(r)
        event(f"check scene: exit {r.rc}")
        assert_well_behaved(cgplus_cli("check", s, "--goal", g, "--plan", p))
        if r.rc in (0, 1):
            # a loadable scene survives the save/load round trip with the same verdict
            g0 = load_scene(s)
            assert (r.rc == 0) == (not check_scene(g0))
            again = scene_to_doc(g0, base_dir=d)
            g1 = load_scene(write(d / "again.json", again))
            assert _verdict(g1) == _verdict(g0)
            assert {o: (g1.parent[o], g1.surface[o]) for o in g1.nodes} == {
                o: (g0.parent[o], g0.surface[o]) for o in g0.nodes
            }


def _fuzz_goal(data, plan_too: bool):
    name = data.draw(st.sampled_from(FUZZED), label="example")
    scene, goal, _ = documents(name)
    goal = data.draw(mutated(goal, ids_of(scene)), label="goal")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        s, g = write(d / "scene.json", scene), write(d / "goal.json", goal)
        r = cgplus_cli("check", s, "--goal", g)
        assert_well_behaved(r)
        event(f"check goal: exit {r.rc}")
        if plan_too:
            out = d / "plan.json"
            p = cgplus_cli("plan", s, g, "-o", out, "--time-limit", 0.5)
            assert_well_behaved(p)
            event(f"plan: exit {p.rc}")
            assert (p.rc == 2) == (r.rc == 2)  # plan and check agree on what is bad input
            assert out.exists() == (p.rc != 2)
            if p.rc == 0:  # a solved plan for a mutated goal passes check
                assert cgplus_cli("check", s, "--goal", g, "--plan", out).rc == 0


def _fuzz_plan(data):
    name = data.draw(st.sampled_from(FUZZED), label="example")
    scene, goal, plan = documents(name)
    plan = data.draw(mutated(plan, ids_of(scene)), label="plan")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        s, g, p = write(d / "scene.json", scene), write(d / "goal.json", goal), write(d / "plan.json", plan)
        r = cgplus_cli("check", s, "--goal", g, "--plan", p)
        assert_well_behaved(r)
        event(f"check plan: exit {r.rc}")
        # "cannot place on": onto its own subtree, which hangs simulate (see test_cli_infer_show_simulate.py)
        if r.rc != 2 and "cannot place on" not in r.out and data.draw(st.booleans(), label="simulate"):
            assert_well_behaved(cgplus_cli("simulate", s, p))


@FAST
@given(st.data())
def test_fuzz_scene(data):
    _fuzz_scene(data)


@FAST
@given(st.data())
def test_fuzz_goal_check_and_plan(data):
    _fuzz_goal(data, plan_too=True)


@FAST
@given(st.data())
def test_fuzz_plan(data):
    _fuzz_plan(data)


@pytest.mark.slow
@THOROUGH
@given(st.data())
def test_fuzz_scene_thorough(data):
    _fuzz_scene(data)


@pytest.mark.slow
@THOROUGH_PLANNING
@given(st.data())
def test_fuzz_goal_thorough(data):
    _fuzz_goal(data, plan_too=True)


@pytest.mark.slow
@THOROUGH
@given(st.data())
def test_fuzz_plan_thorough(data):
    _fuzz_plan(data)


# -- numbers at and beyond their physical range ------------------------------------------------

EXTREMES = st.sampled_from(
    [0, -0.0, 5e-324, 1e-300, 1e-12, 1e-4, 1e3, 1e4, 1.0001e4, 1e9, 1e300, 1e308, -1e308, float("nan"), float("inf")]
)


def _numbers(doc) -> list[tuple]:
    from robust_support import json_paths

    def at(path):
        node = doc
        for k in path:
            node = node[k]
        return node

    return [p for p in json_paths(doc) if isinstance(at(p), (int, float)) and not isinstance(at(p), bool)]


def _fuzz_numbers(data):
    import copy

    name = data.draw(st.sampled_from(FUZZED), label="example")
    scene, goal, plan = documents(name)
    scene = copy.deepcopy(scene)
    for _ in range(data.draw(st.integers(1, 2), label="edits")):
        path = data.draw(st.sampled_from(_numbers(scene)), label="field")
        node = scene
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = data.draw(EXTREMES, label="value")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        s, g = write(d / "scene.json", scene), write(d / "goal.json", goal)
        r = cgplus_cli("check", s)  # in-process: a numpy RuntimeWarning is an error here
        assert_well_behaved(r)
        event(f"check: exit {r.rc}")
        assert_well_behaved(cgplus_cli("infer", s, "-o", d / "inferred.json"))
        if r.rc != 2 and data.draw(st.booleans(), label="plan"):
            assert_well_behaved(cgplus_cli("plan", s, g, "-o", d / "plan.json", "--time-limit", 0.5))


@FAST
@given(st.data())
def test_fuzz_numbers_at_the_edges_of_their_range(data):
    _fuzz_numbers(data)


@pytest.mark.slow
@THOROUGH_PLANNING
@given(st.data())
def test_fuzz_numbers_thorough(data):
    _fuzz_numbers(data)
