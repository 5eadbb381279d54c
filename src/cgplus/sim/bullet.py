"""A contact graph's objects as PyBullet bodies, in a private DIRECT client.

:class:`BulletScene` owns one physics client (no GUI, no global state) and
always disconnects it on :meth:`close` / leaving the ``with`` block. Each
object is one compound rigid body: one collision shape per primitive at the
primitive's frame (box, cylinder and sphere analytic; cone and mesh as convex
hulls), mass ``node.mass`` with its inertial frame at ``node.com``, or static
(mass 0) for a fixture. An articulated container (motion.md) is a
multi-body: a door's part is a link on a revolute or prismatic joint of its
object's body, a drawer is a link on a prismatic joint of a static base left
where the drawer is closed; a position motor holds and drives the joint.
Bodies carry visual shapes in the colours the
caller passes in (:mod:`cgplus.viz` passes its palette's), so the same
client renders pictures with the software TinyRenderer.

PyBullet reports and sets a body's *inertial* frame; :meth:`pose` and
:meth:`set_pose` convert to and from the object frame used by the graph.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping

import numpy as np

from ..geometry import transforms as tf
from ..graph import ContactGraph

FRICTION = 0.8
SOLVER_ITERATIONS = 150
TIME_STEP = 1.0 / 240.0
JOINT_FORCE = 500.0
"""Strength (N, N m) of the motor that drives a door or drawer: enough to knock what is in its way."""
DEFAULT_COLOR = (0.6, 0.6, 0.62)
"""Colour of a body the caller gave no colour for."""
DEFAULT_GROUND = (0.86, 0.84, 0.80)
"""Colour of the floor tile when the caller gives none."""


def _flush_c_stdio() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to reach: the banner may show, nothing worse
        pass


class _Quiet:
    """Send the C library's own prints (pybullet's build banner) on fds 1 and 2 to /dev/null."""

    def __enter__(self):
        import sys

        sys.stdout.flush()
        sys.stderr.flush()
        self.saved = [os.dup(1), os.dup(2)]
        self.null = open(os.devnull, "w")
        os.dup2(self.null.fileno(), 1)
        os.dup2(self.null.fileno(), 2)
        return self

    def __exit__(self, *exc):
        _flush_c_stdio()
        for fd, saved in zip((1, 2), self.saved):
            os.dup2(saved, fd)
            os.close(saved)
        self.null.close()
        return False


def _pybullet():
    """Import pybullet without its build banner (it would corrupt piped output)."""
    import sys

    from .._optional import require

    if sys.modules.get("pybullet") is not None:
        return sys.modules["pybullet"]
    with _Quiet():
        return require("pybullet", extra="sim")


def _write_obj(path: str, vertices: np.ndarray, faces: np.ndarray) -> None:
    with open(path, "w") as f:
        f.writelines(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in vertices)
        f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)


MAX_SHAPES = 16
"""PyBullet keeps at most this many shapes of a compound (the rest are dropped without a word)."""


def _prim_mesh(prim):
    """A primitive's collision shape as a trimesh in its own frame (boxes, cylinders and spheres meshed)."""
    import trimesh

    if prim.kind == "box":
        return trimesh.creation.box(prim.size)
    if prim.kind == "cylinder":
        return trimesh.creation.cylinder(prim.radius, prim.height, sections=32)
    if prim.kind == "sphere":
        return trimesh.creation.icosphere(2, prim.radius)
    return _hull_mesh(prim)


def _hull_mesh(prim):
    """Convex hull (trimesh) of a cone or mesh primitive, in the primitive frame."""
    import trimesh

    if prim.kind == "mesh":
        return prim.hull
    return trimesh.convex.convex_hull(prim.points)


class BulletScene:
    """The objects of ``g`` (at ``g.pose``) as bodies of a new PyBullet DIRECT client.

    Parameters
    ----------
    g : ContactGraph
        Scene to build; only its nodes and poses are read.
    friction : float
        Lateral friction of every body and of the ground.
    solver_iterations : int
        Constraint solver iterations per step (stacks need many).
    visual : bool
        Also create coloured visual shapes and a floor tile (for pictures).
    colors : mapping of str to (3,) float, optional
        RGB in [0, 1] of each object's visual shapes (default :data:`DEFAULT_COLOR`).
    ground_color : (3,) float, optional
        RGB of the floor tile (default :data:`DEFAULT_GROUND`).
    """

    def __init__(
        self,
        g: ContactGraph,
        *,
        friction: float = FRICTION,
        solver_iterations: int = SOLVER_ITERATIONS,
        visual: bool = True,
        colors: Mapping[str, tuple[float, float, float]] | None = None,
        ground_color: tuple[float, float, float] | None = None,
    ):
        p = _pybullet()
        self.p = p
        self.graph = g
        with _Quiet():
            self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise RuntimeError("cannot start a PyBullet DIRECT client")
        self.body: dict[str, int] = {}
        given = colors or {}
        self.color: dict[str, tuple[float, float, float]] = (
            {o: tuple(given.get(o, DEFAULT_COLOR)) for o in g.nodes} if visual else {}
        )
        self.ground_color = tuple(ground_color) if ground_color is not None else DEFAULT_GROUND
        self._com: dict[str, np.ndarray] = {}
        self.joint: dict = {}  # articulated objects built with a joint: obj -> Joint
        self._shape_at: dict[str, list[tuple[int, int]]] = {}  # primitive k -> (link index, shape index)
        self._tmp = tempfile.TemporaryDirectory(prefix="cgplus-bullet-")
        try:
            cid = self.client
            p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
            p.setPhysicsEngineParameter(
                fixedTimeStep=TIME_STEP, numSolverIterations=solver_iterations, physicsClientId=cid
            )
            plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
            # without a visual shape of its own the plane renders as a checkerboard
            floor = self._floor_visual() if visual else -1
            self.ground = p.createMultiBody(0.0, plane, floor, physicsClientId=cid)
            p.changeDynamics(self.ground, -1, lateralFriction=friction, restitution=0.0, physicsClientId=cid)
            for obj in g.nodes:
                self._add(obj, friction, visual)
            self._free_drawers()
        except BaseException:
            self.close()
            raise

    # -- building ------------------------------------------------------------------
    def _merged_shapes(self, obj: str, ks, link: np.ndarray, visual: bool, static: bool) -> tuple[int, int]:
        """More primitives than a compound keeps: one triangle mesh of all their hulls for a static body (exact),
        the hull of them all for a moving one (a door's panels: about its shape)."""
        import trimesh

        p, cid, node = self.p, self.client, self.graph.nodes[obj]
        inv = tf.inverse(link)
        parts = []
        for k in ks:
            m = _prim_mesh(node.primitives[k]).copy()
            m.apply_transform(inv @ node.primitives[k].frame)
            parts.append(m)
        whole = trimesh.util.concatenate(parts)
        fname = os.path.join(self._tmp.name, f"{len(self.body)}_{ks[0]}_merged.obj")
        _write_obj(fname, np.asarray(whole.vertices, float), np.asarray(whole.faces, int))
        if static:
            col_id = p.createCollisionShape(
                p.GEOM_MESH, fileName=fname, flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=cid
            )
        else:
            hull = whole.convex_hull
            hname = fname.replace("_merged.obj", "_hull.obj")
            _write_obj(hname, np.asarray(hull.vertices, float), np.asarray(hull.faces, int))
            col_id = p.createCollisionShape(p.GEOM_MESH, fileName=hname, physicsClientId=cid)
        vis_id = p.createVisualShape(p.GEOM_MESH, fileName=fname, physicsClientId=cid) if visual else -1
        if col_id < 0 or (visual and vis_id < 0):
            raise RuntimeError(f"PyBullet could not build the shapes of {obj!r}")
        return col_id, vis_id

    def _shapes(self, obj: str, ks, link: np.ndarray, visual: bool, static: bool = True) -> tuple[int, int]:
        """Collision and visual shape arrays of primitives ``ks`` of ``obj``, framed in ``link`` (object frame)."""
        p, cid, node = self.p, self.client, self.graph.nodes[obj]
        if not ks:
            return -1, -1
        if len(ks) > MAX_SHAPES:
            return self._merged_shapes(obj, ks, link, visual, static)
        col = dict(
            shapeTypes=[],
            radii=[],
            halfExtents=[],
            lengths=[],
            fileNames=[],
            meshScales=[],
            framePositions=[],
            frameOrientations=[],
        )
        vis = {k: [] for k in col}
        inv = tf.inverse(link)
        for k in ks:
            prim = node.primitives[k]
            frame = inv @ prim.frame
            pos = frame[:3, 3].tolist()
            orn = tf.to_quat(frame).tolist()
            for spec, target in ((col, "collision"), (vis, "visual")):
                spec["framePositions"].append(pos)
                spec["frameOrientations"].append(orn)
                spec["meshScales"].append([1.0, 1.0, 1.0])
                radius, half, length, fname = 0.0, [0.0, 0.0, 0.0], 0.0, ""
                if prim.kind == "box":
                    shape, half = p.GEOM_BOX, (np.asarray(prim.size, float) / 2).tolist()
                elif prim.kind == "cylinder":
                    shape, radius, length = p.GEOM_CYLINDER, prim.radius, prim.height
                elif prim.kind == "sphere":
                    shape, radius = p.GEOM_SPHERE, prim.radius
                else:
                    # bullet collides with the hull of the file's vertices; visuals show the real mesh
                    m = prim.mesh if (prim.kind == "mesh" and target == "visual") else _hull_mesh(prim)
                    shape = p.GEOM_MESH
                    fname = os.path.join(self._tmp.name, f"{len(self.body)}_{k}_{target}.obj")
                    _write_obj(fname, np.asarray(m.vertices, float), np.asarray(m.faces, int))
                spec["shapeTypes"].append(shape)
                spec["radii"].append(float(radius))
                spec["halfExtents"].append(list(map(float, half)))
                spec["lengths"].append(float(length))
                spec["fileNames"].append(fname)
        col_id = p.createCollisionShapeArray(
            shapeTypes=col["shapeTypes"],
            radii=col["radii"],
            halfExtents=col["halfExtents"],
            lengths=col["lengths"],
            fileNames=col["fileNames"],
            meshScales=col["meshScales"],
            collisionFramePositions=col["framePositions"],
            collisionFrameOrientations=col["frameOrientations"],
            physicsClientId=cid,
        )
        vis_id = -1
        if visual:
            vis_id = p.createVisualShapeArray(
                shapeTypes=vis["shapeTypes"],
                radii=vis["radii"],
                halfExtents=vis["halfExtents"],
                lengths=vis["lengths"],
                fileNames=vis["fileNames"],
                meshScales=vis["meshScales"],
                visualFramePositions=vis["framePositions"],
                visualFrameOrientations=vis["frameOrientations"],
                physicsClientId=cid,
            )
        if col_id < 0 or (visual and vis_id < 0):
            raise RuntimeError(f"PyBullet could not build the shapes of {obj!r}")
        return col_id, vis_id

    def _add(self, obj: str, friction: float, visual: bool) -> None:
        p, cid, node = self.p, self.client, self.graph.nodes[obj]
        j = node.joint
        com = np.asarray(node.com, float).reshape(3)
        T = self.graph.pose[obj]
        n = len(node.primitives)
        if j is not None and not (j.moves_all and node.movable):
            body = self._add_articulated(obj, visual)
        else:
            col_id, vis_id = self._shapes(obj, list(range(n)), np.eye(4), visual, static=not node.movable)
            body = p.createMultiBody(
                baseMass=float(node.mass) if node.movable else 0.0,
                baseCollisionShapeIndex=col_id,
                baseVisualShapeIndex=vis_id,
                basePosition=T[:3, 3].tolist(),
                baseOrientation=tf.to_quat(T).tolist(),
                baseInertialFramePosition=com.tolist(),
                physicsClientId=cid,
            )
            self._shape_at[obj] = [(-1, k if n <= MAX_SHAPES else 0) for k in range(n)]
        for link in {lk for lk, _ in self._shape_at[obj]}:
            p.changeDynamics(
                body,
                link,
                lateralFriction=friction,
                restitution=0.0,
                rollingFriction=1e-4,
                spinningFriction=1e-3,
                physicsClientId=cid,
            )
        self.body[obj] = body
        # a drawer's base is a bare frame: its inertial frame is its link frame
        self._com[obj] = np.zeros(3) if obj in self.joint and j.moves_all else com
        if visual:
            self.set_visible(obj, True)
        if obj in self.joint:  # first the joint: a drawer's base is placed from its value
            self.set_joint_value(obj, self.graph.q.get(obj, 0.0))
        self.set_pose(obj, T)

    def _add_articulated(self, obj: str, visual: bool) -> int:
        """A door (its part on a revolute / prismatic link of the object's body) or a drawer (its whole
        body on a prismatic link of a static, shapeless base at the closed pose)."""
        from ..graph.articulation import JointType

        p, cid, node = self.p, self.client, self.graph.nodes[obj]
        j = node.joint
        n = len(node.primitives)
        moving = list(range(n)) if j.moves_all else list(j.part)
        fixed = [k for k in range(n) if k not in moving]
        # the link frame: on the hinge axis for a door, the object frame for a slide
        L = tf.translation(j.origin) if j.type is JointType.REVOLUTE and not j.moves_all else np.eye(4)
        base_col, base_vis = self._shapes(obj, fixed, np.eye(4), visual, static=not node.movable)
        link_col, link_vis = self._shapes(obj, moving, L, visual, static=False)
        vols = np.array([node.primitives[k].volume for k in range(n)])
        share = float(vols[moving].sum() / vols.sum())
        link_mass = float(node.mass) * (share if node.movable else 1.0)
        cents = np.array(
            [
                tf.apply(node.primitives[k].frame, np.asarray(node.primitives[k].centroid, float)[None])[0]
                for k in moving
            ]
        )
        link_com = (vols[moving][:, None] * cents).sum(axis=0) / vols[moving].sum() - L[:3, 3]
        com = np.asarray(node.com, float).reshape(3) if not j.moves_all else np.zeros(3)
        kind = p.JOINT_REVOLUTE if j.type is JointType.REVOLUTE else p.JOINT_PRISMATIC
        body = p.createMultiBody(
            baseMass=float(node.mass) * (1.0 - share) if node.movable else 0.0,
            baseCollisionShapeIndex=base_col,
            baseVisualShapeIndex=base_vis,
            basePosition=[0.0, 0.0, 0.0],
            baseInertialFramePosition=com.tolist(),
            linkMasses=[link_mass],
            linkCollisionShapeIndices=[link_col],
            linkVisualShapeIndices=[link_vis],
            linkPositions=[L[:3, 3].tolist()],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[link_com.tolist()],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[kind],
            linkJointAxis=[np.asarray(j.axis, float).tolist()],
            physicsClientId=cid,
        )
        p.changeDynamics(body, 0, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0, physicsClientId=cid)
        self._shape_at[obj] = [
            (-1, fixed.index(k) if len(fixed) <= MAX_SHAPES else 0)
            if k in fixed
            else (0, moving.index(k) if len(moving) <= MAX_SHAPES else 0)
            for k in range(n)
        ]
        self.joint[obj] = j
        return body

    def _free_drawers(self) -> None:
        """A drawer runs on its joint (its rails), not on its carcass's floor: the pair does not collide.

        R6 over the sweep (``cgplus check``) already keeps it out of the carcass;
        without this its bottom would rub on, and catch the edge of, the floor.
        """
        for obj, j in self.joint.items():
            carcass = self.graph.parent.get(obj)
            if not j.moves_all or carcass not in self.body:
                continue
            for link in {lk for lk, _ in self._shape_at[carcass]}:
                self.p.setCollisionFilterPair(
                    self.body[obj], self.body[carcass], 0, link, 0, physicsClientId=self.client
                )

    def _floor_visual(self) -> int:
        """A light floor tile under the scene, as the ground's visual shape."""
        p, cid = self.p, self.client
        lo, hi = self.scene_aabb()
        c = (lo + hi) / 2
        half = [max(hi[0] - lo[0], 0.5) * 0.8, max(hi[1] - lo[1], 0.5) * 0.8, 0.0005]
        return p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=half,
            rgbaColor=[*self.ground_color, 1.0],
            visualFramePosition=[c[0], c[1], -0.0006],
            physicsClientId=cid,
        )

    # -- state -----------------------------------------------------------------------
    def pose(self, obj: str) -> np.ndarray:
        """World pose ``(4, 4)`` of ``obj``'s frame (a drawer's: where its sliding link is now)."""
        j = self.joint.get(obj)
        if j is not None and j.moves_all:
            s = self.p.getLinkState(self.body[obj], 0, computeForwardKinematics=True, physicsClientId=self.client)
            return tf.from_quat(s[4], s[5])
        pos, orn = self.p.getBasePositionAndOrientation(self.body[obj], physicsClientId=self.client)
        T_com = tf.from_quat(pos, orn)
        return T_com @ tf.translation(-self._com[obj])

    def poses(self) -> dict[str, np.ndarray]:
        return {o: self.pose(o) for o in self.body}

    def set_pose(self, obj: str, T: np.ndarray) -> None:
        """Teleport ``obj`` so its frame is at ``T`` (4, 4), at rest (a drawer: its base, at the joint's value now)."""
        j = self.joint.get(obj)
        if j is not None and j.moves_all:
            from ..graph.articulation import joint_transform

            T = T @ tf.inverse(joint_transform(j, self.joint_value(obj)))
        T_com = T @ tf.translation(self._com[obj])
        b, cid = self.body[obj], self.client
        self.p.resetBasePositionAndOrientation(
            b, T_com[:3, 3].tolist(), tf.to_quat(T_com).tolist(), physicsClientId=cid
        )
        self.p.resetBaseVelocity(b, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=cid)

    def joint_value(self, obj: str) -> float:
        """The simulated joint value of articulated ``obj``."""
        return float(self.p.getJointState(self.body[obj], 0, physicsClientId=self.client)[0])

    def set_joint_value(self, obj: str, q: float) -> None:
        """Put the joint of ``obj`` at ``q``, at rest, and hold it there with its motor."""
        self.p.resetJointState(self.body[obj], 0, float(q), 0.0, physicsClientId=self.client)
        self.hold_joint(obj, q)

    def hold_joint(self, obj: str, q: float, force: float = JOINT_FORCE) -> None:
        """Drive the joint of ``obj`` towards ``q`` with a position motor of at most ``force`` (N or N m)."""
        self.p.setJointMotorControl2(
            self.body[obj],
            0,
            self.p.POSITION_CONTROL,
            targetPosition=float(q),
            force=force,
            physicsClientId=self.client,
        )

    def drive_joint(self, obj: str, q: float, steps: int, on_step=None, carry=()) -> None:
        """Move the joint of ``obj`` smoothly to ``q`` over ``steps`` physics steps.

        A minimum-jerk profile (zero speed and acceleration at both ends).
        ``carry``: objects held rigidly to the moving link meanwhile (a drawer's
        load rides along, quasi-statically, as in the contact graph: a lying
        bottle would otherwise roll); they are let go at the end. ``on_step(k)``
        is called after each step (for pictures of the sweep).
        """
        p, cid = self.p, self.client
        held = []
        if carry:
            s0 = p.getLinkState(self.body[obj], 0, computeForwardKinematics=True, physicsClientId=cid)
            link_inv = tf.inverse(tf.from_quat(s0[0], s0[1]))  # the link's inertial frame
            for o in carry:
                pos, orn = p.getBasePositionAndOrientation(self.body[o], physicsClientId=cid)
                rel = link_inv @ tf.from_quat(pos, orn)
                c = p.createConstraint(
                    self.body[obj],
                    0,
                    self.body[o],
                    -1,
                    p.JOINT_FIXED,
                    [0.0, 0.0, 0.0],
                    rel[:3, 3].tolist(),
                    [0.0, 0.0, 0.0],
                    parentFrameOrientation=tf.to_quat(rel).tolist(),
                    physicsClientId=cid,
                )
                p.changeConstraint(c, maxForce=1e4, physicsClientId=cid)
                held.append((c, o, rel))
        q0 = self.joint_value(obj)
        for k in range(1, steps + 1):
            t = k / steps
            s = t**3 * (10.0 - 15.0 * t + 6.0 * t * t)
            self.hold_joint(obj, q0 + (q - q0) * s)
            p.stepSimulation(physicsClientId=cid)
            if on_step is not None:
                on_step(k)
        if held:
            # let go exactly where the load rode (no solver slack left to pop it), at rest
            s1 = p.getLinkState(self.body[obj], 0, computeForwardKinematics=True, physicsClientId=cid)
            link = tf.from_quat(s1[0], s1[1])
            for c, o, rel in held:
                p.removeConstraint(c, physicsClientId=cid)
                T = link @ rel
                p.resetBasePositionAndOrientation(
                    self.body[o], T[:3, 3].tolist(), tf.to_quat(T).tolist(), physicsClientId=cid
                )
                p.resetBaseVelocity(self.body[o], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=cid)

    def step(self, n: int) -> None:
        for _ in range(int(n)):
            self.p.stepSimulation(physicsClientId=self.client)

    def scene_aabb(self, objects=None) -> np.ndarray:
        """World box ``(2, 3)`` around ``objects`` (default all) at the graph's poses."""
        ids = list(self.graph.nodes) if objects is None else list(objects)
        boxes = np.stack([self.graph.world_aabb(o) for o in ids])
        return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])

    # -- pictures --------------------------------------------------------------------
    def set_visible(self, obj: str, visible: bool, primitives=None) -> None:
        """Show or hide (fully transparent: the TinyRenderer skips it) ``primitives`` of ``obj`` (default all).

        Only the picture changes; the body still collides.
        """
        if obj not in self.color:
            raise ValueError(f"obj {obj!r} has no visual shapes in this scene (built with visual=False?)")
        rgba = [*self.color[obj], 1.0 if visible else 0.0]
        ks = range(len(self.graph.nodes[obj].primitives)) if primitives is None else primitives
        for k in ks:
            link, shape = self._shape_at[obj][int(k)]
            self.p.changeVisualShape(
                self.body[obj], link, shapeIndex=shape, rgbaColor=rgba, physicsClientId=self.client
            )

    def render(self, camera: Camera, width: int, height: int, *, shadow: bool = True) -> np.ndarray:
        """RGB image ``(height, width, 3) uint8`` from ``camera`` with the TinyRenderer (``shadow``: cast shadows)."""
        p = self.p
        view = p.computeViewMatrix(camera.eye.tolist(), camera.target.tolist(), [0.0, 0.0, 1.0])
        proj = p.computeProjectionMatrixFOV(camera.fov, width / height, camera.near, camera.far)
        light = (camera.eye - camera.target) + np.array([0.3, -0.2, 1.0]) * np.linalg.norm(camera.eye - camera.target)
        _, _, rgba, _, _ = p.getCameraImage(
            width,
            height,
            view,
            proj,
            renderer=p.ER_TINY_RENDERER,
            shadow=int(shadow),
            lightDirection=light.tolist(),
            lightAmbientCoeff=0.55,
            lightDiffuseCoeff=0.5,
            lightSpecularCoeff=0.05,
            physicsClientId=self.client,
        )
        return np.reshape(np.asarray(rgba, np.uint8), (height, width, 4))[:, :, :3].copy()

    def close(self) -> None:
        if self.client is not None and self.client >= 0:
            try:
                self.p.disconnect(physicsClientId=self.client)
            finally:
                self.client = None
        self._tmp.cleanup()

    def __enter__(self) -> BulletScene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Camera:
    """A look-at camera framing a world box from the front side and above.

    ``azimuth`` turns the eye about z from the front (-y) towards +x;
    ``elevation`` raises it above the horizontal (degrees). The distance is the
    smallest at which all eight corners of the box fit in the picture.
    """

    def __init__(
        self,
        aabb: np.ndarray,
        *,
        azimuth: float = 15.0,
        elevation: float = 38.0,
        fov: float = 45.0,
        aspect: float = 4 / 3,
        margin: float = 1.2,
    ):
        lo, hi = np.asarray(aabb, float)
        self.target = (lo + hi) / 2
        self.fov = fov
        az, el = math.radians(azimuth), math.radians(elevation)
        back = np.array([math.sin(az) * math.cos(el), -math.cos(az) * math.cos(el), math.sin(el)])
        right = np.cross([0.0, 0.0, 1.0], back)
        right /= np.linalg.norm(right)
        up = np.cross(back, right)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        rel = corners - self.target
        tan_v = math.tan(math.radians(fov) / 2) / margin
        tan_h = tan_v * aspect
        # a corner at depth z (towards the eye) and offset x needs distance >= z + |x| / tan
        need = np.concatenate([rel @ back + np.abs(rel @ right) / tan_h, rel @ back + np.abs(rel @ up) / tan_v])
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.05)
        dist = max(float(need.max()), 1.2 * radius, 0.3)
        self.eye = self.target + dist * back
        self.near = max(dist - radius, 0.02) * 0.5
        self.far = dist + 4 * radius + 1.0
