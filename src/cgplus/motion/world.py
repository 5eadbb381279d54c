"""The robot among the scene's objects, in one private PyBullet DIRECT client.

:class:`RobotWorld` gives forward kinematics of the arm, finger openings, a
held object (with its descendants) riding on the tool, and collision queries:
every link of the robot and every held body against every other object and
the ground. The scene's objects are static bodies, so PyBullet computes only
the pairs that involve the robot or the held bodies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..robot import RobotSpec
from ..sim.bullet import BulletScene, _pybullet, _Quiet

GROUND = "ground"


@dataclass(frozen=True)
class Contact:
    """A pair closer than the query's margin: robot ``link`` (or held object) against ``other``, ``distance`` (m)."""

    a: str
    b: str
    distance: float
    own: bool = False
    """Two links of the robot (``b`` is a link too)."""


PART = "#part"
"""Suffix of the body of a door's moving primitives."""


def _split_doors(g: ContactGraph) -> tuple[ContactGraph, list[str]]:
    """``g`` with the moving primitives of each door in a node of their own (``obj#part``), and the doors.

    A door's primitives move relative to the rest of its object, so they are
    a separate body, posed by :meth:`RobotWorld.set_door`.
    """
    from dataclasses import replace

    doors = [o for o, n in g.nodes.items() if n.joint is not None and not n.joint.moves_all and n.joint.part]
    if not doors:
        return g, []
    nodes, parent, surface, pose = dict(g.nodes), dict(g.parent), dict(g.surface), dict(g.pose)
    for o in doors:
        node = g.nodes[o]
        part = set(node.joint.part)
        fixed = tuple(p for k, p in enumerate(node.primitives) if k not in part)
        moving = tuple(p for k, p in enumerate(node.primitives) if k in part)
        if fixed:
            nodes[o] = replace(node, primitives=fixed, joint=None)
        nodes[o + PART] = replace(node, id=o + PART, primitives=moving, joint=None)
        parent[o + PART], surface[o + PART], pose[o + PART] = parent.get(o), surface.get(o), g.pose[o]
    split = ContactGraph(nodes, parent, surface, pose, name=g.name)
    return split, doors


def _adjacent(robot: RobotSpec) -> set[tuple[str, str]]:
    """Ordered link pairs exempt from self-collision: joined by one joint, or through a chain of fixed joints.

    Links joined by fixed joints form one rigid body (motion.md, M3).
    """
    from ..robot import MOVABLE

    model = robot.model
    body = {link: link for link in model.links}

    def find(x: str) -> str:
        while body[x] != x:
            x = body[x]
        return x

    for j in model.joints:
        if j.type not in MOVABLE and j.parent in body and j.child in body:
            body[find(j.child)] = find(j.parent)
    out = set()
    for j in model.joints:
        out |= {(j.parent, j.child), (j.child, j.parent)}
    for a in model.links:
        for b in model.links:
            if a != b and find(a) == find(b):
                out.add((a, b))
    return out


class RobotWorld:
    """``robot`` at base station ``base`` among the objects of ``g``.

    Parameters
    ----------
    g : ContactGraph
        The scene (object poses are read from it; :meth:`sync` re-reads them).
    robot : RobotSpec
    visual : bool
        Build visual shapes too (for pictures; slower to build).
    """

    def __init__(self, g: ContactGraph, robot: RobotSpec, *, visual: bool = False, dynamic: bool = False):
        self.p = p = _pybullet()
        self.robot = robot
        split, self.doors = _split_doors(g)
        self.scene = BulletScene(split, visual=visual)
        self.cid = cid = self.scene.client
        try:
            if not dynamic:
                for b in self.scene.body.values():
                    p.changeDynamics(b, -1, mass=0.0, physicsClientId=cid)
            flags = p.URDF_USE_INERTIA_FROM_FILE
            if not dynamic:  # collision queries only: the links against each other too (M3)
                flags |= p.URDF_USE_SELF_COLLISION
            try:
                with _Quiet():
                    self.body = p.loadURDF(
                        robot.urdf_path,
                        robot.bases[0][:3, 3].tolist(),
                        tf.to_quat(robot.bases[0]).tolist(),
                        useFixedBase=True,
                        flags=flags,
                        physicsClientId=cid,
                    )
            except p.error as exc:  # a mesh it names is missing or unreadable: bad input, not a bug
                raise InputError(
                    f"PyBullet cannot load the robot's URDF {robot.urdf}: {exc}", path="$.robot.urdf"
                ) from None
            p.setPhysicsEngineParameter(contactBreakingThreshold=0.01, physicsClientId=cid)
            self.link_index = {robot.model.root: -1}
            self.joint_index = {}
            for j in range(p.getNumJoints(self.body, physicsClientId=cid)):
                info = p.getJointInfo(self.body, j, physicsClientId=cid)
                self.joint_index[info[1].decode()] = j
                self.link_index[info[12].decode()] = j
            self.link_name = {v: k for k, v in self.link_index.items()}
            self.adjacent = {
                (self.link_index[a], self.link_index[b]) for a, b in _adjacent(robot) if a in self.link_index
            }
            self.self_collision = not dynamic
            self.arm = [self.joint_index[n] for n in robot.joint_names]
            self.fingers = [self.joint_index[j.name] for j in robot.fingers]
            self.finger_limits = [(j.lower, j.upper) for j in robot.fingers if j.name in self.joint_index]
            self.tool = self.link_index[robot.tool_link]
            self.finger_link_ids = {self.link_index[n] for n in robot.finger_links}
            self.obj_of_body = {b: o.split(PART)[0] for o, b in self.scene.body.items()}
            self.obj_of_body[self.scene.ground] = GROUND
            self.base = 0
            self.held: list[tuple[str, np.ndarray]] = []  # (object, pose relative to the tool)
            self.held_bodies: set[int] = set()
            self._held_rel: list = []
            self.set_q(robot.home)
            for o in self.doors:
                self.set_door(g, o, g.q.get(o, 0.0))
        except BaseException:
            self.close()
            raise

    # -- state ------------------------------------------------------------------
    def set_base(self, k: int) -> None:
        # PyBullet places a URDF base by its inertial frame, not by its link frame
        info = self.p.getDynamicsInfo(self.body, -1, physicsClientId=self.cid)
        T = self.robot.bases[k] @ tf.from_quat(info[3], info[4])
        self.p.resetBasePositionAndOrientation(
            self.body, T[:3, 3].tolist(), tf.to_quat(T).tolist(), physicsClientId=self.cid
        )
        self.base = k

    def set_q(self, q) -> None:
        self.p.resetJointStatesMultiDof(self.body, self.arm, [[float(v)] for v in q], physicsClientId=self.cid)
        if self.held:
            self._place_held()

    def set_gripper(self, width: float) -> None:
        """Open the fingers so that they are ``width`` apart (each finger joint takes half)."""
        for j, (lo, hi) in zip(self.fingers, self.finger_limits):
            self.p.resetJointState(self.body, j, float(np.clip(width / 2, lo, hi)), physicsClientId=self.cid)

    def link_pose(self, link: int) -> np.ndarray:
        if link == -1:
            return self.robot.bases[self.base]
        else:
            st = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.cid)
            pos, orn = st[4], st[5]
        return tf.from_quat(pos, orn)

    def tool_pose(self, q=None) -> np.ndarray:
        """World pose ``(4, 4)`` of the tool link (at ``q`` if given)."""
        if q is not None:
            self.set_q(q)
        return self.link_pose(self.tool)

    def sync(self, g: ContactGraph) -> None:
        """Put every object at its pose in ``g`` (held ones are skipped), every door at its joint value."""
        for o, T in g.pose.items():
            if o in self.scene.body and g.parent.get(o) is not None:
                self.scene.set_pose(o, T)
        for o in self.doors:
            self.set_door(g, o, g.q.get(o, 0.0))

    def set_door(self, g: ContactGraph, obj: str, q: float) -> None:
        """Put the moving part of ``obj`` (a door, a lid, a drawer with its load) at joint value ``q``."""
        from ..graph.articulation import joint_transform, set_joint

        j = g.nodes[obj].joint
        if j.moves_all:  # a drawer slides with everything in it
            h = g.copy()
            set_joint(h, obj, q)
            for d in h.subtree(obj):
                if d in self.scene.body and h.parent.get(d) is not None:
                    self.scene.set_pose(d, h.pose[d])
            return
        self.scene.set_pose(obj + PART, g.pose[obj] @ joint_transform(j, q))

    def hold(self, g: ContactGraph, obj: str, grasp: np.ndarray) -> None:
        """Attach ``obj`` at ``grasp`` (its pose in the tool frame) with its descendants (poses from ``g``)."""
        self.release()
        T0 = g.pose[obj]
        self.held = [(obj, grasp)]
        for d in g.descendants(obj):
            self.held.append((d, grasp @ tf.inverse(T0) @ g.pose[d]))
        p = self.p
        self._held_rel = []
        for o, rel in self.held:
            b = self.scene.body[o]
            self.held_bodies.add(b)
            p.changeDynamics(b, -1, mass=1.0, physicsClientId=self.cid)  # dynamic: collides with static bodies
            # PyBullet poses a body by its inertial frame: fold the centre of mass into the relative pose
            T = rel @ tf.translation(self.scene._com[o])
            self._held_rel.append((b, T[:3, 3].tolist(), tf.to_quat(T).tolist()))
        self._place_held()

    def release(self) -> None:
        for b in self.held_bodies:
            self.p.changeDynamics(b, -1, mass=0.0, physicsClientId=self.cid)
        self.held, self.held_bodies, self._held_rel = [], set(), []

    def _place_held(self) -> None:
        p, cid = self.p, self.cid
        st = p.getLinkState(self.body, self.tool, computeForwardKinematics=True, physicsClientId=cid)
        for b, pos, orn in self._held_rel:
            wp, wo = p.multiplyTransforms(st[4], st[5], pos, orn)
            p.resetBasePositionAndOrientation(b, wp, wo, physicsClientId=cid)

    # -- collisions -------------------------------------------------------------
    def contacts(self, margin: float = 0.0) -> list[Contact]:
        """Pairs closer than ``margin`` (negative distance: penetration) that involve the robot or a held body.

        The robot's root link (it stands on its support) and pairs inside the
        held subtree are not reported.
        """
        p, cid = self.p, self.cid
        p.performCollisionDetection(physicsClientId=cid)
        out = []
        for c in p.getContactPoints(bodyA=self.body, physicsClientId=cid):
            if c[8] >= margin:
                continue
            if c[2] == self.body:  # two links of the arm, unless adjacent (motion.md, M3)
                if self.self_collision and (c[3], c[4]) not in self.adjacent and c[3] != c[4]:
                    out.append(Contact(self.link_name[c[3]], self.link_name[c[4]], c[8], own=True))
                continue
            if c[3] == -1:
                continue
            out.append(Contact(self.link_name[c[3]], self.obj_of_body.get(c[2], "?"), c[8]))
        for b in self.held_bodies:
            for c in p.getContactPoints(bodyA=b, physicsClientId=cid):
                if c[8] >= margin or c[2] in self.held_bodies or c[2] == self.body:
                    continue
                out.append(Contact(self.obj_of_body[b], self.obj_of_body.get(c[2], "?"), c[8]))
        return out

    def robot_held_contacts(self, margin: float = 0.0) -> list[Contact]:
        """Robot links (fingers excepted) closer than ``margin`` to a held body."""
        out = []
        for b in self.held_bodies:
            for c in self.p.getContactPoints(bodyA=self.body, bodyB=b, physicsClientId=self.cid):
                if c[8] < margin and c[3] not in self.finger_link_ids:
                    out.append(Contact(self.link_name[c[3]], self.obj_of_body[b], c[8]))
        return out

    def close(self) -> None:
        self.scene.close()

    def __enter__(self) -> RobotWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
