"""The executor: a task plan into arm trajectories (motion.md).

Each ``pick`` is executed together with the ``place`` that follows it: a
grasp must be reachable where the object is picked *and* where it is placed,
from one base station. For every candidate (station, grasp) the executor
solves inverse kinematics at both ends (:mod:`.ik`), then plans

- ``transit``: home or the last retreat to the pre-grasp pose (RRT-Connect),
- ``approach``: the tool straight along its z axis to the grasp,
- ``transfer``: a straight lift, RRT-Connect with the object and its
  descendants riding on the tool, and a straight descent to the place pose,
- ``retreat``: the tool straight back from the placed object,

and, after the last action, a transit home. Alternatives (other grasps, other
stations) are tried before an action is declared unreachable, with a reason
naming what failed: no grasp fits the gripper, no inverse kinematics, or no
collision-free path.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np

from ..constraints import Cause, Failure
from ..errors import InputError, Status
from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Action, Plan
from ..robot import RobotSpec
from ..tolerances import discretise
from ..trajectory import Holding, MotionStatus, Segment, SegmentKind, Trajectory
from ..utils import rng as make_rng
from .articulated import open_close
from .failures import ActionFailure, MotionFailure, OutOfTime
from .grasps import CLEAR, Boxes, Grasp, candidate_grasps, hand_cost, narrowest, order, primitive_boxes, symmetries
from .ik import InverseKinematics
from .planning import RRT_ITERATIONS, plan_joint_path, straight_tool_path, tool_offset, world_offset
from .timing import time_path_with
from .world import GROUND, RobotWorld


@dataclass(frozen=True)
class MotionParams:
    """Distances (m), margins (m) and budgets (s, counts) of the executor."""

    pregrasp: float = 0.08
    """How far back along the tool's z axis the approach starts and the retreat ends."""
    lift: float = 0.05
    """How high the object is lifted straight up after a pick (and lowered before a place)."""
    margin: float = 0.001
    """Robot links keep this clearance from obstacles while planning (PyBullet's hulls of the links are
    about 2 mm fuller than the URDF meshes' hulls the check reads, so this is about 3 mm in the check)."""
    held_margin: float = -0.0005
    """The held object may touch (not sink 1 mm into) its neighbours."""
    self_margin: float = 0.0
    """Two non-adjacent links of the arm may touch, not overlap."""
    query_iterations: int = RRT_ITERATIONS
    """Iterations of RRT-Connect per query (a count: the result depends on the seed, not on the machine)."""
    ik_seeds: int = 8
    """Random restarts of TRAC-IK beyond the home and current seeds."""


FEW_RESTARTS = 2
"""Random IK restarts for a grasp that failed the cheap test (the hand boxes are a coarse model: not none)."""
RETRY_QUERY = 0.2
"""Fraction of ``query_iterations`` each further search of an action gets once one has failed: the first
failure says the way is hard, and one of many candidates rarely needs the full time when others fail."""
BLAME_RATIO = 4
"""A movable object is named as the one in the way when it stopped at least a quarter as many
configurations as the fixture that stopped the most (a shelf's walls stop many; the bottle in front
of the place is what a re-plan can move)."""


@dataclass
class _Candidate:
    base: int
    grasp: Grasp
    q_grasp: np.ndarray
    q_place: np.ndarray
    place_base: int | None = None
    """Another station for the place (a mobile base carries the object over, going home in between)."""


class Executor:
    """Turns the actions of a plan into segments; :func:`execute` is the entry point."""

    def __init__(self, scene: ContactGraph, robot: RobotSpec, params: MotionParams, seed: int, deadline: float | None):
        self.g = scene.copy()
        self.robot = robot
        self.params = params
        self.rng = make_rng(seed)
        self.deadline = deadline
        self.world = RobotWorld(self.g, robot)
        self.ik = InverseKinematics(robot)
        self.lower, self.upper = self.ik.lower, self.ik.upper
        self.fingers = set(robot.finger_links)
        self.q = np.asarray(robot.home, float)
        self.base = 0
        self.segments: list[Segment] = []
        self.t_ik = 0.0
        self.t_motion = 0.0
        self.symmetric_places = False
        self.record: list | None = None
        self.place_poses: dict[int, np.ndarray] = {}
        self.ik_raw = False
        self.stage = "pick"
        self.query_scale = 1.0
        """After a searched path failed for an action, its other candidates search shorter (:data:`RETRY_QUERY`)."""
        self._hand_boxes: Boxes | None = None
        self._grasps: dict[tuple, list[Grasp]] = {}

    def close(self) -> None:
        self.world.close()

    # -- validity -------------------------------------------------------------------
    def _valid_fn(
        self, touch: frozenset = frozenset(), held_touch: frozenset = frozenset(), blame: Counter | None = None
    ) -> Callable:
        """A validity test of configurations for the world's current state.

        ``touch``: objects the fingers may touch; ``held_touch``: objects the held subtree may touch;
        ``blame``: counts, for each refused configuration, the object that stopped it (the ground is not
        counted: nothing can move it).
        """
        world, p = self.world, self.params
        held = {o for o, _ in world.held}
        grasped = world.held[0][0] if world.held else None
        fingers = self.fingers

        def refuse(other: str) -> bool:
            if blame is not None and other != GROUND and other not in held:
                blame[other] += 1
            return False

        def valid(q) -> bool:
            world.set_q(q)
            for c in world.contacts(max(p.margin, 0.0)):
                if c.own:  # the arm against itself (PyBullet's hulls are a little fuller than the check's)
                    if c.distance < p.self_margin:
                        return False
                    continue
                if c.a in held:
                    if c.b in held_touch or c.distance >= p.held_margin:
                        continue
                    return refuse(c.b)
                if c.b in held:  # a robot link near the object it holds (the fingers hold it, not what it carries)
                    if (c.a in fingers and c.b == grasped) or c.distance >= -0.0005:
                        continue
                    return False
                if c.a in fingers and c.b in touch:
                    continue
                if c.distance < p.margin:
                    return refuse(c.b)
            return True

        return valid

    def _time_left(self) -> float:
        return np.inf if self.deadline is None else self.deadline - time.perf_counter()

    def _budget(self) -> float | None:
        """Seconds left of the outer limit (None: none); :class:`_Timeout` when none are."""
        left = self._time_left()
        if left <= 0:
            raise _Timeout()
        return None if not np.isfinite(left) else left

    # -- inverse kinematics -------------------------------------------------------------
    def _ik(self, T: np.ndarray, base: np.ndarray, seeds, valid) -> np.ndarray | None:
        """A valid IK solution at tool pose ``T``, or None; :attr:`ik_raw` tells whether any solution was found."""
        t0 = time.perf_counter()
        self.ik_raw = False
        try:
            tries = [(s, False) for s in seeds] + [
                (self.ik.random_seed(self.rng), True) for _ in range(self.params.ik_seeds)
            ]
            for s, quick in tries:
                if self._time_left() <= 0:  # many failing IK calls add up: the limit holds here too
                    raise _Timeout()
                q = self.ik.solve(T, base, s, quick=quick)
                if q is not None:
                    self.ik_raw = True
                    if valid(q):
                        return q
            return None
        finally:
            self.t_ik += time.perf_counter() - t0

    def _plan(self, valid, a, b) -> np.ndarray:
        if self.record is not None and not self.world.held:  # transit queries, for cgplus bench motion
            self.record.append((self.g.copy(), self.world.base, np.array(a), np.array(b)))
        t0 = time.perf_counter()
        try:
            return plan_joint_path(
                valid,
                a,
                b,
                self.lower,
                self.upper,
                rng=self.rng,
                time_limit=self._budget(),
                iterations=max(1, int(self.params.query_iterations * self.query_scale)),
            )
        except OutOfTime:
            raise _Timeout() from None
        finally:
            self.t_motion += time.perf_counter() - t0

    def _straight(self, base_T, q0, T0, T1, valid) -> np.ndarray:
        t0 = time.perf_counter()
        try:
            path = straight_tool_path(self.ik, base_T, q0, T0, T1)
            for q in discretise(path)[0][1:]:  # at the rules' resolution, not only at the IK waypoints
                if not valid(q):
                    raise MotionFailure("the straight approach is blocked")
            return path
        finally:
            self.t_motion += time.perf_counter() - t0

    def _optional_straight(self, base_T, q0, T0, T1, valid) -> np.ndarray | None:
        """A straight tool move that helps when it can be had (None when it cannot)."""
        try:
            return self._straight(base_T, q0, T0, T1, valid)
        except MotionFailure:
            return None

    # -- actions ---------------------------------------------------------------------
    def _stations(self, points: list[np.ndarray]) -> list[int]:
        d = [sum(float(np.linalg.norm(T[:2, 3] - x[:2])) for x in points) for T in self.robot.bases]
        return sorted(range(len(self.robot.bases)), key=lambda k: (d[k], k))

    def _obstacle_boxes(self, o: str) -> Boxes:
        """Oriented boxes of every primitive in the scene but ``o``'s subtree, and the ground (cheap grasp tests)."""
        from ..graph.articulation import primitive_frames

        g = self.g
        skip = {o, *g.descendants(o)}
        prims, frames = [], []
        for k, node in g.nodes.items():
            if k in skip or k == ROOT or not node.primitives:
                continue
            prims += list(node.primitives)
            frames.append(primitive_frames(g, k))
        boxes = primitive_boxes(prims, np.concatenate(frames) if frames else np.zeros((0, 4, 4)))
        ground = Boxes(np.array([[0.0, 0.0, -0.5]]), np.eye(3)[None], np.array([[50.0, 50.0, 0.5]]))
        return Boxes(
            np.vstack([boxes.center, ground.center]),
            np.concatenate([boxes.axes, ground.axes]),
            np.vstack([boxes.half, ground.half]),
        )

    def _hand(self) -> Boxes:
        """The hand's boxes in the tool frame with the fingers open at ``max_width`` (links' AABBs at home)."""
        if self._hand_boxes is None:
            world = self.world
            world.release()
            world.set_base(self.base)
            world.set_gripper(self.robot.max_width)
            T = world.tool_pose(self.robot.home)
            Ti = tf.inverse(T)
            cs, hs = [], []
            for name in (self.robot.tool_link, *self.robot.finger_links):
                lo, hi = world.p.getAABB(world.body, world.link_index[name], physicsClientId=world.cid)
                corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
                local = tf.apply(Ti, corners)
                a, b = local.min(axis=0), local.max(axis=0)
                cs.append((a + b) / 2)
                hs.append(np.maximum((b - a) / 2 - 0.01, 0.002))  # PyBullet pads each AABB by the contact threshold
            self._hand_boxes = Boxes(np.array(cs), np.repeat(np.eye(3)[None], len(cs), axis=0), np.array(hs))
            world.set_q(self.q)
        return self._hand_boxes

    @contextmanager
    def _restarts(self, clear: bool):
        """IK restarts as set (:attr:`MotionParams.ik_seeds`) for a grasp the cheap tests found clear, else
        :data:`FEW_RESTARTS`: it is tried all the same, for less."""
        saved = self.params
        if not clear:
            self.params = replace(saved, ik_seeds=min(saved.ik_seeds, FEW_RESTARTS))
        try:
            yield
        finally:
            self.params = saved

    def pick_place(self, i: int, pick: Action, j: int, place: Action) -> None:
        """Segments for ``pick`` (action ``i``) and the ``place`` (action ``j``) of the same object.

        Every grasp of the object's geometry is considered, ranked by the
        cheap tests of :func:`.grasps.order` at both ends, and tried in that
        order at each station until one gives a whole pick and place. With
        ``symmetric_places``, a place pose may be turned about the object's
        own symmetry axis (it then fills the same space): the pose chosen is
        recorded in :attr:`place_poses`. A failure names its typed cause
        (:class:`cgplus.constraints.Failure`).
        """
        g, world, o = self.g, self.world, pick.object
        node = g.nodes[o]
        robot = self.robot
        key = _shape_key(node)  # objects of the same shape (ten equal blocks) have the same grasps
        if key not in self._grasps:
            self._grasps[key] = candidate_grasps(node, robot.max_width, robot.depth)
        grasps = self._grasps[key]
        if not grasps:
            why = (
                f"no grasp fits the gripper: {o} is {narrowest(node) * 1000:.0f} mm across at its narrowest, "
                f"the gripper opens {robot.max_width * 1000:.0f} mm"
            )
            raise ActionFailure(why, Failure(i, Cause.NO_GRASP, o, why))
        T_pick = g.pose[o]
        places = [place.pose]
        if self.symmetric_places and not g.descendants(o):
            places += [place.pose @ R for R in symmetries(node)]
        obstacles, hand = self._obstacle_boxes(o), self._hand()
        back = self.params.pregrasp
        cost_pick = hand_cost(grasps, T_pick, hand, obstacles, back, robot.max_width)
        per_place = [hand_cost(grasps, T, hand, obstacles, back, robot.max_width) for T in places]
        usable = order(grasps, T_pick, places, cost_pick, np.min(per_place, axis=0))
        # a grasp whose hand meets a neighbour in the cheap test is still tried, with fewer IK restarts
        index = {id(gr): n for n, gr in enumerate(grasps)}
        clear_pick = {id(gr): cost_pick[index[id(gr)]] <= CLEAR for gr in usable}
        clear_place = [{id(gr): c[index[id(gr)]] <= CLEAR for gr in usable} for c in per_place]
        if not usable:
            why = f"no grasp of {o} approaches from above or the side at both poses"
            raise ActionFailure(why, Failure(i, Cause.NO_GRASP, o, why))
        source = g.parent.get(o)
        tried = _Tries()
        self.query_scale = 1.0
        for k in self._stations([T_pick[:3, 3], place.pose[:3, 3]]):
            base_T = robot.bases[k]
            world.set_base(k)
            for gr in usable:
                with self._restarts(clear_pick[id(gr)]):
                    q_grasp = self._reach_pick(o, gr, base_T, T_pick, tried)
                if q_grasp is None:
                    continue
                for T_place, clear in zip(places, clear_place):
                    if float((T_place[:3, :3] @ gr.approach)[2]) > 0.3:
                        continue
                    with self._restarts(clear[id(gr)]):
                        q_place = self._reach_place(o, gr, base_T, q_grasp, T_place, source, place.target, tried)
                    if q_place is None:
                        continue
                    cand = _Candidate(k, gr, q_grasp, q_place)
                    here = place if T_place is place.pose else replace(place, pose=T_place)
                    try:
                        self._segments_for(i, j, o, cand, base_T, source, here, tried.path)
                        if here is not place:
                            self.place_poses[j] = T_place
                        return
                    except MotionFailure as exc:
                        tried.paths.append(exc.reason)
                        if self.stage == "path":
                            self.query_scale = RETRY_QUERY
                        world.release()
                        world.sync(g)
                        world.set_base(k)
                        if self.stage == "place":  # this tool pose at the place is hopeless, whatever the grasp
                            tried.place_cache[_place_key(k, T_place, gr)] = None
                        elif self.stage == "pick":
                            break
        if len(robot.bases) > 1 and self._carry(i, j, o, usable, places, place, T_pick, source, tried):
            return
        failure = tried.failure(i, j, o, T_pick, place.pose, self.g)
        reason = f"{failure.reason} (tried {len(usable)} grasps from {len(robot.bases)} station(s))"
        raise ActionFailure(reason, replace(failure, reason=reason))

    def _carry(self, i, j, o, usable, places, place, T_pick, source, tried) -> bool:
        """Pick from one station and place from another, carrying the object over (a mobile base)."""
        g, world = self.g, self.world
        for k1 in self._stations([T_pick[:3, 3]]):
            for k2 in self._stations([place.pose[:3, 3]]):
                if k1 == k2:
                    continue
                for gr in usable:
                    world.set_base(k1)
                    q_grasp = self._reach_pick(o, gr, self.robot.bases[k1], T_pick, tried)
                    if q_grasp is None:
                        continue
                    world.set_base(k2)
                    for T_place in places:
                        if float((T_place[:3, :3] @ gr.approach)[2]) > 0.3:
                            continue
                        q_place = self._reach_place_from(o, gr, k1, k2, q_grasp, T_place, source, place.target, tried)
                        if q_place is None:
                            continue
                        here = place if T_place is place.pose else replace(place, pose=T_place)
                        world.set_base(k1)
                        try:
                            self._segments_for(
                                i,
                                j,
                                o,
                                _Candidate(k1, gr, q_grasp, q_place, k2),
                                self.robot.bases[k1],
                                source,
                                here,
                                tried.path,
                            )
                            if here is not place:
                                self.place_poses[j] = T_place
                            return True
                        except MotionFailure as exc:
                            tried.paths.append(f"{exc.reason} (carried to station {k2})")
                            world.release()
                            world.sync(g)
        return False

    def _reach_place_from(self, o, gr, k1, k2, q_grasp, T_place, source, target, tried) -> np.ndarray | None:
        """:meth:`_reach_place` when the grasp was taken at station ``k1`` and the place is done from ``k2``."""
        world = self.world
        key = _place_key(k2, T_place, gr)
        if key in tried.place_cache:
            return tried.place_cache[key]
        world.set_base(k1)
        world.set_gripper(gr.width)
        world.set_q(q_grasp)
        world.hold(self.g, o, gr.pose)
        world.set_base(k2)
        held_touch = frozenset({target, source} - {None, ROOT}) | {GROUND}
        valid = self._valid_fn(touch=frozenset({o}), held_touch=held_touch, blame=tried.place)
        # many (grasp, station, pose) combinations are tried here: fewer random restarts each
        saved, self.params = self.params, replace(self.params, ik_seeds=2)
        try:
            q = self._ik(T_place @ tf.inverse(gr.pose), self.robot.bases[k2], [self.robot.home, q_grasp], valid)
        finally:
            self.params = saved
        tried.place_raw |= self.ik_raw
        tried.place_valid |= q is not None
        world.release()
        world.sync(self.g)
        tried.place_cache[key] = q
        return q

    def _reach_pick(self, o, gr: Grasp, base_T, T_pick, tried: _Tries) -> np.ndarray | None:
        """Collision-free IK at grasp ``gr`` of ``o`` where it is (with a free pre-grasp), or None."""
        g, world = self.g, self.world
        Tt_pick = T_pick @ tf.inverse(gr.pose)
        world.release()
        world.sync(g)
        world.set_gripper(gr.opening(self.robot.max_width, self.robot.clearance))
        valid = self._valid_fn(touch=frozenset({o}), blame=tried.pick)
        q_grasp = self._ik(Tt_pick, base_T, [self.q, self.robot.home], valid)
        tried.pick_raw |= self.ik_raw
        if q_grasp is None:
            return None
        # the pre-grasp must be reachable and free too, else the approach is hopeless
        q_pre = self._ik(
            tool_offset(Tt_pick, -self.params.pregrasp), base_T, [q_grasp], self._valid_fn(blame=tried.pick)
        )
        if q_pre is None:
            return None
        tried.pick_valid = True
        return q_grasp

    def _reach_place(self, o, gr: Grasp, base_T, q_grasp, T_place, source, target, tried: _Tries) -> np.ndarray | None:
        """Collision-free IK holding ``o`` by ``gr`` at ``T_place``, or None.

        A symmetric object turned about its axis and held by the grasp turned
        back puts the tool at the same pose: such tries are answered once.
        """
        g, world = self.g, self.world
        T_tool = T_place @ tf.inverse(gr.pose)
        key = _place_key(world.base, T_place, gr)
        if key in tried.place_cache:
            return tried.place_cache[key]
        world.set_gripper(gr.width)
        world.set_q(q_grasp)
        world.hold(g, o, gr.pose)
        held_touch = frozenset({target, source} - {None, ROOT}) | {GROUND}
        valid = self._valid_fn(touch=frozenset({o}), held_touch=held_touch, blame=tried.place)
        q_place = self._ik(T_tool, base_T, [q_grasp, self.q, self.robot.home], valid)
        tried.place_raw |= self.ik_raw
        tried.place_valid |= q_place is not None
        world.release()
        world.sync(g)
        tried.place_cache[key] = q_place
        return q_place

    def _segments_for(
        self, i, j, o, c: _Candidate, base_T, source, place: Action, blame: Counter | None = None
    ) -> None:
        g, world, p = self.g, self.world, self.params
        target = place.target
        G = c.grasp.pose
        open_w = c.grasp.opening(self.robot.max_width, self.robot.clearance)
        new = []
        # change of station: go home first, start from home there
        q_start = self.q
        if c.base != self.base:
            if not np.allclose(self.q, self.robot.home):
                world.set_base(self.base)
                world.set_gripper(self.robot.max_width)
                path = self._plan(self._valid_fn(), self.q, self.robot.home)
                new.append(Segment(i, SegmentKind.TRANSIT, path, self.base, None, self.robot.max_width))
            world.set_base(c.base)
            q_start = np.asarray(self.robot.home, float)
        world.release()
        world.sync(g)
        world.set_gripper(open_w)
        T_pick_tool = g.pose[o] @ tf.inverse(G)
        T_pre = tool_offset(T_pick_tool, -p.pregrasp)
        q_pre = self._ik(T_pre, base_T, [c.q_grasp], self._valid_fn())
        if q_pre is None:
            raise MotionFailure("no inverse kinematics at the pre-grasp")
        self.stage = "pick"  # which end a failure belongs to (pick_place learns from it)
        approach = self._straight(base_T, q_pre, T_pre, T_pick_tool, self._valid_fn(touch=frozenset({o}), blame=blame))
        # transfer: hold the object and its descendants
        world.set_gripper(c.grasp.width)
        world.set_q(approach[-1])
        T_grasp_actual = world.tool_pose()
        G_actual = tf.inverse(T_grasp_actual) @ g.pose[o]
        world.hold(g, o, G_actual)
        held_touch = frozenset({source, target} - {None, ROOT}) | {GROUND}
        v_contact = self._valid_fn(touch=frozenset({o}), held_touch=held_touch, blame=blame)
        v_free = self._valid_fn(touch=frozenset({o}), blame=blame)
        lift = None
        for h in (p.lift, 0.6 * p.lift, 0.3 * p.lift):
            T_lift = world_offset(T_grasp_actual, h)
            lift = self._optional_straight(base_T, approach[-1], T_grasp_actual, T_lift, v_contact)
            if lift is not None:
                break
        if lift is None:
            raise MotionFailure("the object cannot be lifted straight up")
        # out of a shelf or a box: back out along the tool before planning freely
        back = self._optional_straight(base_T, lift[-1], T_lift, tool_offset(T_lift, -p.pregrasp), v_free)
        k2 = c.base if c.place_base is None else c.place_base
        if k2 != c.base:
            world.set_base(k2)
        base_T = self.robot.bases[k2]
        Tt_place = place.pose @ tf.inverse(G_actual)
        self.stage = "place"
        # under a roof (a shelf, a cabinet) a lower lift may be all there is
        for h in (p.lift, 0.6 * p.lift, 0.3 * p.lift):
            T_above = world_offset(Tt_place, h)
            q_above = self._ik(T_above, base_T, [c.q_place, lift[-1]], v_free)
            if q_above is not None:
                break
        if q_above is None:
            raise MotionFailure("no inverse kinematics above the place pose")
        lower = self._straight(base_T, q_above, T_above, Tt_place, v_contact)
        into = None
        T_in = tool_offset(T_above, -p.pregrasp)
        q_in = self._ik(T_in, base_T, [q_above], v_free)
        if q_in is not None:
            into = self._optional_straight(base_T, q_in, T_in, T_above, v_free)
        if into is not None and np.max(np.abs(into[-1] - q_above)) > 1e-3:
            lower = self._straight(base_T, into[-1], T_above, Tt_place, v_contact)
        start = lift if back is None else np.vstack([lift, back[1:]])
        end = lower if into is None else np.vstack([into, lower[1:]])
        # both ends are had: now the searched paths, the transit first (the hand empty, the object where it is)
        self.stage = "path"
        world.release()
        world.set_base(c.base)
        world.sync(g)
        world.set_gripper(open_w)
        transit = self._plan(self._valid_fn(touch=frozenset(), blame=blame), q_start, approach[0])
        new.append(Segment(i, SegmentKind.TRANSIT, transit, c.base, None, open_w))
        new.append(Segment(i, SegmentKind.APPROACH, approach, c.base, None, open_w))
        world.set_gripper(c.grasp.width)
        world.set_q(approach[-1])
        world.hold(g, o, G_actual)
        if k2 != c.base:
            world.set_base(k2)
        if k2 == c.base:
            middle = self._plan(v_free, start[-1], end[0])
            transfer = np.vstack([start, middle[1:], end[1:]])
            new.append(Segment(j, SegmentKind.TRANSFER, transfer, c.base, Holding(o, G_actual), c.grasp.width))
        else:  # home with the object, the base moves over, from home to the place
            home = np.asarray(self.robot.home, float)
            world.set_base(c.base)
            first = np.vstack([start, self._plan(v_free, start[-1], home)[1:]])
            world.set_base(k2)
            transfer = np.vstack([self._plan(v_free, home, end[0]), end[1:]])
            new.append(Segment(j, SegmentKind.TRANSFER, first, c.base, Holding(o, G_actual), c.grasp.width))
            new.append(Segment(j, SegmentKind.TRANSFER, transfer, k2, Holding(o, G_actual), c.grasp.width))
        # retreat: the object stays at the place pose
        self.stage = "place"
        world.set_q(transfer[-1])
        world.release()
        placed = g.copy()
        placed.move_subtree(o, target, place.surface, place.pose)
        world.sync(placed)
        world.set_gripper(open_w)
        T_end = world.tool_pose(transfer[-1])
        retreat = self._straight(
            base_T,
            transfer[-1],
            T_end,
            tool_offset(T_end, -p.pregrasp),
            self._valid_fn(touch=frozenset({o}), blame=blame),
        )
        new.append(Segment(j, SegmentKind.RETREAT, retreat, k2, None, open_w))
        self.segments.extend(new)
        self.q = retreat[-1]
        self.base = k2
        self.g = placed
        world.sync(placed)

    def finish(self, last: int) -> None:
        """Transit home after the last action."""
        self.query_scale = 1.0
        if np.allclose(self.q, self.robot.home, atol=1e-9):
            return
        self.world.release()
        self.world.sync(self.g)
        self.world.set_base(self.base)
        self.world.set_gripper(self.robot.max_width)
        path = self._plan(self._valid_fn(), self.q, self.robot.home)
        self.segments.append(Segment(last, SegmentKind.TRANSIT, path, self.base, None, self.robot.max_width))
        self.q = path[-1]


class _Timeout(Exception):
    pass


def _height(gr: Grasp) -> float:
    """Height of the tool origin in the object frame (how high up the object the hand holds it)."""
    return float(tf.inverse(gr.pose)[2, 3])


def _shape_key(node) -> tuple:
    """What the grasps of an object depend on: its primitives in its own frame."""
    out = []
    for p in node.primitives:
        mesh = None if p.mesh is None else id(p.mesh)
        out.append((p.kind, p.frame.tobytes(), np.asarray(p.size, float).tobytes(), p.radius, p.height, mesh))
    return tuple(out)


def _place_key(base: int, T_place: np.ndarray, gr: Grasp) -> tuple:
    """The tool pose at a place, rounded: the key of the tries at it."""
    T_tool = T_place @ tf.inverse(gr.pose)
    return (base, *np.round(T_tool[:3, :].ravel(), 3))


class _Tries:
    """What the tries of one pick and place ran into: the typed cause is read from it (:meth:`failure`)."""

    def __init__(self):
        self.pick_raw = self.pick_valid = self.place_raw = self.place_valid = False
        self.pick, self.place, self.path = Counter(), Counter(), Counter()
        """objects that stopped configurations at the pick, at the place, along the paths"""
        self.paths: list[str] = []
        self.place_cache: dict = {}
        """IK at the place by tool pose (see :meth:`Executor._reach_place`)"""

    def failure(self, i: int, j: int, o: str, T_pick, T_place, g: ContactGraph) -> Failure:
        """The most telling cause: the end that never had a collision-free solution, else the path."""
        at_pick, at_place = tuple(map(float, T_pick[:3, 3])), tuple(map(float, T_place[:3, 3]))

        def where(xyz) -> str:
            return "(" + ", ".join(f"{v:.3f}" for v in xyz) + ")"

        if not self.pick_raw:
            why = f"out of reach of every station: no inverse kinematics at the pick of {o} at {where(at_pick)}"
            return Failure(i, Cause.OUT_OF_REACH, o, why, pose=at_pick)
        if not self.pick_valid:
            b = _blocker(self.pick, g, o)
            why = f"no inverse kinematics at the pick of {o}" + (f": every grasp collides with {b}" if b else "")
            return Failure(i, Cause.NO_IK_PICK, o, why, blocker=b, pose=at_pick)
        if not self.place_raw:
            why = f"out of reach of every station: no inverse kinematics at the place of {o} at {where(at_place)}"
            return Failure(j, Cause.OUT_OF_REACH, o, why, pose=at_place)
        if not self.place_valid:
            b = _blocker(self.place, g, o)
            why = f"no inverse kinematics at the place of {o}" + (f": every grasp collides with {b}" if b else "")
            return Failure(j, Cause.NO_IK_PLACE, o, why, blocker=b, pose=at_place)
        b = _blocker(self.path + self.place + self.pick, g, o)
        first = self.paths[0] if self.paths else "no path"
        why = f"no collision-free path for {o}: {first}" + (f"; in the way: {b}" if b else "")
        return Failure(j, Cause.PATH_BLOCKED, o, why, blocker=b, pose=at_place)


def _blocker(counts: Counter, g: ContactGraph, o: str) -> str | None:
    """The object that stopped the most configurations; a movable one (it can be moved away) before a
    fixture that stopped at most :data:`BLAME_RATIO` times as many."""
    counts = Counter({k: v for k, v in counts.items() if k != o and k in g.nodes})
    if not counts:
        return None
    top, n = min(counts.items(), key=lambda kv: (-kv[1], kv[0]))
    movable = [(-v, k) for k, v in counts.items() if g.nodes[k].movable and v * BLAME_RATIO >= n]
    return min(movable)[1] if movable else top


def _untyped(i: int, a: Action, reason: str) -> Failure:
    """The typed cause of a failure raised with a reason only (a door's handle, a plan's shape)."""
    if "handle" in reason:
        cause = Cause.NO_HANDLE
    elif "path" in reason:
        cause = Cause.PATH_BLOCKED
    elif "inverse kinematics" in reason:
        cause = Cause.NO_IK_PICK
    else:
        cause = Cause.NO_GRASP
    return Failure(i, cause, a.object, reason)


def execute(
    scene: ContactGraph,
    plan: Plan,
    robot: RobotSpec | None = None,
    *,
    seed: int = 0,
    time_limit: float | None = 60.0,
    params: MotionParams | None = None,
    progress: Callable[[int, int, str], None] | None = None,
    symmetric_places: bool = False,
    record: list | None = None,
) -> Trajectory:
    """Arm trajectories for every action of ``plan`` (motion.md, ``cgplus-trajectory/1``).

    Parameters
    ----------
    scene : ContactGraph
        The initial scene; its ``robot`` is used unless ``robot`` is given.
    plan : Plan
        A solved plan for ``scene``.
    seed : int
        The one source of randomness (IK restarts, RRT-Connect, shortcuts).
    time_limit : float or None
        Seconds for the whole execution; on expiry the status is ``timeout``.
    progress : callable, optional
        ``progress(action, n_actions, text)`` before each action.
    symmetric_places : bool
        Let a place pose turn about the object's own symmetry axis (same space
        filled) when that makes it reachable; the poses used are in the
        result's ``place_poses`` (the caller updates its plan).

    Returns
    -------
    Trajectory
        Status ``solved``; or ``unreachable`` / ``timeout`` with a reason naming
        the action and the cause, keeping the segments found so far
        (``failures`` lists ``(action, reason)``, ``causes`` the typed
        :class:`cgplus.constraints.Failure` of each).
    """
    robot = robot if robot is not None else scene.robot
    if robot is None:
        raise InputError("the scene has no robot (docs/motion.md: a top-level robot section)", path="$.robot")
    if plan.status is not Status.SOLVED:
        raise InputError(f"only a solved plan can be executed (this one is {plan.status.value})", path="$.status")
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + time_limit
    ex = Executor(scene, robot, params or MotionParams(), seed, deadline)
    ex.symmetric_places = symmetric_places
    ex.record = record  # (scene, base, start, goal) of every transit query, for benchmarks
    status, reason, failures, causes = MotionStatus.SOLVED, None, [], []
    acts = plan.actions
    try:
        i = 0
        while i < len(acts):
            a = acts[i]
            if progress is not None:
                progress(i, len(acts), str(a))
            try:
                if a.type == "pick":
                    j = next((k for k in range(i + 1, len(acts)) if acts[k].type == "place"), None)
                    if j is None or acts[j].object != a.object:
                        raise ActionFailure(f"pick of {a.object} is not followed by its place")
                    ex.pick_place(i, a, j, acts[j])
                    i = j + 1
                    continue
                if a.type in ("open", "close"):
                    open_close(ex, i, a)
                    i += 1
                    continue
                raise ActionFailure(f"cannot execute a {a.type} without its pick")
            except ActionFailure as exc:
                status, reason = MotionStatus.UNREACHABLE, f"action {i} ({a}): {exc.reason}"
                failures.append((i, exc.reason))
                causes.append(exc.failure or _untyped(i, a, exc.reason))
                break
        if status is MotionStatus.SOLVED:
            try:
                ex.finish(len(acts) - 1 if acts else 0)
            except MotionFailure as exc:
                status, reason = MotionStatus.UNREACHABLE, f"the way home after the last action: {exc.reason}"
                failures.append((len(acts) - 1, exc.reason))
                causes.append(Failure(len(acts) - 1, Cause.PATH_BLOCKED, acts[-1].object if acts else "", reason))
    except _Timeout:
        status = MotionStatus.TIMEOUT
        reason = f"time limit of {time_limit:g} s reached at action {i} ({acts[i] if i < len(acts) else 'home'})"
        failures.append((i, "timeout"))
        causes.append(Failure(i, Cause.TIMEOUT, acts[i].object if i < len(acts) else "", reason))
    finally:
        ex.close()
    t1 = time.perf_counter()
    vmax = robot.velocity_limits
    for s in ex.segments:
        s.time, s.timing = time_path_with(s.path, vmax)
    t2 = time.perf_counter()
    traj = Trajectory(
        status=status,
        joints=tuple(robot.joint_names),
        segments=ex.segments,
        reason=reason,
        timings={"ik": ex.t_ik, "motion": ex.t_motion, "timing": t2 - t1},
        failures=failures,
        causes=causes,
        place_poses=dict(ex.place_poses),
    )
    if traj.solved and deadline is not None and time.perf_counter() > deadline:
        # a solved trajectory is a checked one: no time was left to check it
        traj.status = MotionStatus.TIMEOUT
        traj.reason = f"time limit of {time_limit:g} s reached before the trajectory was checked"
        traj.failures.append((max(len(acts) - 1, 0), "timeout"))
        traj.causes.append(Failure(max(len(acts) - 1, 0), Cause.TIMEOUT, "robot", traj.reason))
    if traj.solved:
        prove(scene, plan, traj, robot)
    traj.timings["check"] = time.perf_counter() - t2
    traj.timings["total"] = time.perf_counter() - t0
    return traj


def prove(scene: ContactGraph, plan: Plan, traj: Trajectory, robot: RobotSpec) -> None:
    """Run the full trajectory check (M1-M5) on a solved ``traj``; if it fails, the status is not solved.

    The check is :func:`cgplus.rules.motion.check_trajectory`, the same
    independent reading ``cgplus check --trajectory`` makes (with the place
    poses the executor turned, as the caller's plan will have them).
    """
    from ..rules.motion import check_trajectory

    acts = list(plan.actions)
    for j, T in traj.place_poses.items():
        acts[j] = replace(acts[j], pose=T)
    bad = check_trajectory(scene, replace(plan, actions=acts), traj, robot)
    if not bad:
        return
    first = bad[0]
    more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
    traj.status = MotionStatus.UNREACHABLE
    traj.reason = f"the trajectory found fails its own check: {first}{more}"
    at = first.action if first.action is not None else max(len(acts) - 1, 0)
    why = f"the trajectory fails {first.rule}: {first.message}"
    traj.failures.append((at, why))
    obj = acts[at].object if 0 <= at < len(acts) else (first.objects[0] if first.objects else "robot")
    traj.causes.append(Failure(at, Cause.CHECK, obj, why))
