"""Rules M1-M5 of a trajectory (motion.md, "Rules for a trajectory"): ``cgplus check --trajectory``.

Only a ``solved`` trajectory can be valid: a failed one is reported as what it
is (``unreachable at action 4: ...``), with whatever its segments break.

The plan is replayed on a copy of the scene and the segments alongside it,
every straight piece of a path cut at most :attr:`MTOL.step` rad apart
(:func:`cgplus.tolerances.discretise`). The robot is the check's own reading
of its URDF (:mod:`.arm`): nothing the executor computed, and none of its
collision code, is trusted.

Which segment serves which action: a ``transfer`` holding ``o`` serves the
``pick`` of ``o`` and the ``place`` that follows it, and its ``action`` may
name either; ``open`` / ``close`` serve their action; ``transit``,
``approach`` and ``retreat`` are labelled with the action they lead to or come
from. The scene changes along the replay: before a segment, the actions before
the first one it serves are carried out; a transfer takes its object off its
support at its start and carries out the place at the end of its last piece (a
mobile base carries an object over in consecutive transfers); an ``open`` /
``close`` carries out its action at its end; a ``retreat`` sees its own action
carried out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Plan, apply_action
from ..tolerances import MTOL, discretise
from ..trajectory import MotionStatus, Segment, Trajectory
from .arm import GROUND, ArmModel, Body, body

FAILED = ("unreachable", "timeout")
"""The ``rule`` of the violation that reports a failed trajectory (its status)."""


@dataclass(frozen=True)
class TrajectoryViolation:
    """One broken rule: ``segment`` index, plan ``action``, ``rule`` (M1..M5), the links/objects, the numbers.

    A failed trajectory is one violation whose ``rule`` is its status
    (``unreachable`` / ``timeout``) and whose ``action`` is the first action it
    did not carry out (None: the way home).
    """

    segment: int | None
    action: int | None
    rule: str
    objects: tuple[str, ...]
    message: str

    def __str__(self) -> str:
        if self.rule in FAILED:
            where = "on the way home" if self.action is None else f"at action {self.action}"
            return f"{self.rule} {where}: {self.message}"
        where = "trajectory" if self.segment is None else f"segment {self.segment}"
        if self.action is not None:
            where += f", action {self.action}"
        return f"{where}: {self.rule}: {', '.join(self.objects)}: {self.message}"


def interpolate(path: np.ndarray, step: float = MTOL.step) -> tuple[np.ndarray, np.ndarray]:
    """:func:`cgplus.tolerances.discretise` (kept under this name for callers of the rules)."""
    return discretise(path, step)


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


@dataclass
class _Served:
    """The actions segment ``k`` serves: ``lo`` .. ``hi`` (a transfer: its pick and its place)."""

    lo: int
    hi: int
    pick: int | None = None
    place: int | None = None


def _served(plan: Plan, segs: list[Segment], out: list) -> list[_Served | None]:
    """What each segment serves; M4 violations for a segment that serves nothing it could."""
    acts = plan.actions
    res: list[_Served | None] = []
    for k, s in enumerate(segs):
        a = acts[s.action] if 0 <= s.action < len(acts) else None
        if a is None:
            out.append(TrajectoryViolation(k, s.action, "M4", ("plan",), "names an action the plan does not have"))
            res.append(None)
            continue
        if s.kind == "transfer":
            if s.holding is None:
                out.append(TrajectoryViolation(k, s.action, "M4", ("robot",), "a transfer that holds nothing"))
                res.append(None)
                continue
            o = s.holding.object
            i = j = None
            if a.type == "pick" and a.object == o:
                i = s.action
                j = next((x for x in range(i + 1, len(acts)) if acts[x].object == o), None)
                j = j if j is not None and acts[j].type == "place" else None
            elif a.type == "place" and a.object == o:
                j = s.action
                i = next((x for x in range(j - 1, -1, -1) if acts[x].object == o), None)
                i = i if i is not None and acts[i].type == "pick" else None
            if i is None or j is None:
                out.append(
                    TrajectoryViolation(
                        k, s.action, "M4", (o,), f"a transfer holding {o} must serve the pick or the place of {o}"
                    )
                )
                res.append(None)
                continue
            res.append(_Served(i, j, i, j))
            continue
        if s.holding is not None:
            out.append(TrajectoryViolation(k, s.action, "M4", (s.holding.object,), f"a {s.kind} segment holds"))
        if s.kind in ("open", "close") and a.type != s.kind:
            out.append(TrajectoryViolation(k, s.action, "M5", (a.object,), f"a {s.kind} segment serves a {a.type}"))
            res.append(None)
            continue
        res.append(_Served(s.action, s.action))
    return res


def _chained(segs, served, k: int, step: int) -> bool:
    """Whether transfer ``k`` continues the one before (``step`` -1) or into the one after (+1): a mobile base."""
    n = k + step
    if not 0 <= n < len(segs) or served[k] is None or served[n] is None:
        return False
    a, b = segs[k], segs[n]
    return (
        b.kind == "transfer"
        and a.kind == "transfer"
        and b.holding.object == a.holding.object
        and served[n].pick == served[k].pick
    )


def _carried_out(scene: ContactGraph, plan: Plan, segs, served) -> list[int]:
    """Indices of the plan's actions that the segments do not carry out (M4)."""
    acts = plan.actions
    picked = {sv.pick for sv in served if sv is not None and sv.pick is not None}
    swept = {s.action for s, sv in zip(segs, served) if sv is not None and s.kind in ("open", "close")}
    missing = []
    for x, a in enumerate(acts):
        if a.type == "pick" and x not in picked:
            missing.append(x)
        elif a.type == "place":
            i = next((y for y in range(x - 1, -1, -1) if acts[y].object == a.object), None)
            if i is None or acts[i].type != "pick" or i not in picked:
                missing.append(x)
        elif a.type in ("open", "close"):
            node = scene.nodes.get(a.object)
            if node is not None and node.joint is not None and x not in swept:
                missing.append(x)
    return missing


def actions_not_carried_out(scene: ContactGraph, plan: Plan, traj: Trajectory) -> list[int]:
    """Indices of the plan's actions that no segment of ``traj`` carries out (M4's reading, without geometry)."""
    return _carried_out(scene, plan, traj.segments, _served(plan, traj.segments, []))


def check_trajectory(scene: ContactGraph, plan: Plan, traj: Trajectory, robot=None) -> list[TrajectoryViolation]:
    """Every violation of M1-M5 by ``traj`` executing ``plan`` on ``scene`` (empty: valid).

    Parameters
    ----------
    scene : ContactGraph
        The initial scene; its ``robot`` unless ``robot`` is given.
    plan : Plan
    traj : cgplus.trajectory.Trajectory
    """
    robot = robot if robot is not None else scene.robot
    if robot is None:
        return [TrajectoryViolation(None, None, "M1", ("robot",), "the scene has no robot")]
    out: list[TrajectoryViolation] = []
    home = np.asarray(robot.home, float)
    acts = plan.actions
    segs = traj.segments
    solved = traj.status is MotionStatus.SOLVED
    served = _served(plan, segs, out)
    missing = _carried_out(scene, plan, segs, served)
    if not solved:
        first = missing[0] if missing else None
        out.insert(
            0,
            TrajectoryViolation(
                None, first, MotionStatus(traj.status).value, ("robot",), traj.reason or "no reason given"
            ),
        )
    else:
        for x in missing:
            a = acts[x]
            what = "no transfer serves it" if a.type in ("pick", "place") else f"no {a.type} segment serves it"
            out.append(TrajectoryViolation(None, x, "M4", (a.object,), f"{a} is not carried out: {what}"))
    # -- order: the segments follow the plan ---------------------------------------------
    last = -1
    for k, sv in enumerate(served):
        if sv is None:
            continue
        if sv.hi < last:  # a transfer spans its pick and its place: either may have been named before it
            out.append(
                TrajectoryViolation(
                    k, segs[k].action, "M4", ("plan",), f"serves action {sv.hi} after action {last} was carried out"
                )
            )
        last = max(last, sv.lo)
    _continuity(out, segs, home, solved)
    _limits(out, segs, robot)
    _replay(out, scene, plan, segs, served, robot)
    return out


def _continuity(out, segs, home, solved) -> None:
    """M1: from home, without jumps, home across a change of base, and home at the end."""
    tol = MTOL.joint
    prev = None
    for k, s in enumerate(segs):
        if prev is None or s.base != prev.base:
            gap = float(np.max(np.abs(s.start - home)))
            if gap > tol:
                why = "the first waypoint" if prev is None else f"after a change of base ({prev.base} -> {s.base}) it"
                out.append(TrajectoryViolation(k, s.action, "M1", ("robot",), f"{why} is {gap:.4f} rad from home"))
            if prev is not None:
                back = float(np.max(np.abs(prev.end - home)))
                if back > tol:
                    out.append(
                        TrajectoryViolation(
                            k - 1, prev.action, "M1", ("robot",), f"leaves base {prev.base} {back:.4f} rad from home"
                        )
                    )
        else:
            gap = float(np.max(np.abs(s.start - prev.end)))
            if gap > tol:
                out.append(
                    TrajectoryViolation(
                        k, s.action, "M1", ("robot",), f"starts {gap:.4f} rad from where segment {k - 1} ended"
                    )
                )
        prev = s
    if solved and segs:
        gap = float(np.max(np.abs(segs[-1].end - home)))
        if gap > tol:
            out.append(
                TrajectoryViolation(
                    len(segs) - 1, segs[-1].action, "M1", ("robot",), f"the last waypoint is {gap:.4f} rad from home"
                )
            )


def _limits(out, segs, robot) -> None:
    """M2 at the waypoints (a straight piece between two points inside the limits box stays inside)."""
    lo, hi = robot.limits
    names = robot.joint_names
    for k, s in enumerate(segs):
        bad = (s.path < lo - MTOL.limit) | (s.path > hi + MTOL.limit)
        for w, j in zip(*np.nonzero(bad)):
            v = s.path[w, j]
            out.append(
                TrajectoryViolation(
                    k, s.action, "M2", (names[j],), f"waypoint {w}: {v:.4f} outside [{lo[j]:.4f}, {hi[j]:.4f}]"
                )
            )
            break  # one per segment is enough to read


def _scene_bodies(g: ContactGraph, skip: set[str]) -> dict[str, Body]:
    from ..graph.articulation import primitive_frames

    out = {}
    for o, node in g.nodes.items():
        if o == ROOT or o in skip or not node.primitives or o not in g.pose:
            continue
        out[o] = body(o, node.primitives, primitive_frames(g, o))
    return out


_AXES = np.vstack([np.eye(3), -np.eye(3)])


def _boxes_along(prim, frames: np.ndarray) -> np.ndarray:
    """World boxes ``(m, 2, 3)`` of primitive ``prim`` at each of ``frames`` ``(m, 4, 4)`` (exact, as ``aabb``)."""
    R = frames[:, :3, :3]
    m = len(frames)
    sup = prim.support(np.matmul(_AXES[None], R).reshape(-1, 3)).reshape(m, 6)
    t = frames[:, :3, 3]
    return np.stack([t - sup[:, 3:], t + sup[:, :3]], axis=1)


def _overlap(amin, amax, bmin, bmax) -> np.ndarray:
    return np.all((amin <= bmax) & (amax >= bmin), axis=-1)


@dataclass
class _Mover:
    """A body that moves along a segment: a held piece (against everything) or a door's part (against the arm)."""

    owner: str
    prim: object
    frames: np.ndarray
    held: bool


class _Replay:
    """The M3 collision test of a segment's configurations, all at once, against the replayed scene."""

    def __init__(self, arm: ArmModel):
        self.arm = arm
        shapes = arm.shapes
        boxes = [np.vstack([s.points.min(axis=0), s.points.max(axis=0)]) for s in shapes]
        self.corners = np.array(
            [[[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)] for b in boxes]
        )
        self.owner = [s.owner for s in shapes]
        self.root = np.array([s.owner == arm.root for s in shapes])
        self.centre = np.array([(b[0] + b[1]) / 2 for b in boxes])
        self.radius = np.array([np.linalg.norm(s.points - c, axis=1).max() for s, c in zip(shapes, self.centre)])

    def set_scene(self, bodies: dict[str, Body], skip: set[str] = frozenset()) -> None:
        """The static scene of a segment: every primitive of ``bodies`` but those of ``skip`` (they move)."""
        self.owners, self.prims, self.frames, boxes = [], [], [], []
        for o, b in bodies.items():
            if o in skip:
                continue
            for p, T, bx in zip(b.prims, b.frames, b.boxes):
                self.owners.append(o)
                self.prims.append(p)
                self.frames.append(T)
                boxes.append(bx)
        self.boxes = np.array(boxes).reshape(-1, 2, 3)

    def segment(self, poses: dict[str, np.ndarray], movers: list[_Mover], exempt: set, zone: set, near_end):
        """The deepest penetration of each pair along the configurations: ``{(a, b): (distance, index)}``.

        ``poses``: each link's ``(m, 4, 4)`` poses; ``exempt``: pairs allowed to touch; ``zone``: pairs
        allowed to touch where ``near_end`` ``(m,)`` holds (the held object and its support).
        """
        arm, pen = self.arm, -MTOL.penetration
        shapes = arm.shapes
        frames = np.stack([poses[s.owner] @ s.local for s in shapes], axis=1)  # (m, S, 4, 4)
        wc = np.einsum("msij,skj->mski", frames[:, :, :3, :3], self.corners) + frames[:, :, None, :3, 3]
        smin, smax = wc.min(axis=2), wc.max(axis=2)  # (m, S, 3)
        worst: dict[tuple[str, str], tuple[float, int]] = {}

        def hit(a: str, b: str, d: float, i: int) -> None:
            if d < pen and ((a, b) not in worst or d < worst[(a, b)][0]):
                worst[(a, b)] = (d, i)

        # the links against the static scene: only what the segment's links come near
        if len(self.boxes):
            lo, hi = smin.min(axis=(0, 1)), smax.max(axis=(0, 1))
            near = np.nonzero(_overlap(self.boxes[:, 0], self.boxes[:, 1], lo, hi))[0]
            if len(near):
                allowed = np.array([[(la, self.owners[b]) in exempt for b in near] for la in self.owner])
                nb = self.boxes[near]
                ov = _overlap(smin[:, :, None], smax[:, :, None], nb[None, None, :, 0], nb[None, None, :, 1])
                seen: dict[tuple, float] = {}  # a link that does not move (the base) is measured once
                for i, a, k in zip(*np.nonzero(ov & ~allowed[None])):
                    b = near[k]
                    key = (a, b, frames[i, a].tobytes())
                    d = seen.get(key)
                    if d is None:
                        d = seen[key] = arm.distance(
                            shapes[a].geometry, frames[i, a], self.prims[b].collision_geometry, self.frames[b]
                        )
                    hit(self.owner[a], self.owners[b], d, int(i))
        # the links against the ground (the base link stands on it)
        for i, a in zip(*np.nonzero((smin[:, :, 2] < pen) & ~self.root[None])):
            la = self.owner[a]
            if (la, GROUND) in exempt:
                continue
            F = frames[i, a]
            hit(la, GROUND, float((shapes[a].points @ F[:3, :3].T + F[:3, 3])[:, 2].min()), int(i))
        # the links against each other
        if len(arm.self_pairs):
            A, B = arm.self_pairs[:, 0], arm.self_pairs[:, 1]
            # bounding spheres first: most pairs whose boxes overlap are still apart
            c = np.einsum("msij,sj->msi", frames[:, :, :3, :3], self.centre) + frames[:, :, :3, 3]
            apart = np.linalg.norm(c[:, A] - c[:, B], axis=-1) > self.radius[A] + self.radius[B]
            close = _overlap(smin[:, A], smax[:, A], smin[:, B], smax[:, B]) & ~apart
            for i, k in zip(*np.nonzero(close)):
                a, b = A[k], B[k]
                d = arm.distance(shapes[a].geometry, frames[i, a], shapes[b].geometry, frames[i, b])
                hit(self.owner[a], self.owner[b], d, int(i))
        # what moves: held pieces against the scene, the ground and the links; a door's part against the links
        for mv in movers:
            o, prim = mv.owner, mv.prim
            box = _boxes_along(prim, mv.frames)  # (m, 2, 3)
            ov = _overlap(smin, smax, box[:, None, 0], box[:, None, 1])  # (m, S)
            for i, a in zip(*np.nonzero(ov)):
                la = self.owner[a]
                if (la, o) in exempt:
                    continue
                d = arm.distance(shapes[a].geometry, frames[i, a], prim.collision_geometry, mv.frames[i])
                hit(la, o, d, int(i))
            if not mv.held:
                continue
            for i in np.nonzero(box[:, 0, 2] < pen)[0]:
                if (o, GROUND) in exempt or ((o, GROUND) in zone and near_end[i]):
                    continue
                hit(o, GROUND, float(box[i, 0, 2]), int(i))
            if len(self.boxes):
                ov = _overlap(box[:, None, 0], box[:, None, 1], self.boxes[None, :, 0], self.boxes[None, :, 1])
                for i, b in zip(*np.nonzero(ov)):
                    ob = self.owners[b]
                    if (o, ob) in exempt or ((o, ob) in zone and near_end[i]):
                        continue
                    T = mv.frames[i]
                    d = arm.distance(prim.collision_geometry, T, self.prims[b].collision_geometry, self.frames[b])
                    hit(o, ob, d, int(i))
        return worst


_ARMS: dict[tuple, ArmModel] = {}


def _arm_model(robot) -> ArmModel:
    """The check's reading of ``robot``'s URDF, read once per URDF file, tool and fingers."""
    key = (robot.urdf_path, robot.tool_link, tuple(robot.finger_links), float(robot.max_width))
    if key not in _ARMS:
        if len(_ARMS) > 8:
            _ARMS.clear()
        try:
            _ARMS[key] = ArmModel(robot)
        except (ValueError, OSError) as exc:  # a collision mesh missing or unreadable: the robot is bad input
            raise InputError(f"the robot's URDF cannot be read for the check: {exc}", path="$.robot.urdf") from None
    return _ARMS[key]


def _replay(out, scene, plan, segs, served, robot) -> None:
    """M3-M5 along the segments, the plan carried out alongside."""
    acts = plan.actions
    arm = _arm_model(robot)
    rep = _Replay(arm)
    fingers = set(robot.finger_links)
    g = scene.copy()
    applied = 0

    def apply_until(n: int) -> None:
        nonlocal applied
        while applied < min(n, len(acts)):
            apply_action(g, acts[applied])
            applied += 1

    carrying: tuple | None = None  # (object, [(piece owner, primitive, frame in the object frame)], support)
    for k, s in enumerate(segs):
        sv = served[k]
        if sv is None:
            continue
        a = acts[s.action]
        base = robot.bases[s.base] if 0 <= s.base < len(robot.bases) else robot.bases[0]
        qs, where = discretise(s.path)
        poses = arm.link_poses_batch(qs, base, s.gripper)
        tools = poses[robot.tool_link]
        grasped = None
        supports: set[str] = set()
        movers: list[_Mover] = []
        near_end = np.zeros(len(qs), bool)
        held_names: set[str] = set()
        if s.kind == "transfer":
            o = s.holding.object
            grasped = o
            if not _chained(segs, served, k, -1) or carrying is None or carrying[0] != o:
                apply_until(sv.pick)
                if o not in g.nodes:
                    continue
                src = acts[sv.pick].source or g.parent.get(o)  # the pick's support (a segment before may have taken it)
                T_o = g.pose[o]
                _m4_start(out, k, s, g, tools[0] @ s.holding.grasp, o, robot)
                pieces = []
                for d in [o, *g.descendants(o)]:
                    rel = tf.inverse(T_o) @ g.pose[d]
                    pieces += [(d, p, rel @ p.frame) for p in g.nodes[d].primitives]
                if g.parent.get(o) is not None:
                    apply_action(g, acts[sv.pick])  # off its support
                applied = max(applied, sv.pick + 1)
                carrying = (o, pieces, src)
            o, pieces, src = carrying
            place = acts[sv.place]
            supports = {GROUND if x == ROOT else x for x in {src, place.target} - {None}}
            held_names = {d for d, _, _ in pieces}
            T_obj = tools @ s.holding.grasp
            movers = [_Mover(d, p, T_obj @ F, True) for d, p, F in pieces]
            x = T_obj[:, :3, 3]
            near_end = (np.linalg.norm(x - x[0], axis=1) <= MTOL.support_zone) | (
                np.linalg.norm(x - x[-1], axis=1) <= MTOL.support_zone
            )
        else:
            carrying = None
            apply_until(s.action + 1 if s.kind == "retreat" else s.action)
            if s.kind in ("approach", "retreat"):
                grasped = a.object
        # the contacts motion.md allows (M3): fingers and what they grasp, the held object and its support
        exempt = set()
        if grasped is not None and s.kind in ("approach", "retreat", "transfer"):
            exempt |= {(f, grasped) for f in fingers}
        if s.kind in ("open", "close"):
            exempt |= {(f, a.object) for f in fingers}
        zone = {(x, y) for x in held_names for y in supports}
        bodies = _scene_bodies(g, held_names)
        skip: set[str] = set()
        if s.kind in ("open", "close"):
            sweep = _sweep(out, k, s, a, g, arm, base, robot, tools)
            if sweep is not None:
                skip, parts = _moving_parts(g, a.object, sweep)
                movers += parts
        rep.set_scene(bodies, skip)
        for (x, y), (d, i) in rep.segment(poses, movers, exempt, zone, near_end).items():
            out.append(
                TrajectoryViolation(
                    k,
                    s.action,
                    "M3",
                    (x, y),
                    f"penetrate by {-d * 1000:.1f} mm (limit 1 mm) at waypoint {where[i]:.2f}",
                )
            )
        if s.kind == "transfer" and not _chained(segs, served, k, +1):
            _m4_end(out, k, s, acts[sv.place], tools[-1] @ s.holding.grasp)
            apply_until(sv.place + 1)
            carrying = None
        if s.kind in ("open", "close"):
            apply_until(s.action + 1)


def _moving_parts(g: ContactGraph, obj: str, values: list[float]) -> tuple[set[str], list[_Mover]]:
    """What a joint moves along a sweep (joint values ``values``): their names, and each piece's frames.

    The whole object of a door is taken out of the static scene; its pieces
    come back as movers (the fixed ones do not move). A drawer moves with
    everything in it.
    """
    from ..graph.articulation import joint_transform, joint_value, primitive_frames

    j = g.nodes[obj].joint
    frames = np.array([primitive_frames(g, obj, q) for q in values])  # (m, n_prims, 4, 4)
    out = [_Mover(obj, p, frames[:, i], False) for i, p in enumerate(g.nodes[obj].primitives)]
    names = {obj}
    if j.moves_all:
        T0 = g.pose[obj]
        J0 = tf.inverse(joint_transform(j, joint_value(g, obj)))
        delta = np.array([T0 @ J0 @ joint_transform(j, q) @ tf.inverse(T0) for q in values])
        for d in g.descendants(obj):
            names.add(d)
            for p in g.nodes[d].primitives:
                out.append(_Mover(d, p, delta @ (g.pose[d] @ p.frame), False))
    return names, out


def _m4_start(out, k, s, g, T_obj, o, robot) -> None:
    dp, da = tf.pose_distance(T_obj, g.pose[o])
    if dp > MTOL.grasp_pos or da > MTOL.grasp_angle:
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
    if width > robot.max_width + MTOL.width:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M4",
                (robot.tool_link, o),
                f"{width * 1000:.1f} mm between the fingers, the gripper opens {robot.max_width * 1000:.1f} mm",
            )
        )


def _m4_end(out, k, s, place, T_obj) -> None:
    dp, da = tf.pose_distance(T_obj, place.pose)
    if dp > MTOL.grasp_pos or da > MTOL.grasp_angle:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M4",
                (s.holding.object,),
                f"ends {dp * 1000:.1f} mm, {math.degrees(da):.1f} deg from the place pose (limits 2 mm, 2 deg)",
            )
        )


def _finger_gap(T: np.ndarray, depth: float, points: np.ndarray) -> np.ndarray:
    """Distances (m) of ``points`` ``(m, 3)`` from the segment from the tool origin ``T`` to ``depth`` along its z."""
    d = np.atleast_2d(np.asarray(points, float)) - T[:3, 3]
    z = T[:3, 2]
    t = np.clip(d @ z, 0.0, depth)
    return np.linalg.norm(d - t[:, None] * z, axis=1)


def _sweep(out, k, s, a, g, arm, base, robot, tools) -> list[float] | None:
    """M5 for an ``open`` / ``close`` segment; the joint value along it (the part follows the handle in the fingers).

    Returns None when the object has no joint with a handle (a symbolic door: M5 is not about it).
    """
    from ..graph.articulation import handle_world, joint_value

    node = g.nodes.get(a.object)
    if node is None or node.joint is None or node.joint.handle is None:
        return None
    j = node.joint
    q0 = joint_value(g, a.object)
    q1 = j.opened if a.type == "open" else 0.0
    grid = np.linspace(q0, q1, 121)
    handles = np.array([handle_world(g, a.object, q) for q in grid])
    gap = float(_finger_gap(tools[0], robot.depth, handles[0])[0])
    if gap > MTOL.handle:
        out.append(
            TrajectoryViolation(
                k,
                s.action,
                "M5",
                (robot.tool_link, a.object),
                f"starts with the handle {gap * 1000:.1f} mm from between the fingers (limit 10 mm)",
            )
        )
    gap = float(_finger_gap(tools[-1], robot.depth, handles[-1])[0])
    if gap > MTOL.handle:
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
    rel = tf.inverse(tools[0]) @ np.append(handles[0], 1.0)
    return [float(grid[int(np.argmin(np.linalg.norm(handles - (T @ rel)[:3], axis=1)))]) for T in tools]
