"""Canonical primitives and real meshes for the geometry tests (shapely-style shared cases)."""

from __future__ import annotations

import functools
import os

import numpy as np
import trimesh

from cgplus.geometry import primitives as P

# (id, primitive, a dense triangulation of the same solid)
ANALYTIC = {
    "box": (lambda: P.box([0.3, 0.1, 0.2]), lambda: trimesh.creation.box([0.3, 0.1, 0.2])),
    "cube": (lambda: P.box([0.1, 0.1, 0.1]), lambda: trimesh.creation.box([0.1, 0.1, 0.1])),
    "cylinder": (lambda: P.cylinder(0.05, 0.2), lambda: trimesh.creation.cylinder(0.05, 0.2, sections=512)),
    "disc": (lambda: P.cylinder(0.2, 0.02), lambda: trimesh.creation.cylinder(0.2, 0.02, sections=512)),
    "cone": (lambda: P.cone(0.1, 0.3), lambda: trimesh.creation.cone(0.1, 0.3, sections=512)),
    "sphere": (lambda: P.sphere(0.07), lambda: trimesh.creation.icosphere(subdivisions=5, radius=0.07)),
}

REAL_MESHES = [
    ("duck_vhacd.obj", 0.05),
    ("teddy2_VHACD_CHs.obj", 0.1),
    ("objects/mug.obj", 1.0),
    ("lego/lego.obj", 0.1),
    ("random_urdfs/000/000.obj", 0.015),
    ("domino/domino.obj", 1.0),
    ("tray/tray_textured.obj", 0.5),
    ("bunny.obj", 0.1),
]


def dense(kind: str) -> np.ndarray:
    """Vertices of the dense triangulation of case ``kind``, centred like the primitive."""
    m = ANALYTIC[kind][1]()
    v = np.asarray(m.vertices, float)
    if kind == "cone":
        v = v - [0.0, 0.0, 0.15]  # trimesh puts the base at z = 0, cgplus centres the axis
    return v


@functools.cache
def real_mesh(name: str, scale: float) -> P.Primitive:
    import pybullet_data

    m = trimesh.load(os.path.join(pybullet_data.getDataPath(), name), force="mesh")
    m.apply_scale(scale)
    return P.mesh(m, source={"path": name, "scale": scale})
