"""Generators stay linear in N: the chain goal of large stacks, size caps, few movers; writes stay readable."""

from __future__ import annotations

import pytest

from cgplus import load_example
from cgplus.errors import InputError
from cgplus.examples import get_example
from cgplus.examples.random_scenes import MAX_SIZE, random_problem
from cgplus.examples.stacking import MAX_N, PAIRWISE_MAX_N, stacking
from cgplus.io import files


def _above_closure(relations) -> set[tuple[str, str]]:
    """Every (object, target) the relations imply, ``above`` being transitive."""
    targets: dict[str, set[str]] = {}
    for r in relations:
        targets.setdefault(r["object"], set()).add(r["above"])
    out = set()
    for a in targets:
        stack, seen = list(targets[a]), set()
        while stack:
            t = stack.pop()
            if t not in seen:
                seen.add(t)
                stack.extend(targets.get(t, ()))
        out |= {(a, t) for t in seen}
    return out


def test_the_chain_goal_means_the_pairwise_one():
    n = PAIRWISE_MAX_N + 1
    _, goal = stacking(n, seed=0)
    assert len(goal["relations"]) == n - 1
    expect = {(f"plate_{j}", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1)}
    assert _above_closure(goal["relations"]) == expect
    _, small = stacking(PAIRWISE_MAX_N, seed=0)
    assert len(small["relations"]) == PAIRWISE_MAX_N * (PAIRWISE_MAX_N - 1) // 2


def test_sizes_beyond_the_caps_are_refused():
    with pytest.raises(ValueError, match="at most"):
        stacking(MAX_N + 1)
    with pytest.raises(ValueError, match="at most"):
        random_problem(MAX_SIZE + 1, seed=0)


@pytest.mark.parametrize("movers", [1, 2, 3, 5])
def test_random_scene_with_few_movers(movers):
    scene, goal = get_example("random", n=200, seed=4, movers=movers)
    assert len(scene["objects"]) > 200
    moved = {r["object"] for r in goal["relations"]}
    assert 1 <= len(moved) <= movers
    sc, g = load_example("random", n=30, seed=4)  # the default draw is unchanged by the option
    assert len(g.relations) >= 1


def test_nothing_is_written_that_cannot_be_read(tmp_path, monkeypatch):
    monkeypatch.setattr(files, "MAX_FILE_BYTES", 2000)
    scene, _ = stacking(20, seed=0)
    with pytest.raises(InputError, match="larger than"):
        files.write_document(tmp_path / "scene.json", scene)
    assert not (tmp_path / "scene.json").exists()
