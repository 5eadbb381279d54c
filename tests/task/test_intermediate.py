"""Intermediate poses on the swap surface."""

from __future__ import annotations

import numpy as np
import pytest
import task_scenes as S

from cgplus.rules import penetrations, stability_violation
from cgplus.task import NoFreePose, find_free_pose
from cgplus.task.intermediate import current_face


def test_free_pose_is_stable_collision_free_and_keeps_the_resting_face():
    g0, gg, _ = S.reorient()
    g = gg.copy()  # P stands on its end; put it back down on the table somewhere free
    g.detach("P")
    face = current_face(g, "P")
    assert np.allclose(face.down, [-1, 0, 0])
    T = find_free_pose(g, "P", "table", "top", rng=3)
    g.move_subtree("P", "table", "top", T)
    assert stability_violation(g, "P") is None and stability_violation(g, "C") is None
    assert penetrations(g, g.subtree("P")) == []
    assert np.allclose(T[:3, :3] @ face.down, [0, 0, -1])


def test_free_pose_avoids_boxes_and_is_seeded():
    g0, _, _ = S.two_boxes()
    g = g0.copy()
    g.detach("b")
    avoid = np.array([[[-0.6, -0.4, 0.0], [0.0, 0.4, 2.0]]])  # the left half of the table
    T1 = find_free_pose(g, "b", "table", "top", rng=1, avoid=avoid)
    T2 = find_free_pose(g, "b", "table", "top", rng=1, avoid=avoid)
    np.testing.assert_array_equal(T1, T2)
    assert T1[0, 3] > 0.0


def test_no_free_pose_on_a_full_surface():
    g0, _, _ = S.two_boxes()
    g = g0.copy()
    g.detach("b")
    everywhere = np.array([[[-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]]])
    with pytest.raises(NoFreePose, match="no free pose for b on table:top"):
        find_free_pose(g, "b", "table", "top", rng=0, tries=50, avoid=everywhere)


def test_full_support_keeps_the_base_on_the_surface():
    g0, _, _ = S.counterweight()
    g = g0.copy()
    g.detach("B")  # B with C on it, in the hand
    # B overhangs the small pedestal wherever it stands: only a partly supported pose exists
    T = find_free_pose(g, "B", "pedestal", "top", rng=0, tries=400)
    g.move_subtree("B", "pedestal", "top", T)
    assert stability_violation(g, "B") is None
    g.detach("B")
    with pytest.raises(NoFreePose):
        find_free_pose(g, "B", "pedestal", "top", rng=0, tries=400, full_support=True)
    for seed in range(5):
        T = find_free_pose(g, "B", "table", "top", rng=seed, full_support=True)
        trial = g.copy()
        trial.move_subtree("B", "table", "top", T)
        lo, hi = trial.world_aabb("B")
        assert np.all(np.abs(lo[:2]) <= [0.6, 0.4]) and np.all(np.abs(hi[:2]) <= [0.6, 0.4])
