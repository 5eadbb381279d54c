"""Replay a plan in a physics simulator and report what moved (``cgplus simulate``).

The paper validates plans in simulation before a robot runs them (section V);
this is the quasi-static check behind that: settle the scene under gravity,
then carry out each action kinematically (a pick lifts the held subtree out of
the scene, a place teleports it to its planned poses 2 mm above the surface
and lets it settle) and watch every object that is not in the hand. An object
*drifts* when it moves more than ``drift_tol`` from its pose when it was last
placed (or from its settled initial pose). Doors and drawers (motion.md)
are articulated bodies: ``open`` and ``close`` drive their joint slowly, so a
door knocks what stands in its swing (reported as drift) and a drawer
carries its load out and back (held to it while it moves, quasi-statically,
then let settle).

A *recorder* (:class:`Recorder`) may watch the replay: it is called with the
simulated world after every step. :func:`cgplus.viz.animate_plan` records an
animated GIF that way; this module draws nothing itself, so that ``sim`` never
imports ``viz`` (the drawing layer sits above the simulation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np

from ..errors import InputError
from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..problem import Action, ActionType, Plan, apply_action
from .bullet import BulletScene

PLACE_LIFT = 2e-3
"""Placed objects start this far above their planned pose, so they never start in penetration."""

_FAR = 1000.0
"""Held objects wait this far above the scene (no collisions with it)."""

JOINT_STEPS = 480
"""Physics steps (2 s) over which an ``open`` / ``close`` drives its joint."""
SWEEP_FRAMES = 3
"""Animation frames taken during a door's swing or a drawer's slide."""


class Recorder(Protocol):
    """What watches a replay (e.g. :class:`cgplus.viz.animation.GifRecorder`).

    ``colors`` (object id to RGB in [0, 1]) and ``ground`` colour the bodies;
    :meth:`start` is called once the world is built, :meth:`frame` after each
    step with the graph as it stands and a caption.
    """

    colors: Mapping[str, tuple[float, float, float]]
    ground: tuple[float, float, float]

    def start(self, world: BulletScene, scene: ContactGraph, plan: Plan) -> None: ...

    def frame(self, world: BulletScene, g: ContactGraph, caption: str) -> None: ...


class Drift(NamedTuple):
    """An object that moved: after action ``action_index`` (-1: initial settling)."""

    action_index: int
    object: str
    translation: float
    rotation: float


@dataclass
class SimReport:
    """What :func:`simulate` saw.

    Attributes
    ----------
    drifts : list of Drift
        Each object that moved beyond tolerance, at the action after which it was
        first seen out of place (an object is reported again only after it is placed again).
    final_poses : dict of str to (4, 4) float
        Simulated world pose of every object at the end.
    actions : list of str
        The replayed actions, for messages.
    frames : int
        Frames recorded (0 without a recorder).
    """

    drifts: list[Drift] = field(default_factory=list)
    final_poses: dict = field(default_factory=dict)
    actions: list[str] = field(default_factory=list)
    frames: int = 0

    @property
    def ok(self) -> bool:
        """True when nothing moved."""
        return not self.drifts

    def lines(self) -> list[str]:
        """One line a person can read per drift."""
        out = []
        for d in self.drifts:
            when = (
                "initial settling"
                if d.action_index < 0
                else f"action {d.action_index} ({self.actions[d.action_index]})"
            )
            out.append(
                f"{when}: {d.object} moved {d.translation * 100:.1f} cm, turned {math.degrees(d.rotation):.1f} deg"
            )
        return out


def simulate(
    scene: ContactGraph,
    plan: Plan,
    *,
    settle_steps: int = 240,
    drift_tol: tuple[float, float] = (0.01, math.radians(5)),
    recorder: Recorder | None = None,
) -> SimReport:
    """Replay ``plan`` on ``scene`` in PyBullet and report objects that drift.

    Parameters
    ----------
    scene : ContactGraph
        Initial scene (not modified).
    plan : Plan
        Its actions are replayed in order; a plan without actions only settles the scene.
    settle_steps : int
        Physics steps (1/240 s each) after the initial scene and after each pick and place.
    drift_tol : (float, float)
        Translation (m) and rotation (rad) beyond which an object has drifted.
    recorder : Recorder, optional
        Called with the world after every step (pictures: :func:`cgplus.viz.animate_plan`).

    Returns
    -------
    SimReport
    """
    if not isinstance(scene, ContactGraph):
        raise TypeError(f"scene must be a ContactGraph (see cgplus.load_scene), not {type(scene).__name__}")
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a Plan (see cgplus.load_plan), not {type(plan).__name__}")
    if isinstance(settle_steps, bool) or not isinstance(settle_steps, int) or settle_steps < 0:
        raise ValueError(f"settle_steps must be an integer >= 0, got {settle_steps!r}")
    tol_t, tol_r = drift_tol
    g = scene.copy()
    report = SimReport(actions=[str(a) for a in plan.actions])
    visual = recorder is not None
    colors = dict(recorder.colors) if visual else None
    ground = recorder.ground if visual else None
    with BulletScene(g, visual=visual, colors=colors, ground_color=ground) as world:
        if recorder is not None:
            recorder.start(world, scene, plan)

        def snap(caption: str) -> None:
            if recorder is not None:
                recorder.frame(world, g, caption)
                report.frames += 1

        reference = {o: np.array(T) for o, T in g.pose.items()}
        reported: set[str] = set()

        def check(index: int) -> None:
            held = g.in_hand()
            for o in g.nodes:
                if o in held or o in reported:
                    continue
                dt, dr = tf.pose_distance(world.pose(o), reference[o])
                if dt > tol_t or dr > tol_r:
                    report.drifts.append(Drift(index, o, dt, dr))
                    reported.add(o)

        snap("initial scene")
        world.step(settle_steps)
        check(-1)
        reference = world.poses()
        reported.clear()
        snap("settled")

        for i, a in enumerate(plan.actions):
            _replay(world, g, a, i, reference, reported, settle_steps, snap)
            check(i)
        report.final_poses = world.poses()
    return report


def _replay(
    world: BulletScene, g: ContactGraph, a: Action, i: int, reference: dict, reported: set, settle_steps: int, snap
) -> None:
    label = f"{i}: {a}"
    if a.type == ActionType.PICK:
        apply_action(g, a)
        # out of the way: the held subtree waits far above, keeping its shape
        for o in g.subtree(a.object):
            world.set_pose(o, tf.translation([0.0, 0.0, _FAR]) @ g.pose[o])
        world.step(settle_steps)
        snap(label)
    elif a.type == ActionType.PLACE:
        if a.target in g.subtree(a.object):
            # the tree would become a cycle; cgplus check reports this as R4
            raise InputError(
                f"action {i} places {a.object} on {a.target}, which {a.object} carries", path=f"$.actions[{i}].on"
            )
        apply_action(g, a)
        lift = tf.translation([0.0, 0.0, PLACE_LIFT])
        for o in g.subtree(a.object):
            world.set_pose(o, lift @ g.pose[o])
            reference[o] = np.array(g.pose[o])
            reported.discard(o)
        snap(label)
        world.step(settle_steps)
        snap(label + " (settled)")
    else:
        apply_action(g, a)
        o = a.object
        riding = g.subtree(o) if g.nodes[o].joint is not None and g.nodes[o].joint.moves_all else [o]
        if o in world.joint:
            # the door swings / the drawer slides, pushing whatever is in its way; a drawer's load rides on it
            steps = max(JOINT_STEPS, settle_steps)
            marks = {steps * k // (SWEEP_FRAMES + 1) for k in range(1, SWEEP_FRAMES + 1)}
            world.drive_joint(
                o,
                g.q.get(o, 0.0),
                steps,
                lambda k: snap(f"{label} ({100 * k // steps}%)") if k in marks else None,
                carry=riding[1:] if g.nodes[o].joint.moves_all else (),
            )
            world.step(settle_steps)
        elif g.nodes[o].joint is not None:  # a movable drawer is a plain body: it and its load are moved
            for d in riding:
                world.set_pose(d, g.pose[d])
        for d in riding if g.nodes[o].joint is not None else []:
            reference[d] = np.array(g.pose[d])
            reported.discard(d)
        snap(label)
