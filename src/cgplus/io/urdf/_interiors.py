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


def _usable(box: np.ndarray) -> bool:
    return bool(np.all(box[1] - box[0] >= MIN_INTERIOR + 2 * INSET))


def _inset(box: np.ndarray) -> np.ndarray:
    out = box.copy()
    out[0, :2] += INSET
    out[1] -= INSET
    return out


def _volume(box: np.ndarray) -> float:
    return float(np.prod(box[1] - box[0]))


def behind(door: np.ndarray, obstacles: np.ndarray, bound: np.ndarray) -> tuple[np.ndarray, int, int] | None:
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
        if int(blocked.sum()) < 5 or not _usable(box):
            continue
        if best is None or _volume(box) > _volume(best):
            best = box
    return None if best is None else (_inset(best), n, inward)


def within(part: np.ndarray, obstacles: np.ndarray) -> np.ndarray | None:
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
            if not (blocked[0].all() and blocked[1, :2].all()) or not _usable(box):
                continue
            if best is None or _volume(box) > _volume(best):
                best = box
    return None if best is None else _inset(best)
