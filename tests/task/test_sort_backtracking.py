"""The sort's search keeps one contact graph in a few depths and replays the rest (bounded memory)."""

from __future__ import annotations

import numpy as np

import cgplus
from cgplus.errors import Status
from cgplus.rules import check_plan
from cgplus.task import sort


def _plan(monkeypatch, keep_every: int):
    monkeypatch.setattr(sort, "_KEEP_EVERY", keep_every)
    scene, goal = cgplus.load_example("blocksworld", n=6, seed=0)
    return scene, goal, cgplus.plan(scene, goal, seed=0, time_limit=60)


def test_rebuilt_graphs_backtrack_exactly_as_kept_ones(monkeypatch):
    scene, goal, kept = _plan(monkeypatch, 1)  # every depth keeps its graph: nothing is replayed
    rebuilt = []
    rebuild = sort._Sorter._rebuild
    monkeypatch.setattr(sort._Sorter, "_rebuild", lambda self, frames: rebuilt.append(1) or rebuild(self, frames))
    _, _, replayed = _plan(monkeypatch, 3)
    assert kept.status is Status.SOLVED, kept.reason
    assert len(rebuilt) > 0  # the search backtracked to depths whose graph it had not kept
    assert [str(a) for a in replayed.actions] == [str(a) for a in kept.actions]
    for a, b in zip(kept.actions, replayed.actions):
        if a.pose is not None:
            np.testing.assert_array_equal(a.pose, b.pose)
    assert check_plan(scene, replayed, goal) == []
