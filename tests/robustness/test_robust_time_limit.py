"""``time_limit`` bounds the whole pipeline: TIMEOUT (with a reason) soon after the limit, or SOLVED before it."""

from __future__ import annotations

import time

import pytest

import cgplus
from cgplus import Status

SLACK = 1.0
"""Seconds the pipeline may run past its limit (a generation or a pose attempt in flight)."""


@pytest.fixture(scope="module")
def stacking_50():
    return cgplus.load_example("stacking", n=50)


@pytest.fixture(scope="module")
def stacking_100():
    return cgplus.load_example("stacking", n=100)


@pytest.mark.parametrize("limit", [0.2, 1.0])
def test_time_limit_is_kept(stacking_50, limit):
    scene, goal = stacking_50
    t = time.perf_counter()
    result = cgplus.plan(scene, goal, seed=0, time_limit=limit)
    elapsed = time.perf_counter() - t
    assert elapsed < limit + SLACK, elapsed
    assert result.status in (Status.TIMEOUT, Status.SOLVED)
    if result.status is Status.TIMEOUT:
        assert result.actions == [] and f"{limit:g} s" in result.reason
        assert result.timings["total"] < limit + SLACK


def test_random_problem_time_limit():
    scene, goal = cgplus.load_example("random", n=80, seed=0)
    t = time.perf_counter()
    result = cgplus.plan(scene, goal, seed=0, time_limit=0.5)
    assert time.perf_counter() - t < 0.5 + SLACK
    assert result.status in (Status.TIMEOUT, Status.SOLVED)


def test_time_limit_is_kept_while_the_first_population_is_built(stacking_100):
    scene, goal = stacking_100
    t = time.perf_counter()
    result = cgplus.plan(scene, goal, seed=0, time_limit=0.05)
    assert result.status is Status.TIMEOUT
    assert time.perf_counter() - t < 0.05 + 1.0  # Limits hold within 1 s


def test_solved_within_the_limit_is_not_a_timeout():
    scene, goal = cgplus.load_example("motivation")
    result = cgplus.plan(scene, goal, seed=0, time_limit=30)
    assert result.status is Status.SOLVED and result.timings["total"] < 30
