"""Perception-grade noise on a scene document: what ``--snap`` repairs.

A perception system reconstructs poses with 1-3 mm of height error, half a
degree of tilt and a little sideways jitter, and does not say what rests on
what. :func:`perception_noise` applies such errors to a clean scene, seeded,
so that tests and benchmarks can check that snapping recovers the clean
supporting structure.
"""

from __future__ import annotations

import copy
import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..utils import rng as make_rng

HEIGHT = (1e-3, 3e-3)
"""Height error (m): uniform in this range, up or down (down is a penetration into the support)."""
TILT = math.radians(0.5)
"""Tilt (rad) about a random horizontal axis through the object's frame origin."""
SIDEWAYS = 1e-3
"""Largest sideways error (m)."""


def perception_noise(
    scene: dict,
    seed: int = 0,
    *,
    height: tuple[float, float] = HEIGHT,
    tilt: float = TILT,
    sideways: float = SIDEWAYS,
    fixtures: bool = True,
    keep_supports: bool = False,
) -> dict:
    """A copy of a ``cgplus-scene/1`` document with every pose disturbed as a perception system would.

    Parameters
    ----------
    scene : dict
        A scene document (poses as ``xyz`` with ``quat`` or ``rpy``).
    seed : int
        The one source of randomness.
    height : (float, float)
        Range of the vertical error (m), applied up or down at random.
    tilt : float
        Tilt (rad) about a random horizontal axis through the frame origin.
    sideways : float
        Largest horizontal error (m), in a random direction.
    fixtures : bool
        Also disturb fixtures (a table is seen as badly as a cup).
    keep_supports : bool
        Keep ``parent`` and ``surface``; by default they are removed, as a
        perception system does not know them.

    Examples
    --------
    >>> from cgplus.examples import get_example
    >>> noisy = perception_noise(get_example("motivation")[0], seed=1)
    >>> "parent" in noisy["objects"][1]
    False
    """
    g = make_rng(seed)
    out = copy.deepcopy(scene)
    for o in out["objects"]:
        if not keep_supports:
            o.pop("parent", None)
            o.pop("surface", None)
        if not o.get("movable", True) and not fixtures:
            continue
        pose = o.get("pose") or {}
        xyz = np.asarray(pose.get("xyz", [0.0, 0.0, 0.0]), float)
        if "quat" in pose:
            R = Rotation.from_quat(pose["quat"])
        else:
            R = Rotation.from_euler("xyz", pose.get("rpy", [0.0, 0.0, 0.0]))
        a, b = g.uniform(0.0, 2.0 * math.pi, size=2)
        R = Rotation.from_rotvec(tilt * np.array([math.cos(a), math.sin(a), 0.0])) * R
        xyz[2] += g.choice([-1.0, 1.0]) * g.uniform(*height)
        xyz[:2] += g.uniform(0.0, sideways) * np.array([math.cos(b), math.sin(b)])
        o["pose"] = {"xyz": [float(v) for v in xyz], "quat": [float(v) for v in R.as_quat()]}
    return out


__all__ = ["perception_noise"]
