"""Trajectory files (``cgplus-trajectory/1``, motion.md) to and from :class:`cgplus.trajectory.Trajectory`."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..trajectory import Holding, MotionStatus, Segment, SegmentKind, Trajectory
from .files import source, write_document
from .models import TRAJECTORY_FORMAT, TrajectoryDoc, pose_doc, rounded, validate


def load_trajectory(path_or_doc: Any, scene=None, plan=None, file: str | None = None) -> Trajectory:
    """Read a trajectory file or document.

    Parameters
    ----------
    path_or_doc : str, path-like or dict
        A trajectory file (JSON, or YAML by its suffix) or a parsed document.
    scene : ContactGraph, optional
        The scene it is for: ``joints`` must be its robot's arm joints, every
        ``base`` one of its stations, every held object one of its objects.
    plan : Plan, optional
        The plan it executes: every ``action`` must be one of its indices.

    Raises
    ------
    InputError
        Bad input, naming the field's JSON path (``$.segments[3].path[2]``).
    """
    doc, file, _ = source(path_or_doc, TRAJECTORY_FORMAT, None, file)
    model = validate(TrajectoryDoc, doc, file)

    def fail(message: str, where: str) -> InputError:
        return InputError(message, path=where, file=file)

    n = len(model.joints)
    robot = None if scene is None else scene.robot
    if robot is not None and tuple(model.joints) != tuple(robot.joint_names):
        raise fail(f"joints must be the robot's arm joints {list(robot.joint_names)}", "$.joints")
    segments = []
    for i, s in enumerate(model.segments):
        at = f"$.segments[{i}]"
        for k, q in enumerate(s.path):
            if len(q) != n:
                raise fail(f"a waypoint needs {n} values (one per joint), got {len(q)}", f"{at}.path[{k}]")
        if s.time is not None and len(s.time) != len(s.path):
            raise fail(f"time needs one value per waypoint ({len(s.path)}), got {len(s.time)}", f"{at}.time")
        if s.time is not None and any(b <= a for a, b in zip(s.time, s.time[1:])):
            raise fail("time must increase from waypoint to waypoint", f"{at}.time")
        if robot is not None and s.base >= len(robot.bases):
            raise fail(f"base {s.base} does not exist (the robot has {len(robot.bases)} station(s))", f"{at}.base")
        if plan is not None and s.action >= len(plan.actions):
            raise fail(f"action {s.action} does not exist (the plan has {len(plan.actions)})", f"{at}.action")
        if s.holding is not None and scene is not None and s.holding.object not in scene.nodes:
            raise fail(f"unknown object {s.holding.object!r}", f"{at}.holding.object")
        holding = None if s.holding is None else Holding(s.holding.object, s.holding.grasp.matrix())
        segments.append(
            Segment(
                action=s.action,
                kind=SegmentKind(s.kind),
                path=np.asarray(s.path, float).reshape(-1, n),
                base=s.base,
                holding=holding,
                gripper=s.gripper,
                time=None if s.time is None else np.asarray(s.time, float),
                timing=s.timing,
            )
        )
    return Trajectory(
        status=MotionStatus(model.status),
        joints=tuple(model.joints),
        segments=segments,
        reason=model.reason,
        timings=dict(model.timings),
    )


def segment_to_doc(s: Segment) -> dict:
    d: dict[str, Any] = {"action": int(s.action), "kind": SegmentKind(s.kind).value, "base": int(s.base)}
    d["holding"] = None if s.holding is None else {"object": s.holding.object, "grasp": pose_doc(s.holding.grasp)}
    if s.gripper is not None:
        d["gripper"] = rounded(s.gripper)
    d["path"] = [[rounded(v) for v in q] for q in s.path]
    if s.time is not None:
        d["time"] = [rounded(t) for t in s.time]
        if s.timing is not None:
            d["timing"] = s.timing
    return d


def trajectory_to_doc(traj: Trajectory, timings: bool = False) -> dict:
    """The ``cgplus-trajectory/1`` document of ``traj``.

    Without ``timings`` the wall-clock seconds are left out (``"timings": {}``):
    the same scene, plan and seed then give the same file, byte for byte.
    """
    return {
        "format": TRAJECTORY_FORMAT,
        "status": MotionStatus(traj.status).value,
        "reason": traj.reason,
        "joints": list(traj.joints),
        "segments": [segment_to_doc(s) for s in traj.segments],
        "timings": {str(k): float(v) for k, v in traj.timings.items()} if timings else {},
    }


def save_trajectory(traj: Trajectory, path, timings: bool = False) -> None:
    """Write ``traj`` to ``path`` atomically (JSON, or YAML by the suffix); ``timings``: with the seconds spent."""
    write_document(path, trajectory_to_doc(traj, timings=timings))
