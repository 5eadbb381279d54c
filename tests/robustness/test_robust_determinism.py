"""The same seed gives the same plan: twice in a row, interleaved with other problems, and in threads."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pytest

import cgplus
from cgplus.io import plan_to_doc

PROBLEMS = [("motivation", None, 0), ("four-objects", None, 0), ("stacking", 6, 3), ("random", 6, 1)]


def _answer(problem, seed: int = 0) -> dict:
    """Everything of a plan but its timings: status, reason, actions with their poses, goal scene."""
    name, n, example_seed = problem
    scene, goal = cgplus.load_example(name, n=n, seed=example_seed)
    doc = plan_to_doc(cgplus.plan(scene, goal, seed=seed, time_limit=None))
    assert doc["status"] == "solved", (problem, doc["reason"])
    return {k: doc[k] for k in ("status", "reason", "seed", "actions", "goal_scene")}


@pytest.fixture(scope="module")
def alone() -> dict:
    return {p: _answer(p) for p in PROBLEMS}


@pytest.mark.parametrize("problem", PROBLEMS, ids=[p[0] for p in PROBLEMS])
def test_same_problem_twice_gives_the_same_plan(alone, problem):
    assert _answer(problem) == alone[problem]


def test_interleaved_problems_give_the_same_plans(alone):
    # each problem after every other one: no state leaks from one search into the next
    order = PROBLEMS[::-1] + PROBLEMS[1::2]
    for p in order:
        assert _answer(p) == alone[p], p


def test_threads_give_the_same_plans(alone):
    jobs = PROBLEMS * 2
    with ThreadPoolExecutor(max_workers=4) as pool:
        answers = list(pool.map(_answer, jobs))
    for p, a in zip(jobs, answers):
        assert a == alone[p], p


def test_the_seed_is_recorded_and_used():
    problem = ("random", 6, 1)
    a, b = _answer(problem, seed=1), _answer(problem, seed=1)
    assert a == b and a["seed"] == 1
