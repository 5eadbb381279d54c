"""The scene's ``robot`` section (motion.md, "The robot") to and from :class:`cgplus.robot.RobotSpec`.

The URDF is looked up relative to the scene file first, then inside the
``pybullet_data`` package. Every check that needs the URDF (the tool link
exists, ``home`` has one value per arm joint and lies within the limits) is
done here, so that bad input exits 2 with the field's JSON path before any
planning starts.
"""

from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..robot import FINGER_CLEARANCE, MOVABLE, RobotSpec, read_urdf
from .models import RobotDoc, pose_doc


def _pybullet_data_dir() -> Path | None:
    try:
        import pybullet_data
    except ImportError:
        return None
    return Path(pybullet_data.getDataPath())


def resolve_urdf(given: str, base_dir: Path) -> Path | None:
    """The URDF file ``given`` names: relative to ``base_dir``, else inside ``pybullet_data``."""
    local = (base_dir / given).resolve()
    if local.is_file():
        return local
    data = _pybullet_data_dir()
    if data is not None and (data / given).is_file():
        return (data / given).resolve()
    return None


def robot_from_model(model: RobotDoc, base_dir, file: str | None = None, prefix: str = "$.robot") -> RobotSpec:
    """The :class:`RobotSpec` of a validated ``robot`` record; ``InputError`` naming the field otherwise."""

    def fail(message: str, where: str) -> InputError:
        return InputError(message, path=f"{prefix}{where}", file=file)

    base = Path(base_dir) if base_dir is not None else Path.cwd()
    path = resolve_urdf(model.urdf, base)
    if path is None:
        raise fail(f"URDF file not found: {model.urdf} (neither next to the scene nor in pybullet_data)", ".urdf")
    try:
        urdf = read_urdf(path)
    except ValueError as exc:
        raise fail(str(exc), ".urdf") from None
    if model.tool_link not in urdf.links:
        offer = ", ".join(urdf.links[:12])
        raise fail(f"no link {model.tool_link!r} in {Path(model.urdf).name} (links: {offer})", ".tool_link")
    arm = urdf.arm_joints(model.tool_link)
    if not arm:
        raise fail(f"no movable joint between the root and {model.tool_link!r}", ".tool_link")
    if len(model.home) != len(arm):
        raise fail(
            f"home needs {len(arm)} values, one per arm joint ({', '.join(j.name for j in arm)}), got {len(model.home)}",
            ".home",
        )
    for k, (q, j) in enumerate(zip(model.home, arm)):
        if not (j.lower - 1e-9 <= q <= j.upper + 1e-9):
            raise fail(f"{q:g} is outside the limits [{j.lower:g}, {j.upper:g}] of {j.name}", f".home[{k}]")
    if not math.isfinite(model.gripper.max_width) or model.gripper.max_width > 1.0:
        raise fail(f"max_width {model.gripper.max_width:g} m is not a gripper's", ".gripper.max_width")
    fingers = _finger_joints(urdf, model, fail)
    return RobotSpec(
        urdf=model.urdf,
        urdf_path=str(path),
        bases=tuple(p.matrix() for p in model.bases),
        tool_link=model.tool_link,
        max_width=float(model.gripper.max_width),
        depth=float(model.gripper.depth),
        home=np.asarray(model.home, float),
        spec={"base_dir": str(base)},
        clearance=FINGER_CLEARANCE if model.gripper.clearance is None else float(model.gripper.clearance),
        finger_joints=fingers,
    )


def _finger_joints(urdf, model: RobotDoc, fail) -> tuple[str, ...]:
    """The named finger joints, checked against the URDF; ``()`` when the ones below the tool link serve.

    A gripper needs fingers that close: a robot whose URDF has none is not one
    that can hold anything, whatever its ``gripper`` section says.
    """
    name = Path(model.urdf).name
    arm = {j.name for j in urdf.arm_joints(model.tool_link)}
    if model.gripper.joints is None:
        if not urdf.finger_joints(model.tool_link):
            raise fail(
                f"{name} has no finger joint below {model.tool_link!r}: nothing closes on an object "
                "(name the gripper's joints in gripper.joints, or use a URDF with fingers)",
                ".gripper",
            )
        return ()
    by_name = {j.name: j for j in urdf.joints}
    for k, jn in enumerate(model.gripper.joints):
        j = by_name.get(jn)
        if j is None:
            raise fail(f"no joint {jn!r} in {name}", f".gripper.joints[{k}]")
        if j.type not in MOVABLE:
            raise fail(f"joint {jn!r} of {name} is {j.type}: a finger must move", f".gripper.joints[{k}]")
        if jn in arm:
            raise fail(
                f"joint {jn!r} of {name} is an arm joint (between the root and the tool)", f".gripper.joints[{k}]"
            )
    return tuple(model.gripper.joints)


def robot_to_doc(robot: RobotSpec, base_dir=None) -> dict:
    """The ``robot`` record of ``robot``; a scene-relative URDF path is rewritten relative to ``base_dir``."""

    urdf = robot.urdf
    data = _pybullet_data_dir()
    in_data = data is not None and Path(robot.urdf_path).is_relative_to(data) and (data / robot.urdf).is_file()
    if not in_data:
        urdf = robot.urdf_path
        if base_dir is not None:
            with contextlib.suppress(ValueError):
                urdf = os.path.relpath(robot.urdf_path, os.fspath(base_dir))
        urdf = Path(urdf).as_posix()
    return {
        "urdf": urdf,
        "bases": [pose_doc(T) for T in robot.bases],
        "tool_link": robot.tool_link,
        "gripper": _gripper_doc(robot),
        "home": [float(v) for v in robot.home],
    }


def _gripper_doc(robot: RobotSpec) -> dict:
    out = {"max_width": robot.max_width, "depth": robot.depth}
    if robot.clearance != FINGER_CLEARANCE:
        out["clearance"] = robot.clearance
    if robot.finger_joints:
        out["joints"] = list(robot.finger_joints)
    return out
