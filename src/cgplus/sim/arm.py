"""The arm in physics: replay a trajectory in PyBullet and watch the scene (``cgplus simulate --trajectory``).

The robot is loaded from its URDF and driven by position control along the
timed path of every segment (1/240 s steps); during a ``transfer`` the held
object is fixed to the tool link by a grasp constraint (and its fingers
ignore it), and at the end of the transfer it is let go where the arm put it.
Objects resting on the held one ride along by friction. As in
:func:`cgplus.sim.simulate`, an object *drifts* when it moves more than the
tolerance from where it was last placed (or from its settled initial pose):
knocked by a link, dragged, or dropped off its support.

:func:`cgplus.viz.animation.animate_trajectory` draws the same replay
kinematically (no physics), for ``cgplus execute --gif``; pictures of this
replay go to a ``recorder`` (sim never imports viz).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..problem import Plan, apply_action
from .bullet import TIME_STEP, Camera
from .replay import Drift, SimReport

GIF_SIZE = (400, 300)
"""Width and height of a rendered frame (pixels)."""

FRAMES_PER_SEGMENT = 3
MOTOR_FORCE = 300.0
SETTLE = 120


def _camera(world, scene: ContactGraph) -> Camera:
    # frame what the arm works on (everything above the furniture standing on the ground) and the arm
    near = [o for o in scene.nodes if scene.parent.get(o) not in (None, "scene")] or list(scene.nodes)
    lo, hi = world.scene.scene_aabb(near)
    for T in scene.robot.bases:
        lo = np.minimum(lo, T[:3, 3] - [0.1, 0.1, 0.0])
        hi = np.maximum(hi, T[:3, 3] + [0.1, 0.1, 0.7])
    return Camera(np.vstack([lo, hi]), azimuth=-60.0, elevation=35.0, margin=1.05, aspect=GIF_SIZE[0] / GIF_SIZE[1])


def _samples(seg, k: int) -> list[int]:
    n = len(seg.path)
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, k + 1)[1:]})


def _door_motion(g, acts, s, world):
    """``(object, q0, q1)`` when segment ``s`` opens or closes a door the world has as a body of its own."""
    if s.kind.value not in ("open", "close") or s.action >= len(acts):
        return None
    a = acts[s.action]
    node = g.nodes.get(a.object)
    if node is None or node.joint is None or a.object not in world.doors:
        return None
    return a.object, float(g.q.get(a.object, 0.0)), node.joint.value("opened" if a.type == "open" else "closed")


def _carried_on(segs, k: int) -> bool:
    """Whether transfer ``segs[k]`` goes on in the next segment (the same object and action from another station)."""
    if k + 1 >= len(segs) or segs[k].holding is None or segs[k + 1].holding is None:
        return False
    a, b = segs[k], segs[k + 1]
    return b.kind.value == "transfer" and b.holding.object == a.holding.object and b.action == a.action


def _served_place(acts, s) -> int | None:
    """Index of the ``place`` a transfer ``s`` ends with: its action, or the one after the pick it names (motion.md)."""
    if s.action >= len(acts) or s.holding is None:
        return None
    a = acts[s.action]
    o = s.holding.object
    if a.type == "place" and a.object == o:
        return s.action
    if a.type == "pick" and a.object == o:
        j = next((k for k in range(s.action + 1, len(acts)) if acts[k].object == o), None)
        return j if j is not None and acts[j].type == "place" else None
    return None


def simulate_arm(
    scene: ContactGraph,
    plan: Plan,
    traj,
    *,
    recorder=None,
    drift_tol: tuple[float, float] = (0.01, math.radians(5)),
) -> SimReport:
    """Replay ``traj`` (executing ``plan``) with the arm in PyBullet and report objects that drift.

    ``recorder``, when given, receives ``recorder.frame(image, caption)``
    (an RGB array) a few times per segment.

    Returns
    -------
    SimReport
        Drifts after each segment's action (``action_index``), the final poses.
    """
    from ..motion.world import RobotWorld

    tol_t, tol_r = drift_tol
    g = scene.copy()
    robot = scene.robot
    acts = plan.actions
    report = SimReport(actions=[str(a) for a in acts])
    with RobotWorld(g, robot, visual=recorder is not None, dynamic=True) as world:
        p, cid, body = world.p, world.cid, world.body
        bs = world.scene
        camera = _camera(world, scene) if recorder is not None else None
        for j in world.fingers:  # hold the fingers as well as the arm
            p.changeDynamics(body, j, lateralFriction=1.0, physicsClientId=cid)

        def drive(q, width, steps: int = 1) -> None:
            p.setJointMotorControlArray(
                body,
                world.arm,
                p.POSITION_CONTROL,
                targetPositions=[float(v) for v in q],
                forces=[MOTOR_FORCE] * len(world.arm),
                physicsClientId=cid,
            )
            if world.fingers:
                half = [float(np.clip(width / 2, lo, hi)) for lo, hi in world.finger_limits]
                p.setJointMotorControlArray(
                    body,
                    world.fingers,
                    p.POSITION_CONTROL,
                    targetPositions=half,
                    forces=[40.0] * len(half),
                    physicsClientId=cid,
                )
            for _ in range(steps):
                p.stepSimulation(physicsClientId=cid)

        def snap(text: str) -> None:
            if camera is not None:
                recorder.frame(bs.render(camera, *GIF_SIZE), text)

        held: set[str] = set()
        reported: set[str] = set()

        def check(index: int) -> None:
            for o in g.nodes:
                if o in held or o in reported:
                    continue
                dt, dr = tf.pose_distance(bs.pose(o), reference[o])
                if dt > tol_t or dr > tol_r:
                    report.drifts.append(Drift(index, o, dt, dr))
                    reported.add(o)

        home = np.asarray(robot.home, float)
        world.set_q(home)
        world.set_gripper(robot.max_width)
        reference = {o: np.array(T) for o, T in g.pose.items()}
        drive(home, robot.max_width, SETTLE)
        check(-1)
        reference = bs.poses()
        reported.clear()
        snap("settled")
        applied = 0
        width = robot.max_width
        segs = traj.segments
        cons = None
        for k, s in enumerate(segs):
            while applied < min(s.action, len(acts)):
                apply_action(g, acts[applied])
                applied += 1
            carried = {}
            if world.base != s.base:
                # a mobile base moves between stations (not simulated): what the hand holds moves with it
                if cons is not None:
                    T_old = world.link_pose(world.tool)
                    carried = {o: tf.inverse(T_old) @ bs.pose(o) for o in held}
                    p.removeConstraint(cons, physicsClientId=cid)
                    cons = None
                world.set_base(s.base)
                world.set_q(s.path[0])
                T_new = world.link_pose(world.tool)
                for o, r in carried.items():
                    bs.set_pose(o, T_new @ r)
            width = s.gripper if s.gripper is not None else width
            if s.holding is not None and s.holding.object in g.nodes and cons is None:
                o = s.holding.object
                if not carried:  # close the fingers (a carried object is held at once, or it would fall)
                    drive(s.path[0], width, 30)
                held = {o, *g.descendants(o)}
                ob = bs.body[o]
                st = p.getLinkState(body, world.tool, computeForwardKinematics=True, physicsClientId=cid)
                T_lc = tf.from_quat(st[0], st[1])
                pos, orn = p.getBasePositionAndOrientation(ob, physicsClientId=cid)
                rel = tf.inverse(T_lc) @ tf.from_quat(pos, orn)
                for f in world.finger_link_ids:
                    p.setCollisionFilterPair(body, ob, f, -1, 0, physicsClientId=cid)
                cons = p.createConstraint(
                    body,
                    world.tool,
                    ob,
                    -1,
                    p.JOINT_FIXED,
                    [0, 0, 0],
                    parentFramePosition=rel[:3, 3].tolist(),
                    childFramePosition=[0, 0, 0],
                    parentFrameOrientation=tf.to_quat(rel).tolist(),
                    childFrameOrientation=[0, 0, 0, 1],
                    physicsClientId=cid,
                )
                p.changeConstraint(cons, maxForce=500.0, physicsClientId=cid)
            times = s.time if s.time is not None else np.arange(len(s.path)) * 0.05
            door = _door_motion(g, acts, s, world)
            marks = set(_samples(s, FRAMES_PER_SEGMENT)) if camera is not None else set()
            label = f"action {s.action}: {acts[s.action] if s.action < len(acts) else ''} ({s.kind.value})"
            for w in range(1, len(s.path)):
                n = max(1, int(round((times[w] - times[w - 1]) / TIME_STEP)))
                for i in range(1, n + 1):
                    if door is not None:  # the part is moved kinematically with the hand on its handle
                        obj, q0, q1 = door
                        world.set_door(g, obj, q0 + (q1 - q0) * (w - 1 + i / n) / (len(s.path) - 1))
                    drive(s.path[w - 1] + (s.path[w] - s.path[w - 1]) * (i / n), width)
                if w in marks:
                    snap(label)
            drive(s.path[-1], width, 20)
            if door is not None:
                apply_action(g, acts[s.action])
                applied = max(applied, s.action + 1)
                world.sync(g)
            if cons is not None and not _carried_on(segs, k):
                p.removeConstraint(cons, physicsClientId=cid)
                cons = None
                ob = bs.body[s.holding.object]
                for f in world.finger_link_ids:
                    p.setCollisionFilterPair(body, ob, f, -1, 1, physicsClientId=cid)
                drive(s.path[-1], robot.max_width, 30)  # let go
                held = set()
                j = _served_place(acts, s)
                a = None if j is None else acts[j]
                if a is not None:
                    for o in [a.object, *g.descendants(a.object)]:
                        reference[o] = np.array(g.pose[o])
                        reported.discard(o)
                    apply_action(g, a)
                    for o in g.subtree(a.object):
                        reference[o] = np.array(g.pose[o])
                    applied = max(applied, j + 1)
                drive(s.path[-1], robot.max_width, SETTLE)
            check(s.action)
        report.final_poses = bs.poses()
    return report
