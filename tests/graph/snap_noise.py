"""Perception-grade noise for the snapping tests: seeded height error, tilt and sideways jitter."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from cgplus.geometry import transforms as tf
from cgplus.graph import ContactGraph
from cgplus.io import scene_to_doc

HEIGHT = (1e-3, 3e-3)
"""Height error (m): uniform in this range, up or down (down is a penetration into the support)."""
TILT = np.radians(0.5)
SIDEWAYS = 1e-3


def noisy_doc(g: ContactGraph, seed: int, fixtures: bool = True) -> dict:
    """``g`` as a scene document without ``parent``/``surface``, each pose disturbed as a perception system would.

    Every object (fixtures too unless ``fixtures`` is false) is tilted by
    0.5 degree about a random horizontal axis through its centre of mass,
    moved up or down by 1-3 mm and sideways by up to 1 mm.
    """
    rng = np.random.default_rng(seed)
    doc = scene_to_doc(g)
    for o in doc["objects"]:
        o.pop("parent")
        o.pop("surface")
        node = g.nodes[o["id"]]
        if not node.movable and not fixtures:
            continue
        T = g.pose[o["id"]].copy()
        c = tf.apply(T, np.asarray(node.com, float)[None])[0]
        a, b = rng.uniform(0, 2 * np.pi, size=2)
        R = Rotation.from_rotvec(TILT * np.array([np.cos(a), np.sin(a), 0.0])).as_matrix()
        T[:3, :3] = R @ T[:3, :3]
        T[:3, 3] = c + R @ (T[:3, 3] - c)
        T[2, 3] += rng.choice([-1.0, 1.0]) * rng.uniform(*HEIGHT)
        T[:2, 3] += rng.uniform(0, SIDEWAYS) * np.array([np.cos(b), np.sin(b)])
        o["pose"] = {"xyz": T[:3, 3].tolist(), "quat": tf.to_quat(T).tolist()}
    return doc
