"""The trajectory check's own reading of the robot and the scene (rules M3-M5).

Nothing here is shared with the executor's PyBullet world
(:mod:`cgplus.motion.world`): forward kinematics are computed from the URDF's
joint origins and axes, every ``<collision>`` element becomes a convex coal
shape (a mesh by its convex hull, as a physics engine reads it), and the
scene's objects are their primitives at the replayed poses. Penetration is
coal's signed distance (GJK / EPA), after a box-overlap broad phase.

Two links are *adjacent* (motion.md, M3) when one joint joins them, or a
chain of fixed joints (the hand bolted to the last link through a flange);
every other pair of links is checked against each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..geometry import transforms as tf
from ..geometry.collision import aabb
from ..robot import MOVABLE, RobotSpec

GROUND = "ground"

_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)


_COAL = None


def _coal():
    global _COAL
    if _COAL is None:
        from .._optional import require

        _COAL = require("coal", extra="motion")
    return _COAL


def _transform(T: np.ndarray):
    return _coal().Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _convex(points: np.ndarray):
    coal = _coal()
    verts = coal.StdVec_Vec3s()
    for p in np.asarray(points, float):
        verts.append(p)
    return coal.Convex.convexHull(verts, False, None)


@dataclass
class Shape:
    """A convex piece: its coal geometry, its pose in its owner's frame, its vertices there (for boxes, ground)."""

    owner: str
    geometry: object
    local: np.ndarray
    points: np.ndarray


def _resolve_mesh(name: str, urdf_path: str) -> Path | None:
    """The file a URDF ``<mesh filename>`` names: ``package://`` and ``file://`` are looked up near the URDF."""
    rel = name
    for prefix in ("package://", "file://"):
        if rel.startswith(prefix):
            rel = rel[len(prefix) :]
    p = Path(rel)
    if p.is_absolute():
        return p if p.is_file() else None
    here = Path(urdf_path).resolve().parent
    parts = p.parts
    for d in (here, *here.parents[:3]):
        for k in range(len(parts)):  # package://<package>/meshes/...: the package may be the URDF's folder
            cand = d.joinpath(*parts[k:])
            if cand.is_file():
                return cand
    return None


def _mesh_hulls(path: Path, scale) -> list[np.ndarray]:
    """Convex hull vertices of a mesh file: one hull, or one per object of an .obj of several (a decomposition)."""
    import trimesh

    parts = 1
    if path.suffix.lower() == ".obj":
        with open(path, encoding="utf-8", errors="replace") as fh:
            parts = sum(1 for line in fh if line.startswith("o "))
    if parts > 1:
        loaded = trimesh.load(str(path), process=False, group_material=False, split_object=True)
        meshes = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
    else:
        meshes = [trimesh.load(str(path), process=False, force="mesh")]
    out = []
    for m in meshes:
        v = np.asarray(m.vertices, float) * np.asarray(scale, float)
        if len(v) >= 4:
            out.append(np.asarray(trimesh.convex.convex_hull(v).vertices, float))
    return out


def _primitive_points(kind: str, size) -> np.ndarray:
    """Vertices (or a bounding set of points) of a URDF primitive, centred, axis z for cylinders."""
    if kind == "box":
        return (_CORNERS - 0.5) * np.asarray(size, float)
    if kind == "sphere":
        r = size[0]
        return (_CORNERS * 2 - 1) * r
    r, h = size
    if kind == "capsule":
        h = h + 2 * r
    return (_CORNERS * 2 - 1) * np.array([r, r, h / 2])


class ArmModel:
    """Forward kinematics and collision shapes of ``robot``, read from its URDF.

    Parameters
    ----------
    robot : RobotSpec
    """

    def __init__(self, robot: RobotSpec):
        coal = _coal()
        self.robot = robot
        model = robot.model
        self.model = model
        self.root = model.root
        # joints in an order where every parent link is placed before its children
        placed, order, todo = {self.root}, [], list(model.joints)
        while todo:
            ready = [j for j in todo if j.parent in placed]
            if not ready:
                break
            for j in ready:
                order.append(j)
                placed.add(j.child)
                todo.remove(j)
        self.order = order
        self.origin = {j.name: tf.from_rpy(j.xyz, j.rpy) for j in order}
        # Rodrigues' terms of each revolute joint: R(v) = I + sin v K + (1 - cos v) K^2
        self._rodrigues = {}
        for j in order:
            a = np.asarray(j.axis, float)
            a = a / max(np.linalg.norm(a), 1e-12)
            K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            self._rodrigues[j.name] = (a, K, K @ K)
        self.arm = list(robot.joint_names)
        self.fingers = list(getattr(robot, "fingers", None) or model.finger_joints(robot.tool_link))
        self.shapes: list[Shape] = []
        for c in model.collisions:
            T = tf.from_rpy(c.xyz, c.rpy)
            if c.kind == "mesh":
                path = _resolve_mesh(c.mesh or "", robot.urdf_path)
                if path is None:
                    raise ValueError(f"collision mesh {c.mesh} of {c.link} not found near {robot.urdf_path}")
                for v in _mesh_hulls(path, c.size):
                    self.shapes.append(Shape(c.link, _convex(v), T, v))
            elif c.kind == "box":
                self.shapes.append(Shape(c.link, coal.Box(*map(float, c.size)), T, _primitive_points("box", c.size)))
            elif c.kind == "sphere":
                geo = coal.Sphere(float(c.size[0]))
                self.shapes.append(Shape(c.link, geo, T, _primitive_points("sphere", c.size)))
            elif c.kind == "cylinder":
                geo = coal.Cylinder(float(c.size[0]), float(c.size[1]))
                self.shapes.append(Shape(c.link, geo, T, _primitive_points("cylinder", c.size)))
            elif c.kind == "capsule":
                geo = coal.Capsule(float(c.size[0]), float(c.size[1]))
                self.shapes.append(Shape(c.link, geo, T, _primitive_points("capsule", c.size)))
        self.links = sorted({s.owner for s in self.shapes}, key=model.links.index)
        self.adjacent = self._adjacent_pairs()
        idx = {link: k for k, link in enumerate(self.links)}
        self.shape_link = np.array([idx[s.owner] for s in self.shapes], int)
        pairs = []
        for a in range(len(self.shapes)):
            for b in range(a + 1, len(self.shapes)):
                la, lb = self.shapes[a].owner, self.shapes[b].owner
                if la != lb and frozenset((la, lb)) not in self.adjacent:
                    pairs.append((a, b))
        self.self_pairs = np.array(pairs, int).reshape(-1, 2)
        self.request = coal.DistanceRequest()
        self.request.enable_signed_distance = True
        self.result = coal.DistanceResult()

    def _adjacent_pairs(self) -> set[frozenset]:
        """Link pairs joined by one joint, or through a chain of fixed joints (motion.md, M3)."""
        out = {frozenset((j.parent, j.child)) for j in self.model.joints}
        fixed: dict[str, list[str]] = {}
        for j in self.model.joints:
            if j.type not in MOVABLE:
                fixed.setdefault(j.parent, []).append(j.child)
                fixed.setdefault(j.child, []).append(j.parent)
        for a in self.links:
            seen, todo = {a}, [a]
            while todo:
                for nxt in fixed.get(todo.pop(), []):
                    if nxt not in seen:
                        seen.add(nxt)
                        todo.append(nxt)
            out |= {frozenset((a, b)) for b in seen if b != a}
        return out

    # -- kinematics ---------------------------------------------------------------------
    def link_poses(self, q, base: np.ndarray, gripper: float | None) -> dict[str, np.ndarray]:
        """World pose of every link with the arm at ``q``, the base link at ``base`` and the fingers ``gripper`` apart."""
        values = dict(zip(self.arm, np.asarray(q, float)))
        width = self.robot.max_width if gripper is None else float(gripper)
        for j in self.fingers:
            values[j.name] = float(np.clip(width / 2, j.lower, j.upper))
        poses = {self.root: np.asarray(base, float)}
        for j in self.order:
            T = poses[j.parent] @ self.origin[j.name]
            v = values.get(j.name, 0.0)
            if j.type in ("revolute", "continuous") and v != 0.0:
                _, K, K2 = self._rodrigues[j.name]
                T = T.copy()
                T[:3, :3] = T[:3, :3] @ (np.eye(3) + math.sin(v) * K + (1.0 - math.cos(v)) * K2)
            elif j.type == "prismatic" and v != 0.0:
                T = T.copy()
                T[:3, 3] = T[:3, 3] + T[:3, :3] @ (self._rodrigues[j.name][0] * v)
            poses[j.child] = T
        return poses

    def link_poses_batch(self, qs, base: np.ndarray, gripper: float | None) -> dict[str, np.ndarray]:
        """:meth:`link_poses` of many configurations ``qs`` ``(m, n)`` at once: each link's ``(m, 4, 4)`` poses."""
        qs = np.atleast_2d(np.asarray(qs, float))
        m = len(qs)
        col = {name: qs[:, k] for k, name in enumerate(self.arm)}
        width = self.robot.max_width if gripper is None else float(gripper)
        for j in self.fingers:
            col[j.name] = np.full(m, float(np.clip(width / 2, j.lower, j.upper)))
        poses = {self.root: np.broadcast_to(np.asarray(base, float), (m, 4, 4))}
        for j in self.order:
            T = poses[j.parent] @ self.origin[j.name]
            v = col.get(j.name)
            if v is not None and j.type in ("revolute", "continuous"):
                _, K, K2 = self._rodrigues[j.name]
                R = np.eye(3) + np.sin(v)[:, None, None] * K + (1.0 - np.cos(v))[:, None, None] * K2
                T = T.copy()
                T[:, :3, :3] = T[:, :3, :3] @ R
            elif v is not None and j.type == "prismatic":
                T = T.copy()
                T[:, :3, 3] += np.einsum("mij,j->mi", T[:, :3, :3], self._rodrigues[j.name][0]) * v[:, None]
            poses[j.child] = T
        return poses

    def tool_pose(self, q, base: np.ndarray) -> np.ndarray:
        return self.link_poses(q, base, None)[self.robot.tool_link]

    # -- collision ----------------------------------------------------------------------
    def shape_frames(self, poses: dict[str, np.ndarray]) -> list[np.ndarray]:
        return [poses[s.owner] @ s.local for s in self.shapes]

    def distance(self, geo_a, Ta: np.ndarray, geo_b, Tb: np.ndarray) -> float:
        """Signed distance (negative: penetration depth) of two coal shapes at world poses."""
        coal = _coal()
        self.result.clear()
        return float(coal.distance(geo_a, _transform(Ta), geo_b, _transform(Tb), self.request, self.result))


def boxes_of(points: list[np.ndarray], frames: list[np.ndarray]) -> np.ndarray:
    """World axis-aligned boxes ``(k, 2, 3)`` of point sets ``points`` at ``frames`` (exact for their hulls)."""
    out = np.empty((len(points), 2, 3))
    for k, (p, T) in enumerate(zip(points, frames)):
        w = p @ T[:3, :3].T + T[:3, 3]
        out[k, 0], out[k, 1] = w.min(axis=0), w.max(axis=0)
    return out


@dataclass
class Body:
    """A scene object's convex pieces at their world frames: the check's view of the scene."""

    owner: str
    prims: list
    frames: list[np.ndarray]
    boxes: np.ndarray


def body(owner: str, prims, frames) -> Body:
    frames = [np.asarray(T, float) for T in frames]
    boxes = np.array([aabb(p, T) for p, T in zip(prims, frames)]).reshape(-1, 2, 3)
    return Body(owner, list(prims), frames, boxes)
