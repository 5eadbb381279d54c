"""Rules M1-M5 of a trajectory (motion.md, "Rules for a trajectory"): ``cgplus check --trajectory``.

The plan is replayed on a copy of the scene and the segments alongside it,
every straight piece of a path cut at most :data:`STEP` rad apart (max over
the joints). The robot is rebuilt from its URDF in a PyBullet client of its
own; nothing the executor computed is trusted.

When the scene changes along the replay: a ``transfer`` holding ``o`` first
carries out the plan's actions before its own (the pick of ``o``), and carries
out its own action (the place) at its end; an ``open`` / ``close`` segment
carries out its action at its end; every other segment sees the actions before
its own carried out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Plan, apply_action

STEP = 0.01
"""rad: interpolation of straight pieces (M3)."""
JOINT_TOL = 1e-3
"""rad: continuity between segments (M1)."""
LIMIT_TOL = 1e-9
PENETRATION = 1e-3
"""m: deepest allowed penetration (M3)."""
SUPPORT_ZONE = 0.02
"""m: the held object may touch its support within this of the transfer's ends (M3)."""
GRASP_POS, GRASP_ANGLE = 2e-3, math.radians(2.0)
"""M4 tolerances."""
HANDLE_TOL = 0.01
"""m: M5, the handle within this of the finger segment."""


@dataclass(frozen=True)
class TrajectoryViolation:
    """One broken rule: ``segment`` index, plan ``action``, ``rule`` (M1..M5), the links/objects, the numbers."""

    segment: int | None
    action: int | None
    rule: str
    objects: tuple[str, ...]
    message: str

    def __str__(self) -> str:
        where = "trajectory" if self.segment is None else f"segment {self.segment}"
        if self.action is not None:
            where += f", action {self.action}"
        return f"{where}: {self.rule}: {', '.join(self.objects)}: {self.message}"


def interpolate(path: np.ndarray, step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """Configurations along ``path`` at most ``step`` apart, and their position as waypoint index + fraction."""
    path = np.asarray(path, float)
    qs, where = [path[0]], [0.0]
    for k, (a, b) in enumerate(zip(path[:-1], path[1:])):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step - 1e-12)))
        for i in range(1, n + 1):
            qs.append(a + (b - a) * (i / n))
            where.append(k + i / n)
    return np.array(qs), np.array(where)


def _extent(node, T_tool_obj: np.ndarray, axis: np.ndarray) -> float:
    """Extent of ``node``'s geometry along the tool-frame ``axis`` when held at ``T_tool_obj``."""
    u = T_tool_obj[:3, :3].T @ axis  # the axis in the object frame
    hi = lo = -np.inf
    for p in node.primitives:
        F = p.frame
        d = F[:3, :3].T @ u
        hi = max(hi, float(F[:3, 3] @ u + p.support(d[None])[0]))
        lo = max(lo, float(-F[:3, 3] @ u + p.support(-d[None])[0]))
    return hi + lo


def check_trajectory(scene: ContactGraph, plan: Plan, traj, robot=None) -> list[TrajectoryViolation]:
    """Every violation of M1-M5 by ``traj`` executing ``plan`` on ``scene``.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene; its ``robot`` unless ``robot`` is given.
    plan : Plan
    traj : cgplus.trajectory.Trajectory
    """
    from ..motion.world import GROUND, RobotWorld

    robot = robot if robot is not None else scene.robot
    if robot is None:
        return [TrajectoryViolation(None, None, "M1", ("robot",), "the scene has no robot")]
    out: list[TrajectoryViolation] = []
    home = np.asarray(robot.home, float)
    acts = plan.actions
    segs = traj.segments
    # -- M1 continuity ---------------------------------------------------------------
    if traj.solved and acts and not segs:
        out.append(TrajectoryViolation(None, None, "M1", ("robot",), "a solved trajectory without segments"))
    prev = None
    for k, s in enumerate(segs):
        if prev is None or s.base != prev.base:
            gap = float(np.max(np.abs(s.start - home)))
            if gap > JOINT_TOL:
                why = "the first waypoint" if prev is None else f"after a change of base ({prev.base} -> {s.base}) it"
                out.append(
                    TrajectoryViolation(
                        k, s.action, "M1", ("robot",), f"{why} is {gap:.4f} rad from home (limit 0.001)"
                    )
                )
            if prev is not None:
                back = float(np.max(np.abs(prev.end - home)))
                if back > JOINT_TOL:
                    out.append(
                        TrajectoryViolation(
                            k - 1, prev.action, "M1", ("robot",), f"leaves base {prev.base} {back:.4f} rad from home"
                        )
                    )
        else:
            gap = float(np.max(np.abs(s.start - prev.end)))
            if gap > JOINT_TOL:
                out.append(
                    TrajectoryViolation(
                        k,
                        s.action,
                        "M1",
                        ("robot",),
                        f"starts {gap:.4f} rad from where segment {k - 1} ended (limit 0.001)",
                    )
                )
        prev = s
    if traj.solved and segs:
        gap = float(np.max(np.abs(segs[-1].end - home)))
        if gap > JOINT_TOL:
            out.append(
                TrajectoryViolation(
                    len(segs) - 1, segs[-1].action, "M1", ("robot",), f"the last waypoint is {gap:.4f} rad from home"
                )
            )
    # -- M2 limits ---------------------------------------------------------------------
    lo, hi = robot.limits
    names = robot.joint_names
    for k, s in enumerate(segs):
        below = s.path < lo - LIMIT_TOL
        above = s.path > hi + LIMIT_TOL
        for w, j in zip(*np.nonzero(below | above)):
            v = s.path[w, j]
            out.append(
                TrajectoryViolation(
                    k, s.action, "M2", (names[j],), f"waypoint {w}: {v:.4f} outside [{lo[j]:.4f}, {hi[j]:.4f}]"
                )
            )
            break  # one per segment is enough to read
    # -- M3-M5 by replay ------------------------------------------------------------
    g = scene.copy()
    applied = 0

    def apply_until(n: int) -> None:
        nonlocal applied
        while applied < min(n, len(acts)):
            apply_action(g, acts[applied])
            applied += 1

    fingers = set(robot.finger_links)
    with RobotWorld(scene, robot) as world:
        for k, s in enumerate(segs):
            a = acts[s.action] if s.action < len(acts) else None
            if s.kind == "transfer" or s.kind in ("open", "close"):
                apply_until(s.action)
            elif s.kind == "retreat":
                apply_until(s.action + 1)
            else:
                apply_until(s.action)
            world.release()
            world.set_base(s.base)
            world.sync(g)
            if s.gripper is not None:
                world.set_gripper(s.gripper)
            grasped = None
            if s.kind in ("approach", "retreat") and a is not None:
                grasped = a.object
            qs, where = interpolate(s.path)
            held: set[str] = set()
            supports: set[str] = set()
            start_pos = end_pos = None
            if s.holding is not None:
                o = s.holding.object
                grasped = o
                if o not in g.nodes:
                    continue
                picks = [x for x in acts[: s.action] if x.type == "pick" and x.object == o]
                src = picks[-1].source if picks else g.parent.get(o)
                if g.parent.get(o) is not None:  # the plan has not picked it: the transfer takes it anyway
                    g.detach(o)
                supports = {x for x in (src, a.target if a is not None and a.type == "place" else None) if x}
                supports = {GROUND if x == ROOT else x for x in supports}
                world.set_q(qs[0])
                T0 = world.tool_pose()
                if not _chained(segs, k, -1):  # a mobile base carries it over in several transfers
                    _m4_start(out, k, s, g, world, T0, o, robot)
                world.hold(g, o, s.holding.grasp)
                held = {o, *g.descendants(o)}
                start_pos = (T0 @ s.holding.grasp)[:3, 3]
                world.set_q(qs[-1])
                end_pos = (world.tool_pose() @ s.holding.grasp)[:3, 3]
            sweep = None
            if s.kind in ("open", "close") and a is not None:
                sweep = _sweep(out, k, s, a, g, world, robot, qs)
            worst: dict[tuple[str, str], tuple[float, float]] = {}
            for n_q, (q, w) in enumerate(zip(qs, where)):
                world.set_q(q)
                if sweep is not None:
                    world.set_door(g, a.object, sweep[n_q])
                for c in world.contacts(-PENETRATION):
                    pair = (c.a, c.b)
                    if (
                        c.a in fingers
                        and (c.b == grasped or c.b in held)
                        and s.kind in ("approach", "retreat", "transfer")
                    ):
                        continue
                    if c.a in held and c.b in supports:
                        x = (world.link_pose(world.tool) @ s.holding.grasp)[:3, 3]
                        if min(np.linalg.norm(x - start_pos), np.linalg.norm(x - end_pos)) <= SUPPORT_ZONE:
                            continue
                    if s.kind in ("open", "close") and c.a in fingers and a is not None and c.b == a.object:
                        continue
                    if pair not in worst or c.distance < worst[pair][0]:
                        worst[pair] = (c.distance, w)
            for (x, y), (d, w) in worst.items():
                out.append(
                    TrajectoryViolation(
                        k, s.action, "M3", (x, y), f"penetrate by {-d * 1000:.1f} mm (limit 1 mm) at waypoint {w:.2f}"
                    )
                )
            if s.holding is not None and not _chained(segs, k, +1):
                world.set_q(qs[-1])
                T_end = world.tool_pose() @ s.holding.grasp
                _m4_end(out, k, s, a, T_end)
                if a is not None and a.type == "place" and a.object == s.holding.object:
                    apply_until(s.action + 1)
            if s.kind in ("open", "close"):
                apply_until(s.action + 1)
    return out


def _chained(segs, k: int, step: int) -> bool:
    """Whether the transfer ``segs[k]`` continues (``step`` -1: from the one before; +1: into the one after).

    A mobile base carries an object between stations in consecutive transfers
    of the same object and action: M4 applies at the start of the first and
    the end of the last.
    """
    n = k + step
    if not 0 <= n < len(segs):
        return False
    a, b = segs[k], segs[n]
    return (
        b.kind == "transfer"
        and b.holding is not None
        and a.holding is not None
        and b.holding.object == a.holding.object
        and b.action == a.action
    )


def _m4_start(out, k, s, g, world, T_tool, o, robot) -> None:
    T_obj = T_tool @ s.holding.grasp
    dp, da = tf.pose_distance(T_obj, g.pose[o])
    if dp > GRASP_POS or da > GRASP_ANGLE:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M4",
                (robot.tool_link, o),
                f"at the start tool x grasp is {dp * 1000:.1f} mm, {math.degrees(da):.1f} deg from {o}'s pose "
                "(limits 2 mm, 2 deg)",
            )
        )
    width = _extent(g.nodes[o], s.holding.grasp, np.array([0.0, 1.0, 0.0]))
    if width > robot.max_width + 1e-6:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M4",
                (robot.tool_link, o),
                f"{width * 1000:.1f} mm between the fingers, the gripper opens {robot.max_width * 1000:.1f} mm",
            )
        )


def _m4_end(out, k, s, a, T_obj) -> None:
    o = s.holding.object
    if a is None or a.type != "place" or a.object != o:
        out.append(TrajectoryViolation(k, s.action, "M4", (o,), "a transfer must serve the place of the held object"))
        return
    dp, da = tf.pose_distance(T_obj, a.pose)
    if dp > GRASP_POS or da > GRASP_ANGLE:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M4",
                (o,),
                f"ends {dp * 1000:.1f} mm, {math.degrees(da):.1f} deg from the place pose (limits 2 mm, 2 deg)",
            )
        )


def _finger_gap(world, robot, points: np.ndarray) -> np.ndarray:
    """Distances (m) of ``points`` ``(m, 3)`` from the segment from the tool origin to ``depth`` along its z axis."""
    T = world.link_pose(world.tool)
    d = np.atleast_2d(np.asarray(points, float)) - T[:3, 3]
    z = T[:3, 2]
    t = np.clip(d @ z, 0.0, robot.depth)
    return np.linalg.norm(d - t[:, None] * z, axis=1)


def _sweep(out, k, s, a, g, world, robot, qs) -> list[float] | None:
    """M5 for an ``open`` / ``close`` segment; the joint value along it (the part follows the handle in the fingers).

    Returns None when the object has no joint with a handle (a symbolic door: M5 is not about it).
    """
    from ..graph.articulation import handle_world, joint_value

    node = g.nodes.get(a.object)
    if a.type != s.kind:
        out.append(TrajectoryViolation(k, s.action, "M5", (a.object,), f"a {s.kind} segment serves a {a.type} action"))
        return None
    if node is None or node.joint is None or node.joint.handle is None:
        return None
    j = node.joint
    q0 = joint_value(g, a.object)
    q1 = j.opened if a.type == "open" else 0.0
    grid = np.linspace(q0, q1, 121)
    handles = np.array([handle_world(g, a.object, q) for q in grid])
    world.set_q(qs[0])
    gap = float(_finger_gap(world, robot, handles[0])[0])
    if gap > HANDLE_TOL:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M5",
                (robot.tool_link, a.object),
                f"starts with the handle {gap * 1000:.1f} mm from between the fingers (limit 10 mm)",
            )
        )
    world.set_q(qs[-1])
    gap = float(_finger_gap(world, robot, handles[-1])[0])
    if gap > HANDLE_TOL:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M5",
                (robot.tool_link, a.object),
                f"ends with the handle {gap * 1000:.1f} mm from between the fingers at the {a.type}ed "
                "configuration (limit 10 mm)",
            )
        )
    # the handle rides in the hand: where it is in the tool frame at the start says where it is later
    world.set_q(qs[0])
    rel = tf.inverse(world.link_pose(world.tool)) @ np.append(handles[0], 1.0)
    values = []
    for q in qs:
        world.set_q(q)
        x = (world.link_pose(world.tool) @ rel)[:3]
        values.append(float(grid[int(np.argmin(np.linalg.norm(handles - x, axis=1)))]))
    return values
