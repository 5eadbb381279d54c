"""Intermediate poses on a table holding a thousand objects: free space near the object first."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.examples import get_example
from cgplus.io import load_scene
from cgplus.task import intermediate
from cgplus.task.feasibility import PlacementChecker
from cgplus.task.intermediate import find_free_pose


@pytest.fixture(scope="module")
def crowded():
    return load_scene(get_example("random", n=1000, seed=3, movers=1)[0])


def test_a_pose_on_a_crowded_table_is_found_near_the_object_and_passes_the_rules(crowded, monkeypatch):
    g = crowded.copy()
    obj = next(o for o in g.nodes if o.startswith("cylinder"))
    g.detach(obj)
    windows = []
    real = intermediate.free_region

    def spy(*a, window=None, **kw):
        windows.append(window)
        return real(*a, window=window, **kw)

    monkeypatch.setattr(intermediate, "free_region", spy)
    T = find_free_pose(g, obj, "table", "top", rng=0)
    placed = g.copy()
    placed.move_subtree(obj, "table", "top", T)
    assert PlacementChecker().after_place(placed, obj).ok
    first = windows[0]
    assert first is not None  # the table holds a thousand objects: a square around the object, not all of it
    side = first[2] - first[0]
    assert np.linalg.norm(T[:2, 3] - g.pose[obj][:2, 3]) <= side  # found in that square or the next


def test_a_table_with_few_objects_is_searched_whole():
    g = load_scene(get_example("random", n=20, seed=3)[0])
    obj = next(o for o in g.nodes if g.nodes[o].movable)
    assert intermediate._windows(g, obj, "table", "top") == [None]
