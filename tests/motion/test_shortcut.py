"""Shortcuts and edge checks of the joint-space planner: the same answers for fewer collision checks."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.motion.planning import _coarse_first, _edge_free, shortcut
from cgplus.tolerances import discretise


@pytest.mark.parametrize("k", [1, 2, 3, 5, 8, 9, 100, 257])
def test_coarse_first_is_a_permutation(k):
    assert sorted(_coarse_first(k)) == list(range(k))


def _wall(counter):
    """Valid unless joint 0 is in (0.4, 0.6) with joint 1 below 0.5: a wall across the straight line from 0 to 1."""

    def valid(q):
        counter[0] += 1
        return not (0.4 < q[0] < 0.6 and q[1] < 0.5)

    return valid


def test_edge_check_gives_the_same_answer_and_refuses_early():
    n = [0]
    valid = _wall(n)
    a, b = np.zeros(7), np.r_[1.0, np.zeros(6)]
    assert not _edge_free(a, b, valid, 0.01)
    assert n[0] < 10  # the middle is among the first checked
    n[0] = 0
    c = np.r_[0.3, np.zeros(6)]
    assert _edge_free(a, c, valid, 0.01)
    assert n[0] == len(discretise(np.array([a, c]), 0.01)[0]) - 1  # a free edge: every configuration


def test_a_blocked_pair_is_not_checked_again():
    """A three-waypoint detour around the wall: its one shortcut is blocked, and checked once, not on every try."""
    n = [0]
    valid = _wall(n)
    path = np.array([np.zeros(7), np.r_[0.5, 1.0, np.zeros(5)], np.r_[1.0, np.zeros(6)]])
    out = shortcut(path, valid, np.random.default_rng(0), tries=60, step=0.01)
    assert len(out) == 3
    assert n[0] < 20
