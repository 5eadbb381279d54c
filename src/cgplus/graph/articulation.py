"""Articulated containers: a door or a drawer on an object with a status (motion.md).

A :class:`Joint` moves some primitives of its object (``part``: a door, a
lid) or the whole object with everything resting on or in it (``part`` is
``None``, written ``"all"``: a drawer). The joint value ``q`` is 0 in the
closed configuration and ``joint.opened`` in the opened one; the status
attribute ``a^c`` of paper II-B picks between them, and an ``open`` or
``close`` sweeps through the values in between.

How a :class:`~cgplus.graph.ContactGraph` stores a configuration: ``g.q[obj]``
is the current joint value. For a door the object's pose stays and only
its moving primitives are displaced, by :func:`joint_transform` in the
object frame; for a drawer ``g.pose`` of the drawer and of its whole subtree
*is* the displaced pose (so its surfaces, R4 and R5 need nothing special),
and :func:`closed_pose` recovers the closed one. Changing a configuration
replaces the object's pose array (never mutates it), so every cache keyed
on pose identity stays right.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np

from ..geometry import transforms as tf

if TYPE_CHECKING:
    from .contact_graph import ContactGraph

SWEEP_STEPS = 9
"""Intermediate configurations of an ``open`` / ``close`` checked by R6 (motion.md)."""


class JointType(StrEnum):
    """How the part moves: about a hinge axis or along a sliding direction."""

    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"


@dataclass(frozen=True, eq=False)
class Joint:
    """The joint of an articulated container (motion.md, ``joint``).

    Parameters
    ----------
    type : JointType
    part : tuple of int or None
        Indices of the primitives that move; ``None`` for ``"all"`` (the whole
        object with its subtree).
    axis : (3,) float
        Unit hinge axis or sliding direction, object frame.
    origin : (3,) float
        A point on the hinge axis, object frame (unused by a prismatic joint).
    opened : float
        Displacement from closed to opened: radians about ``axis`` or metres along it.
    handle : (3,) float or None
        Where a gripper takes the part, object frame, closed configuration.
    """

    type: JointType
    part: tuple[int, ...] | None
    axis: np.ndarray
    origin: np.ndarray
    opened: float
    handle: np.ndarray | None = None

    @property
    def moves_all(self) -> bool:
        """Whether the whole object moves with its subtree (a drawer, ``part: "all"``)."""
        return self.part is None

    def value(self, status: str | None) -> float:
        """The joint value of a status: ``opened`` or 0."""
        return self.opened if status == "opened" else 0.0


def joint_transform(joint: Joint, q: float) -> np.ndarray:
    """``(4, 4)`` rigid displacement, in the object frame, of the moving part at joint value ``q``."""
    if joint.type is JointType.PRISMATIC:
        return tf.translation(np.asarray(joint.axis, float) * q)
    a = np.asarray(joint.axis, float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    R = np.eye(3) + np.sin(q) * K + (1.0 - np.cos(q)) * (K @ K)  # Rodrigues
    o = np.asarray(joint.origin, float)
    return tf.make(R, o - R @ o)


def joint_value(g: ContactGraph, obj: str) -> float:
    """The current joint value of articulated ``obj`` (0 when it has none)."""
    return float(g.q.get(obj, 0.0))


def articulated(g: ContactGraph) -> list[str]:
    """Objects of ``g`` with a joint."""
    return [o for o, n in g.nodes.items() if n.joint is not None]


def closed_pose(g: ContactGraph, obj: str) -> np.ndarray:
    """World pose ``(4, 4)`` of ``obj`` in the closed configuration of its own joint.

    Only a drawer (``"all"``) is displaced itself; a door's object frame never moves.
    """
    j = g.nodes[obj].joint
    q = joint_value(g, obj)
    if j is None or not j.moves_all or q == 0.0:
        return g.pose[obj]
    return g.pose[obj] @ tf.inverse(joint_transform(j, q))


def moving_primitives(g: ContactGraph, obj: str) -> tuple[int, ...]:
    """Indices of the primitives of ``obj`` that its joint moves."""
    j = g.nodes[obj].joint
    if j is None:
        return ()
    return tuple(range(len(g.nodes[obj].primitives))) if j.moves_all else j.part


def primitive_frames(g: ContactGraph, obj: str, q: float | None = None) -> np.ndarray:
    """World frames ``(n, 4, 4)`` of the primitives of ``obj`` at joint value ``q`` (``None``: current)."""
    node = g.nodes[obj]
    frames = np.array([p.frame for p in node.primitives]).reshape(-1, 4, 4)
    j = node.joint
    if j is None:
        return g.pose[obj] @ frames
    q = joint_value(g, obj) if q is None else float(q)
    if j.moves_all:
        return closed_pose(g, obj) @ joint_transform(j, q) @ frames
    T = g.pose[obj]
    out = T @ frames
    if j.part:
        idx = list(j.part)
        out[idx] = T @ joint_transform(j, q) @ frames[idx]
    return out


def handle_world(g: ContactGraph, obj: str, q: float | None = None) -> np.ndarray:
    """World position ``(3,)`` of the handle of ``obj`` at joint value ``q`` (``None``: current status).

    Raises ``ValueError`` when ``obj`` has no joint or its joint no handle.
    """
    j = g.nodes[obj].joint
    if j is None or j.handle is None:
        raise ValueError(f"{obj} has no joint handle")
    q = joint_value(g, obj) if q is None else float(q)
    T = closed_pose(g, obj) @ joint_transform(j, q)
    return tf.apply(T, np.asarray(j.handle, float)[None])[0]


def set_joint(g: ContactGraph, obj: str, q: float) -> None:
    """Put articulated ``obj`` at joint value ``q`` in place; a drawer takes its whole subtree along."""
    j = g.nodes[obj].joint
    if j is None:
        raise ValueError(f"{obj} has no joint")
    q = float(q)
    old = joint_value(g, obj)
    if j.moves_all:
        if q != old:
            T0 = g.pose[obj]
            delta = T0 @ tf.inverse(joint_transform(j, old)) @ joint_transform(j, q) @ tf.inverse(T0)
            for d in g.subtree(obj):
                g.pose[d] = delta @ g.pose[d]
    else:
        g.pose[obj] = g.pose[obj].copy()  # a new array: caches keyed on the pose see the change
    g.q[obj] = q


def riding(g: ContactGraph, obj: str) -> list[str]:
    """Objects that move with the joint of ``obj``: its subtree for a drawer, else ``obj`` alone."""
    j = g.nodes[obj].joint
    return g.subtree(obj) if j is not None and j.moves_all else [obj]


def sweep_values(g: ContactGraph, obj: str, kind: str, steps: int = SWEEP_STEPS) -> list[float]:
    """The intermediate joint values of an ``open`` or ``close`` of ``obj``, evenly spaced, ends excluded."""
    j = g.nodes[obj].joint
    a, b = (0.0, j.opened) if kind == "open" else (j.opened, 0.0)
    return [a + (b - a) * k / (steps + 1) for k in range(1, steps + 1)]


def sweep_fraction(k: int, steps: int = SWEEP_STEPS) -> float:
    """How far through the sweep intermediate configuration ``k`` (0-based) lies, in [0, 1]."""
    return (k + 1) / (steps + 1)


def swept_frames(g: ContactGraph, obj: str, kind: str, ends: bool = True) -> list[tuple[float, np.ndarray]]:
    """``(fraction, frames)`` of the moving primitives of ``obj`` through an ``open`` / ``close``.

    ``frames`` ``(m, 4, 4)`` are the world frames of :func:`moving_primitives`
    (for a drawer, of the drawer alone: its load is found by :func:`riding`).
    With ``ends``, the start (0) and end (1) configurations are included.
    """
    j = g.nodes[obj].joint
    idx = list(moving_primitives(g, obj))
    a, b = (0.0, j.opened) if kind == "open" else (j.opened, 0.0)
    fr = [sweep_fraction(k) for k in range(SWEEP_STEPS)]
    if ends:
        fr = [0.0, *fr, 1.0]
    return [(f, primitive_frames(g, obj, a + (b - a) * f)[idx]) for f in fr]
