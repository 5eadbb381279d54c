"""Tight tables (issue 20, item 5): IPC-2000-style blocksworld with room for about half the blocks.

Every instance is solvable by construction (:func:`cgplus.examples.blocksworld.ipc_like`): it must be solved,
with a plan the rules accept, and never answered infeasible. The timing target (60 s up to 17 blocks) lives in
BENCHMARKS.md, not here.
"""

from __future__ import annotations

import pytest

import cgplus
from cgplus import load_goal, load_scene
from cgplus.errors import Status
from cgplus.examples.blocksworld import blocksworld, ipc_like, parse_ipc
from cgplus.rules import check_plan, check_scene


def _solve(docs, time_limit=120):
    scene = load_scene(docs[0])
    goal = load_goal(docs[1], scene)
    assert check_scene(scene) == []
    plan = cgplus.plan(scene, goal, seed=0, time_limit=time_limit)
    assert plan.status is not Status.INFEASIBLE, plan.reason  # solvable by construction: never a "proof"
    assert plan.status is Status.SOLVED, plan.reason
    assert check_plan(scene, plan, goal) == []
    return plan


def test_ipc_towers_become_scenes_and_goals():
    text = """(define (problem BLOCKS-4-0) (:domain BLOCKS) (:objects D B A C)
      (:INIT (CLEAR C) (CLEAR A) (CLEAR B) (CLEAR D) (ONTABLE C) (ONTABLE A) (ONTABLE B) (ONTABLE D) (HANDEMPTY))
      (:goal (AND (ON D C) (ON C B) (ON B A))))"""
    initial, goal = parse_ipc(text)
    assert sorted(map(tuple, initial)) == [("a",), ("b",), ("c",), ("d",)]
    assert goal == [["a", "b", "c", "d"]]
    scene, goal_doc = blocksworld(initial=initial, goal=goal, goal_on_table=False)
    assert len([o for o in scene["objects"] if o["class"] == "block"]) == 4
    assert {(r["object"], r["on"]) for r in goal_doc["relations"]} == {("b", "a"), ("c", "b"), ("d", "c")}
    _solve((scene, goal_doc))


def test_ipc_text_that_is_not_a_tower_is_refused():
    with pytest.raises(ValueError, match="tower"):
        parse_ipc("(:init (on a b) (on c b)) (:goal (and))")
    with pytest.raises(ValueError):
        blocksworld(initial=[["a"], ["a"]])


@pytest.mark.parametrize("n,seed", [(4, 0), (5, 1), (6, 2), (7, 3)])
def test_small_ipc_like_instances_are_solved(n, seed):
    _solve(ipc_like(n, seed))


@pytest.mark.parametrize("n,seed", [(5, 0), (6, 1)])
def test_small_full_tables_with_bottoms_on_the_table_are_solved(n, seed):
    _solve(ipc_like(n, seed, goal_on_table=True))


@pytest.mark.slow
@pytest.mark.parametrize("n", range(8, 18))
@pytest.mark.parametrize("goal_on_table", [False, True])
def test_ipc_like_instances_up_to_17_blocks_are_solved(n, goal_on_table):
    _solve(ipc_like(n, 100 + n, goal_on_table=goal_on_table))


@pytest.mark.parametrize(
    "extra, proof",
    [
        ([{"object": "b1", "on": "b2"}, {"object": "b2", "on": "b1"}], "proof (cycle)"),
        ([{"object": "b1", "on": "b2"}, {"object": "b1", "on": "b3"}], "proof (goal)"),
        (
            [{"object": "b1", "in": "b2"}, {"object": "b2", "in": "b3"}, {"object": "b3", "above": "b1"}],
            "proof (cycle)",
        ),
    ],
)
def test_impossible_stacking_goals_are_proven(extra, proof):
    scene_doc, _ = ipc_like(6, 3)
    scene = load_scene(scene_doc)
    goal = load_goal({"format": "cgplus-goal/1", "relations": extra}, scene)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=30)
    assert plan.status is Status.INFEASIBLE and plan.reason.startswith(proof), plan.reason
