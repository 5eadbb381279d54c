"""Does a convex outline fit a rectangle at some yaw?  Witnesses for the search, proofs for infeasibility.

The bounding box of an outline turned by ``yaw`` has width ``w(yaw) = h(u) +
h(-u)`` with ``h`` the support function of its hull and ``u`` the turned x
axis. ``|dh/dyaw|`` is at most ``R``, the largest distance of a hull vertex
from the reference point, so between samples ``delta`` apart neither side of
the box can shrink by more than ``R * delta``: if every sample misses by more
than that, no yaw fits (a proof). Samples that fit are witnesses,
best slack first. Only ``[0, pi)`` is sampled: a half turn gives the same box
and a quarter turn swaps its sides, which ``[0, pi)`` covers.
"""

from __future__ import annotations

import numpy as np

SAMPLES = 1440


def _next(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, -1, axis=0)`` without its generality: the same values, a tenth of the cost on a few vertices."""
    return np.concatenate((a[1:], a[:1]))


def ccw(P: np.ndarray) -> np.ndarray:
    """The vertices ``P`` (n, 2) of a convex polygon, counter-clockwise."""
    x, y = P[:, 0], P[:, 1]
    area2 = float(np.dot(x, _next(y)) - np.dot(y, _next(x)))
    return P if area2 >= 0 else P[::-1]


def minkowski_sum(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Vertices of the Minkowski sum of two convex polygons given counter-clockwise (n, 2), (m, 2).

    The edges of both, merged by angle from each polygon's lowest vertex, walk
    the boundary of the sum (linear in the vertices, no hull of all pair sums).
    """

    def prep(P):
        i = int(np.lexsort((P[:, 0], P[:, 1]))[0])
        P = np.concatenate((P[i:], P[:i]))
        E = _next(P) - P
        return P[0], E, np.arctan2(E[:, 1], E[:, 0]) % (2 * np.pi)

    a0, EA, angA = prep(A)
    b0, EB, angB = prep(B)
    E = np.concatenate((EA, EB))
    order = np.argsort(np.concatenate((angA, angB)), kind="stable")
    out = np.empty((len(E), 2))
    out[0] = 0.0
    np.cumsum(E[order][:-1], axis=0, out=out[1:])
    return a0 + b0 + out


def _sides(pts: np.ndarray, yaws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(yaws), np.sin(yaws)
    x = pts[:, 0][None] * c[:, None] - pts[:, 1][None] * s[:, None]
    y = pts[:, 0][None] * s[:, None] + pts[:, 1][None] * c[:, None]
    return x.max(axis=1) - x.min(axis=1), y.max(axis=1) - y.min(axis=1)


def _prepared(pts) -> np.ndarray:
    pts = np.asarray(pts, float)[:, :2]
    return pts - pts.mean(axis=0)


_BOXES: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray, float]] = {}
_BOXES_SIZE = 256


def _turned_boxes(pts, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(yaws, widths, depths, R)`` of the outline's bounding box at each sampled yaw, remembered per outline.

    They depend on the outline alone, not on the box it must fit: one object's face is asked about
    every container (structure synthesis, pose synthesis, the proofs), so it is computed once.
    """
    raw = np.asarray(pts, float)[:, :2]
    key = (raw.shape, raw.tobytes(), samples)
    hit = _BOXES.get(key)
    if hit is None:
        p = _prepared(raw)
        yaws = np.linspace(0.0, np.pi, samples, endpoint=False)
        w, d = _sides(p, yaws)
        for a in (yaws, w, d):
            a.flags.writeable = False  # shared by every caller
        hit = (yaws, w, d, float(np.linalg.norm(p, axis=1).max(initial=0.0)))
        if len(_BOXES) >= _BOXES_SIZE:
            del _BOXES[next(iter(_BOXES))]  # the oldest
        _BOXES[key] = hit
    return hit


def fitting_yaws(pts, width: float, depth: float, samples: int = SAMPLES) -> np.ndarray:
    """Yaws at which the outline ``pts`` (n, 2) fits a ``width`` x ``depth`` axis-aligned box, most room first."""
    yaws, w, d, _ = _turned_boxes(pts, samples)
    slack = np.minimum(width - w, depth - d)
    ok = np.flatnonzero(slack >= 0)
    return yaws[ok[np.argsort(-slack[ok], kind="stable")]]


def cannot_fit(pts, width: float, depth: float, samples: int = SAMPLES) -> bool:
    """Proof that the outline ``pts`` fits a ``width`` x ``depth`` rectangle at no yaw (``False``: it may fit)."""
    _, w, d, R = _turned_boxes(pts, samples)
    delta = np.pi / samples
    slack = R * delta  # how much a side can shrink within half a sample spacing either way
    return bool(np.all((w - slack > width) | (d - slack > depth)))
