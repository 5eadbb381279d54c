"""Canonical scenes for the graph tests: hand-built objects, stacks, containers, real meshes."""

from __future__ import annotations

import functools
import os

import numpy as np

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT, ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, contain_surface, support_surface

# (file under pybullet_data, scale): the scales of the URDFs that ship with them
REAL_MESHES = [
    ("duck_vhacd.obj", 0.05),
    ("teddy2_VHACD_CHs.obj", 0.1),
    ("objects/mug.obj", 1.0),
    ("lego/lego.obj", 0.1),
    ("random_urdfs/000/000.obj", 0.015),
    ("random_urdfs/005/005.obj", 0.015),
    ("domino/domino.obj", 1.0),
    ("tray/tray_textured.obj", 0.5),
    ("toys/prism.obj", 1.0),
]


@functools.cache
def real_mesh(name: str, scale: float) -> P.Primitive:
    """A mesh primitive from pybullet_data, scaled to metres."""
    import pybullet_data
    import trimesh

    m = trimesh.load(os.path.join(pybullet_data.getDataPath(), name), force="mesh")
    m.apply_scale(scale)
    return P.mesh(m, source={"path": name, "scale": scale})


def com_of(prims) -> np.ndarray:
    """Volume-weighted centroid (3,) of primitives in the object frame."""
    v = np.array([p.volume for p in prims])
    c = np.array([tf.apply(p.frame, p.centroid[None])[0] for p in prims])
    return (v[:, None] * c).sum(axis=0) / v.sum()


def node(oid: str, prims, surfaces="auto", movable: bool = True, mass: float | None = None) -> ObjectNode:
    """An ObjectNode with formats.md defaults: density 500 kg/m3, volume centroid, ``auto`` surfaces."""
    prims = tuple(prims)
    surfs = tuple(auto_surfaces(prims)) if surfaces == "auto" else tuple(surfaces)
    m = 500.0 * sum(p.volume for p in prims) if mass is None else mass
    return ObjectNode(
        oid,
        oid,
        prims,
        movable=movable,
        mass=m,
        com=com_of(prims),
        surfaces=surfs,
        has_status=any(s.is_contain for s in surfs),
    )


def at(x=0.0, y=0.0, z=0.0, yaw=0.0) -> np.ndarray:
    return tf.planar(x, y, yaw) @ tf.translation([0.0, 0.0, z])


class Scene:
    """A list of (node, pose, parent, surface) built up by hand, turned into a ContactGraph."""

    def __init__(self):
        self.nodes: dict[str, ObjectNode] = {}
        self.pose: dict[str, np.ndarray] = {}
        self.parent: dict[str, str | None] = {}
        self.surface: dict[str, str | None] = {}

    def add(self, n: ObjectNode, pose: np.ndarray, parent: str | None = None, surface: str | None = None) -> Scene:
        self.nodes[n.id] = n
        self.pose[n.id] = np.asarray(pose, float)
        self.parent[n.id] = parent
        self.surface[n.id] = surface
        return self

    def graph(self) -> ContactGraph:
        return ContactGraph(self.nodes, dict(self.parent), dict(self.surface), dict(self.pose))

    def stripped(self) -> tuple[dict, dict]:
        """Parent and surface maps with nothing given."""
        return {i: None for i in self.nodes}, {i: None for i in self.nodes}

    @property
    def index(self) -> dict[str, int]:
        return {i: k for k, i in enumerate(self.nodes)}


TABLE_TOP = [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]


def table(oid="table", x=0.0, y=0.0, height=0.75, surfaces=None) -> tuple[ObjectNode, np.ndarray]:
    """A fixture table: one 1.2 x 0.8 box, its top ``top`` at ``height``."""
    surfs = [support_surface("top", height / 2, TABLE_TOP)] if surfaces is None else surfaces
    return node(oid, [P.box([1.2, 0.8, height])], surfs, movable=False), at(x, y, height / 2)


def bin_(oid="bin", inner=(0.3, 0.2, 0.15), wall=0.01, movable=True) -> ObjectNode:
    """An open box built from a floor and four walls, with a ``contain`` surface ``inside``.

    Its frame is at the bottom of the floor slab.
    """
    ix, iy, iz = inner
    ox, oy = ix + 2 * wall, iy + 2 * wall
    h = iz + wall
    prims = [
        P.box([ox, oy, wall], tf.translation([0, 0, wall / 2])),
        P.box([wall, oy, h], tf.translation([(ix + wall) / 2, 0, h / 2])),
        P.box([wall, oy, h], tf.translation([-(ix + wall) / 2, 0, h / 2])),
        P.box([ix, wall, h], tf.translation([0, (iy + wall) / 2, h / 2])),
        P.box([ix, wall, h], tf.translation([0, -(iy + wall) / 2, h / 2])),
    ]
    s = contain_surface("inside", [-ix / 2, -iy / 2, wall], [ix / 2, iy / 2, h])
    return node(oid, prims, [s], movable=movable)


def plate(oid: str, radius=0.1, height=0.02) -> ObjectNode:
    return node(oid, [P.cylinder(radius, height)])


def is_tree(parent: dict[str, str]) -> bool:
    """Every object reaches ``scene`` by following parents, without a cycle."""
    for o in parent:
        seen, cur = set(), o
        while cur != ROOT:
            if cur in seen or cur not in parent:
                return False
            seen.add(cur)
            cur = parent[cur]
    return True
