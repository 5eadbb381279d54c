"""Free boxes in the upright asset frame (z up, gravity -z): behind a closed door, inside a drawer.

Every box here is axis-aligned in the asset frame, whatever the joint and link
frames of the URDF (PartNet-Mobility and SAPIEN write theirs y-up): the
floor of an interior is the face gravity presses things onto.
"""

from __future__ import annotations

import itertools

import numpy as np

MIN_INTERIOR = 0.02
"""A box narrower than this (m) in any direction is not an interior."""
INSET = 0.002
"""An interior keeps this far (m) from its walls and ceiling (the floor is where things rest)."""
_EPS = 1e-4


def _overlapping(obstacles: np.ndarray, b: np.ndarray, skip_axis=None) -> np.ndarray:
    m = np.ones(len(obstacles), bool)
    for ax in range(3):
        if ax == skip_axis:
            continue
        m &= (obstacles[:, 0, ax] < b[1, ax] - _EPS) & (obstacles[:, 1, ax] > b[0, ax] + _EPS)
    return m


def grow(
    seed: np.ndarray, obstacles: np.ndarray, bound: np.ndarray, order=(2, 0, 1)
) -> tuple[np.ndarray, np.ndarray] | None:
    """The box grown from ``seed`` (2, 3) face by face until it meets ``obstacles`` (n, 2, 3), within ``bound``.

    Returns the box and which of its faces ``(2, 3)`` (min/max by axis)
    stopped at an obstacle rather than at ``bound``; None when the seed
    overlaps an obstacle.
    """
    box = seed.copy()
    if len(obstacles) and _overlapping(obstacles, box).any():
        return None
    blocked = np.zeros((2, 3), bool)
    for _ in range(2):
        for ax in order:
            m = _overlapping(obstacles, box, skip_axis=ax)
            above = m & (obstacles[:, 0, ax] >= box[1, ax] - _EPS)
            below = m & (obstacles[:, 1, ax] <= box[0, ax] + _EPS)
            hi = min([bound[1, ax], *obstacles[above, 0, ax]])
            lo = max([bound[0, ax], *obstacles[below, 1, ax]])
            blocked[1, ax] = bool(above.any()) and float(obstacles[above, 0, ax].min()) <= bound[1, ax] + _EPS
            blocked[0, ax] = bool(below.any()) and float(obstacles[below, 1, ax].max()) >= bound[0, ax] - _EPS
            box[1, ax], box[0, ax] = hi, lo
    return box, blocked


_GRID = 12
_LEVEL = 0.002
"""Floor heights within this (m) of each other are one level."""


def _floor_heights(box: np.ndarray, obstacles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The top of what lies under ``box`` at each cell of a grid over its footprint (-inf: nothing, a hole)."""
    xs = np.linspace(box[0, 0], box[1, 0], 2 * _GRID + 1)[1::2]
    ys = np.linspace(box[0, 1], box[1, 1], 2 * _GRID + 1)[1::2]
    r = 0.75 * max(xs[1] - xs[0] if len(xs) > 1 else 0.01, ys[1] - ys[0] if len(ys) > 1 else 0.01)
    r_ = max(r, 0.0)
    near = (
        (obstacles[:, 1, 2] <= box[0, 2] + 1e-3)
        & (obstacles[:, 1, 0] >= box[0, 0] - r_)
        & (obstacles[:, 0, 0] <= box[1, 0] + r_)
        & (obstacles[:, 1, 1] >= box[0, 1] - r_)
        & (obstacles[:, 0, 1] <= box[1, 1] + r_)
    )
    under = obstacles[near]
    pad = np.where(np.all(under[:, 0] == under[:, 1], axis=1), r, 0.0)[:, None]  # a point covers a cell's reach
    lo, hi = under[:, 0, :2] - pad, under[:, 1, :2] + pad
    h = np.full((len(xs), len(ys)), -np.inf)
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            m = (lo[:, 0] <= x) & (hi[:, 0] >= x) & (lo[:, 1] <= y) & (hi[:, 1] >= y)
            if m.any():
                h[i, j] = float(under[m, 1, 2].max())
    return xs, ys, h


def _best_rectangle(good: np.ndarray) -> tuple[int, int, int, int] | None:
    """The largest all-True rectangle ``(i0, i1, j0, j1)`` (inclusive) of a small boolean grid."""
    n, m = good.shape
    best, area = None, 0
    for i0 in range(n):
        for i1 in range(i0, n):
            rows = good[i0 : i1 + 1].all(axis=0)
            j0 = None
            for j in range(m + 1):
                if j < m and rows[j]:
                    j0 = j if j0 is None else j0
                    continue
                if j0 is not None:
                    a = (i1 - i0 + 1) * (j - j0)
                    if a > area:
                        best, area = (i0, i1, j0, j - 1), a
                    j0 = None
    return best


def settle(box: np.ndarray, obstacles: np.ndarray) -> np.ndarray | None:
    """``box`` on a floor that holds it everywhere: the part of its footprint over one level of what lies
    under it, that level its floor.

    Grown boxes stop at the highest thing under them: a drawer's front lip, a
    part of a decomposed carcass that rises near a wall. A box put down where
    the floor is lower would fall in the simulator; an interior over a hole
    would let it through.
    """
    xs, ys, h = _floor_heights(box, obstacles)
    if np.all(np.isfinite(h)) and float(h.max() - h.min()) <= _LEVEL:
        out = box.copy()
        out[0, 2] = float(h.max())
        return out
    best, score = None, 0.0
    dx = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.0
    dy = (ys[1] - ys[0]) / 2 if len(ys) > 1 else 0.0
    for z0 in np.unique(np.round(h[np.isfinite(h)], 3)):
        rect = _best_rectangle(np.abs(h - z0) <= _LEVEL)
        if rect is None:
            continue
        i0, i1, j0, j1 = rect
        cand = np.array(
            [
                [xs[i0] - dx, ys[j0] - dy, float(h[i0 : i1 + 1, j0 : j1 + 1].max())],
                [xs[i1] + dx, ys[j1] + dy, box[1, 2]],
            ]
        )
        cand[0, :2] = np.maximum(cand[0, :2], box[0, :2])
        cand[1, :2] = np.minimum(cand[1, :2], box[1, :2])
        v = _volume(cand) if np.all(cand[1] > cand[0]) else 0.0
        if v > score and _usable(cand):
            best, score = cand, v
    return best


def _usable(box: np.ndarray) -> bool:
    return bool(np.all(box[1] - box[0] >= MIN_INTERIOR + 2 * INSET))


def _inset(box: np.ndarray) -> np.ndarray:
    out = box.copy()
    out[0, :2] += INSET
    out[1] -= INSET
    return out


def _volume(box: np.ndarray) -> float:
    return float(np.prod(box[1] - box[0]))


def _inside_solid(box: np.ndarray, solids) -> bool:
    """Whether ``box``'s centre or a corner (1 mm in) lies inside one of ``solids``: hull equations ``(k, 4)``,
    ``n . x + d <= 0`` inside. Surface points alone miss a box that a hull swallows whole."""
    if not solids:
        return False
    lo, hi = box[0] + 1e-3, box[1] - 1e-3
    pts = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    pts = np.vstack([pts, (lo + hi) / 2.0])
    for eq in solids:
        inside = np.all(pts @ eq[:, :3].T + eq[:, 3] < -1e-4, axis=1)
        if inside.any():
            return True
    return False


def behind(door: np.ndarray, obstacles: np.ndarray, bound: np.ndarray, solids=()) -> tuple[np.ndarray, int, int] | None:
    """The largest free box behind a closed door or lid (its AABB ``door``), enclosed on five faces or six.

    Returns ``(box, normal axis, inward sign)``. Seeds are tried just behind
    the door's inner face over a 3 x 3 grid of its area, since a shelf or a
    divider may lie right behind its centre.
    """
    size = door[1] - door[0]
    n = int(np.argmin(size))
    centre = (bound[0] + bound[1]) / 2.0
    inward = 1 if centre[n] > (door[0, n] + door[1, n]) / 2.0 else -1
    face = door[1, n] if inward > 0 else door[0, n]
    across = [ax for ax in range(3) if ax != n]
    best = None
    for fa, fb in itertools.product((0.5, 0.25, 0.75), repeat=2):
        seed = np.zeros((2, 3))
        for ax, f in zip(across, (fa, fb)):
            c = door[0, ax] + f * size[ax]
            seed[:, ax] = (c - 0.05 * size[ax], c + 0.05 * size[ax])
        seed[0, n], seed[1, n] = sorted((face + inward * 1e-3, face + inward * 2e-3))
        # inwards first: a door that stands off the carcass (a sliding one) must not close a box in front of it
        # the closed door bounds it on its side (a framed door with a pane, or none, has a hole in the middle)
        lim = bound.copy()
        lim[0 if inward > 0 else 1, n] = face
        got = grow(seed, obstacles, lim, order=(n, *across))
        if got is None:
            continue
        box, blocked = got
        blocked[0 if inward > 0 else 1, n] = True
        if int(blocked.sum()) < 5 or not _usable(box) or _inside_solid(box, solids):
            continue
        box = settle(box, obstacles)
        if box is None:
            continue
        # a door covers its opening: a knob's or a handle's "interior" is the cavity of something larger
        if any(box[1, ax] - box[0, ax] > 2.2 * size[ax] + 0.05 for ax in across):
            continue
        if best is None or _volume(box) > _volume(best):
            best = box
    return None if best is None else (_inset(best), n, inward)


def within(part: np.ndarray, obstacles: np.ndarray, solids=()) -> np.ndarray | None:
    """The largest free box inside an open-top part (a drawer, whose AABB is ``part``), floor and four sides
    enclosed; seeds over a 3 x 3 grid of its footprint, low down."""
    size = part[1] - part[0]
    best = None
    for fx, fy in itertools.product((0.5, 0.3, 0.7), repeat=2):
        for fz in (0.5, 0.25):
            c = part[0] + size * np.array([fx, fy, fz])
            # a seed as wide as the smallest interior: it cannot slip down a gap between two parts
            got = grow(np.vstack([c - MIN_INTERIOR / 2, c + MIN_INTERIOR / 2]), obstacles, part)
            if got is None:
                continue
            box, blocked = got
            if not (blocked[0].all() and blocked[1, :2].all()) or not _usable(box) or _inside_solid(box, solids):
                continue
            box = settle(box, obstacles)
            if box is None:
                continue
            if best is None or _volume(box) > _volume(best):
                best = box
    return None if best is None else _inset(best)
