"""The robot of a scene (motion.md, "The robot"): its URDF's kinematic skeleton and the :class:`RobotSpec`.

Plain values below :mod:`cgplus.io`, :mod:`cgplus.rules` and :mod:`cgplus.motion`:
:mod:`cgplus.io.robot` reads a scene's ``robot`` section into a :class:`RobotSpec`;
the executor turns it into PyBullet bodies; the trajectory check
(:mod:`cgplus.rules.motion`) builds its own collision model from the same URDF.

The URDF is read with the standard library only, so that loading and
validating a scene's ``robot`` section needs none of the heavy motion
dependencies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

MOVABLE = ("revolute", "prismatic", "continuous")


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>``: its type, parent and child links, limits (rad or m; inf when unlimited)."""

    name: str
    type: str
    parent: str
    child: str
    lower: float
    upper: float
    velocity: float
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """``<origin>``: the child link's frame in the parent's at joint value 0."""
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    """``<axis>`` in the joint frame (URDF default x)."""


@dataclass(frozen=True)
class UrdfCollision:
    """One ``<collision>`` of a link: ``kind`` box / cylinder / sphere / mesh, its origin in the link frame.

    ``size`` is a box's extents, ``(radius, length)`` of a cylinder, ``(radius,)``
    of a sphere, the ``scale`` of a mesh; ``mesh`` the file as written.
    """

    link: str
    kind: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    size: tuple[float, ...]
    mesh: str | None = None


@dataclass(frozen=True)
class UrdfModel:
    """Links and joints of a URDF file (``path``), in file order."""

    path: str
    name: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    collisions: tuple[UrdfCollision, ...] = ()
    """Every ``<collision>`` element, in file order."""

    @cached_property
    def root(self) -> str:
        children = {j.child for j in self.joints}
        roots = [link for link in self.links if link not in children]
        return roots[0] if roots else self.links[0]

    def chain(self, tip: str) -> list[UrdfJoint]:
        """The joints from the root link to ``tip``, root first; ``KeyError`` for an unknown link."""
        if tip not in self.links:
            raise KeyError(tip)
        by_child = {j.child: j for j in self.joints}
        out = []
        link = tip
        while link in by_child:
            j = by_child[link]
            out.append(j)
            link = j.parent
        return out[::-1]

    def arm_joints(self, tip: str) -> list[UrdfJoint]:
        """The actuated joints of the chain to ``tip`` (the arm), in URDF order."""
        return [j for j in self.chain(tip) if j.type in MOVABLE]

    def descendants(self, link: str) -> list[str]:
        """Every link below ``link`` (not ``link`` itself)."""
        out, todo = [], [link]
        while todo:
            cur = todo.pop()
            for j in self.joints:
                if j.parent == cur:
                    out.append(j.child)
                    todo.append(j.child)
        return out

    def finger_joints(self, tip: str) -> list[UrdfJoint]:
        """Movable joints below ``tip``: the gripper's fingers."""
        below = set(self.descendants(tip))
        return [j for j in self.joints if j.child in below and j.type in MOVABLE]

    def finger_links(self, tip: str) -> list[str]:
        """Links moved by the finger joints (and everything below them)."""
        out = []
        for j in self.finger_joints(tip):
            out += [j.child, *self.descendants(j.child)]
        return list(dict.fromkeys(out))


def _float(text: str | None, default: float) -> float:
    try:
        return float(text) if text is not None else default
    except ValueError:
        return default


def _floats(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    if text is None:
        return default
    try:
        v = tuple(float(x) for x in text.split())
    except ValueError:
        return default
    return v if len(v) == len(default) else default


def _origin(e) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    o = e.find("origin") if e is not None else None
    if o is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    return _floats(o.get("xyz"), (0.0, 0.0, 0.0)), _floats(o.get("rpy"), (0.0, 0.0, 0.0))


def _collisions(link) -> list[UrdfCollision]:
    out = []
    name = link.get("name", "")
    for c in link.findall("collision"):
        geo = c.find("geometry")
        if geo is None or len(geo) == 0:
            continue
        shape = geo[0]
        xyz, rpy = _origin(c)
        if shape.tag == "box":
            out.append(UrdfCollision(name, "box", xyz, rpy, _floats(shape.get("size"), (0.0, 0.0, 0.0))))
        elif shape.tag in ("cylinder", "capsule"):
            size = (_float(shape.get("radius"), 0.0), _float(shape.get("length"), 0.0))
            out.append(UrdfCollision(name, shape.tag, xyz, rpy, size))
        elif shape.tag == "sphere":
            out.append(UrdfCollision(name, "sphere", xyz, rpy, (_float(shape.get("radius"), 0.0),)))
        elif shape.tag == "mesh":
            scale = _floats(shape.get("scale"), (1.0, 1.0, 1.0))
            out.append(UrdfCollision(name, "mesh", xyz, rpy, scale, shape.get("filename", "")))
    return out


def read_urdf(path: str | Path) -> UrdfModel:
    """Parse ``path``; ``ValueError`` with a short reason if it is not a URDF robot."""
    import xml.etree.ElementTree as ET  # only a scene with a robot reads a URDF: not on every command's start-up

    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ValueError(f"cannot read URDF {Path(path).name}: {exc}") from None
    if root.tag != "robot":
        raise ValueError(f"{Path(path).name} is not a URDF file (its root element is <{root.tag}>, not <robot>)")
    links = tuple(e.get("name", "") for e in root.findall("link"))
    joints = []
    for e in root.findall("joint"):
        kind = e.get("type", "fixed")
        lim = e.find("limit")
        lo = _float(lim.get("lower") if lim is not None else None, 0.0)
        hi = _float(lim.get("upper") if lim is not None else None, 0.0)
        if kind == "continuous" or (kind in MOVABLE and hi <= lo):
            lo, hi = -math.inf, math.inf
        joints.append(
            UrdfJoint(
                name=e.get("name", ""),
                type=kind,
                parent=e.find("parent").get("link", "") if e.find("parent") is not None else "",
                child=e.find("child").get("link", "") if e.find("child") is not None else "",
                lower=lo,
                upper=hi,
                velocity=_float(lim.get("velocity") if lim is not None else None, 1.0) or 1.0,
                xyz=_origin(e)[0],
                rpy=_origin(e)[1],
                axis=_floats(e.find("axis").get("xyz") if e.find("axis") is not None else None, (1.0, 0.0, 0.0)),
            )
        )
    if not links:
        raise ValueError(f"{Path(path).name} has no links")
    collisions = tuple(c for e in root.findall("link") for c in _collisions(e))
    return UrdfModel(str(path), root.get("name", ""), links, tuple(joints), collisions)


FINGER_CLEARANCE = 0.01
"""m, the default of ``gripper.clearance``: the fingers open this much wider than the object (5 mm a side).

Why: the pads must clear the object's sides while the hand descends, against
the IK error, the 2 mm pose tolerance of M4 and a perceived pose's error. It
does not limit what fits: an object wider than ``max_width - clearance`` but
no wider than ``max_width`` is taken with the fingers fully open (M3 allows
the fingers to touch the object they grasp during the approach)."""


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """A scene's robot.

    Parameters
    ----------
    urdf : str
        The URDF path as written in the scene (relative to it, or inside ``pybullet_data``).
    urdf_path : str
        The resolved absolute path of the URDF file.
    bases : tuple of (4, 4) float
        World poses of the base link, one per station (several: a mobile base).
    tool_link : str
        The link grasps are expressed in.
    max_width, depth : float
        The gripper: widest graspable extent; reach of the fingertips past the
        tool origin along its z axis (m).
    clearance : float
        How much wider than the object the fingers open before closing, when
        they can (m; ``gripper.clearance``, default :data:`FINGER_CLEARANCE`).
        It never refuses an object up to ``max_width``.
    finger_joints : tuple of str
        The gripper's finger joints (``gripper.joints``); empty: every movable
        joint below the tool link.
    home : (n,) float
        Joint values of the arm's actuated joints (URDF order): where every trajectory starts and ends.
    """

    urdf: str
    urdf_path: str
    bases: tuple[np.ndarray, ...]
    tool_link: str
    max_width: float
    depth: float
    home: np.ndarray
    spec: dict = field(default_factory=dict)
    clearance: float = FINGER_CLEARANCE
    finger_joints: tuple[str, ...] = ()

    @cached_property
    def model(self) -> UrdfModel:
        return read_urdf(self.urdf_path)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """The arm's actuated joints, URDF order (the columns of a trajectory's ``path``)."""
        return tuple(j.name for j in self.model.arm_joints(self.tool_link))

    @cached_property
    def limits(self) -> np.ndarray:
        """``(2, n)`` lower and upper joint limits of the arm (URDF)."""
        js = self.model.arm_joints(self.tool_link)
        return np.array([[j.lower for j in js], [j.upper for j in js]], float)

    @cached_property
    def velocity_limits(self) -> np.ndarray:
        """``(n,)`` joint speed limits (URDF ``velocity``)."""
        return np.array([j.velocity for j in self.model.arm_joints(self.tool_link)], float)

    @cached_property
    def fingers(self) -> tuple:
        """The gripper's finger joints (:class:`UrdfJoint`): the named ones, else those below the tool link."""
        if self.finger_joints:
            by_name = {j.name: j for j in self.model.joints}
            return tuple(by_name[n] for n in self.finger_joints)
        return tuple(self.model.finger_joints(self.tool_link))

    @cached_property
    def finger_links(self) -> tuple[str, ...]:
        """Links moved by the finger joints (and everything below them)."""
        out = []
        for j in self.fingers:
            out += [j.child, *self.model.descendants(j.child)]
        return tuple(dict.fromkeys(out))
