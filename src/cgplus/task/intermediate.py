"""Intermediate poses on the swap surface (paper IV-C, "unspecified intermediate goals").

The paper re-runs the pose synthesis of III-B for these; this module samples
instead: planar placements ``(x, y, yaw)`` in the surface polygon with the
object's current resting face, accepting the first one that passes the
rules. The goal layer's pose optimiser may replace it.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..errors import InfeasibleGoal
from ..geometry import transforms as tf
from ..graph import ContactGraph, RestingFace
from ..utils import rng as make_rng
from .feasibility import PlacementChecker

_UNBOUNDED_HALF = 1.0  # half-size (m) of the square sampled around the object on an unbounded surface


class NoFreePose(InfeasibleGoal):
    """No collision-free stable pose was found on the surface."""


def current_face(g: ContactGraph, obj: str) -> RestingFace:
    """The resting face of ``obj`` whose ``down`` points to world -z at its current pose.

    Falls back to the natural face when the object rests on none (it is tilted).
    """
    faces = g.nodes[obj].resting_faces
    if not faces:
        raise NoFreePose(f"{obj} has no resting face")
    return faces[g.current_face(obj)]


def _fully_supported(g: ContactGraph, obj: str, parent: str, surface: str, box: np.ndarray) -> bool:
    """Whether the bottom of ``obj``'s world AABB ``box`` ``(2, 3)`` lies inside the surface polygon."""
    region = g.node_surface(parent, surface).region
    if region.unbounded:
        return True
    corners = np.array([[x, y, box[0, 2]] for x in box[:, 0] for y in box[:, 1]])
    local = tf.apply(tf.inverse(g.surface_frame(parent, surface)), corners)
    return bool(np.all(shapely.contains_xy(region.polygon, local[:, 0], local[:, 1])))


def find_free_pose(
    g: ContactGraph,
    obj: str,
    parent: str,
    surface: str,
    rng=None,
    tries: int = 200,
    *,
    avoid: np.ndarray | None = None,
    checker: PlacementChecker | None = None,
    full_support: bool = False,
) -> np.ndarray:
    """A world pose ``(4, 4)`` for ``obj`` (with its subtree) on ``parent:surface`` that passes R4-R6.

    Parameters
    ----------
    g : ContactGraph
        The current scene; ``obj`` may be held. Not modified.
    obj, parent, surface : str
        What to put down, and where.
    rng : int or numpy.random.Generator, optional
        Source of the samples (``cgplus.utils.rng``).
    tries : int
        Number of samples before giving up.
    avoid : (k, 2, 3) float, optional
        World AABBs the subtree should not overlap (future goal placements).
    checker : PlacementChecker, optional
        Shared AABB cache and coal query.
    full_support : bool
        Accept only poses where ``obj``'s base lies wholly on the surface (its
        AABB within the polygon), so lifting things off its subtree later
        cannot tip it.

    Raises
    ------
    NoFreePose
        When no sample passes.
    """
    gen = make_rng(rng)
    checker = checker or PlacementChecker()
    face = current_face(g, obj)
    region = g.node_surface(parent, surface).region
    if region.unbounded:
        F = g.surface_frame(parent, surface)
        c = np.linalg.solve(F, np.append(g.pose[obj][:3, 3], 1.0))[:2]
        lo, hi = c - _UNBOUNDED_HALF, c + _UNBOUNDED_HALF
    else:
        b = region.bounds()
        lo, hi = np.array(b[:2]), np.array(b[2:])
    for _ in range(tries):
        x, y = gen.uniform(lo, hi)
        yaw = float(gen.uniform(-np.pi, np.pi))
        if not region.unbounded and not shapely.contains_xy(region.polygon, x, y):
            continue
        T = g.placement(parent, surface, face, float(x), float(y), yaw)
        trial = g.copy()
        trial.move_subtree(obj, parent, surface, T)
        if avoid is not None and len(avoid):
            boxes = np.stack([checker.box(trial, o) for o in trial.subtree(obj)])
            blo, bhi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
            if np.any(np.all((avoid[:, 0] < bhi) & (avoid[:, 1] > blo), axis=1)):
                continue
        if full_support and not _fully_supported(trial, obj, parent, surface, checker.box(trial, obj)):
            continue
        if checker.after_place(trial, obj).ok:
            return T
    raise NoFreePose(f"no free pose for {obj} on {parent}:{surface} after {tries} samples")
