"""``is_convex_ring``: the shapely-free proof that a file's support polygon is simple, agrees with shapely."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LinearRing, Polygon

from cgplus.geometry.regions import is_convex_ring

coordinate = st.integers(-4, 4).map(lambda v: v * 0.25)
rings = st.lists(st.tuples(coordinate, coordinate), min_size=3, max_size=7)


@settings(max_examples=400, deadline=None)
@given(rings)
def test_a_ring_proven_convex_is_simple_valid_and_convex_for_shapely(pts):
    if is_convex_ring(pts):
        poly = Polygon(pts)
        assert LinearRing(pts).is_simple and poly.is_valid and poly.area > 1e-12
        assert poly.convex_hull.area == pytest.approx(poly.area)


def regular(n, turns=1, r=1.0):
    return [(r * math.cos(2 * math.pi * turns * k / n), r * math.sin(2 * math.pi * turns * k / n)) for k in range(n)]


@pytest.mark.parametrize(
    "pts, expected",
    [
        ([(0, 0), (1, 0), (1, 1), (0, 1)], True),
        ([(0, 0), (0, 1), (1, 1), (1, 0)], True),  # clockwise
        ([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], True),  # closed ring
        (regular(12), True),
        (regular(5, turns=2), False),  # a pentagram: all turns one way, but it winds twice
        ([(0, 0), (1, 0), (0, 1), (1, 1)], False),  # a bow tie
        ([(0, 0), (2, 0), (1, 1), (2, 2), (0, 2)], False),  # concave
        ([(0, 0), (1, 0), (2, 0), (1, 1)], False),  # a straight corner
        ([(0, 0), (1, 0), (1, 0), (1, 1)], False),  # a repeated point
        ([(0, 0), (1, 1), (2, 2)], False),  # on one line
        ([(0, 0), (1e-7, 0), (0, 1e-7)], False),  # area below 1e-12
    ],
)
def test_cases(pts, expected):
    assert is_convex_ring(pts) is expected
