"""Randomised validation: hundreds of seeded solvable problems, every plan checked by rules R1-R7.

Two generators: roomy random problems (``random``) and hard shuffles
(:mod:`cgplus.examples.rearrange`: stacks taken apart, nested closed
containers, another arrangement as the goal). Both are solvable by
construction, so every one must be solved.
"""

from __future__ import annotations

import numpy as np
import pytest

import cgplus
from cgplus.errors import Status
from cgplus.examples.rearrange import shuffle_problem
from cgplus.io import load_goal, load_scene
from cgplus.rules import check_plan, check_scene


def _problem(kind: str, size: int, seed: int):
    if kind == "random":
        return cgplus.load_example("random", n=size, seed=seed)
    scene_doc, goal_doc = shuffle_problem(size, seed)
    scene = load_scene(scene_doc)
    return scene, load_goal(goal_doc, scene)


def _cases(count: int, offset: int = 0):
    out = []
    for i in range(offset, offset + count):
        kind = "random" if i % 2 else "shuffle"
        size = 2 + (i * 7) % (12 if kind == "shuffle" else 19)
        out.append((kind, size, i))
    return out


def _solve_and_check(kind, size, seed, determinism=False):
    scene, goal = _problem(kind, size, seed)
    assert check_scene(scene) == [], "the generator made an invalid scene"
    plan = cgplus.plan(scene, goal, seed=seed, time_limit=60)
    assert plan.status is Status.SOLVED, (kind, size, seed, plan.reason)
    assert check_plan(scene, plan, goal) == [], (kind, size, seed)
    if determinism:
        again = cgplus.plan(scene, goal, seed=seed, time_limit=60)
        assert [str(a) for a in again.actions] == [str(a) for a in plan.actions]
        for a, b in zip(plan.actions, again.actions):
            if a.pose is not None:
                np.testing.assert_array_equal(a.pose, b.pose)


@pytest.mark.parametrize("kind,size,seed", _cases(30))
def test_random_problems_fast_subset(kind, size, seed):
    _solve_and_check(kind, size, seed, determinism=seed % 10 == 0)


@pytest.mark.slow
@pytest.mark.parametrize("kind,size,seed", _cases(290, offset=30))
def test_random_problems(kind, size, seed):
    _solve_and_check(kind, size, seed, determinism=seed % 25 == 0)
