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

The animation shows, beside the whole scene, a cutaway close-up of the
container the plan fills (:func:`cgplus.viz.render.interior_views` of the
scene after the plan, else before it), so that objects put into a closed
drawer in a cabinet in a wardrobe can be seen arriving.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..io.files import atomic_write_bytes
from ..problem import Action, Plan, apply_action
from ..viz.render import interior_camera, interior_view, interior_views, render_view
from .bullet import BulletScene, Camera

PLACE_LIFT = 2e-3
"""Placed objects start this far above their planned pose, so they never start in penetration."""

_FAR = 1000.0
"""Held objects wait this far above the scene (no collisions with it)."""

GIF_SIZE = (400, 300)
"""Width and height of each panel of an animation frame (pixels)."""
GIF_FRAME_MS = 600
JOINT_STEPS = 480
"""Physics steps (2 s) over which an ``open`` / ``close`` drives its joint."""
SWEEP_FRAMES = 3
"""Animation frames taken during a door's swing or a drawer's slide."""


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
        Frames written to the GIF (0 without one).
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


def _held(g: ContactGraph) -> set[str]:
    return {o for h in g.held() for o in g.subtree(h)}


def simulate(
    scene: ContactGraph,
    plan: Plan,
    *,
    settle_steps: int = 240,
    gif: str | None = None,
    drift_tol: tuple[float, float] = (0.01, math.radians(5)),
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
    gif : str, optional
        Write an animated GIF of the replay here (software rendering).
    drift_tol : (float, float)
        Translation (m) and rotation (rad) beyond which an object has drifted.

    Returns
    -------
    SimReport
    """
    if settle_steps < 0:
        raise ValueError(f"settle_steps must be >= 0, got {settle_steps}")
    tol_t, tol_r = drift_tol
    g = scene.copy()
    report = SimReport(actions=[str(a) for a in plan.actions])
    frames: list = []
    with BulletScene(g, visual=gif is not None) as world:
        camera = Camera(world.scene_aabb(), aspect=GIF_SIZE[0] / GIF_SIZE[1]) if gif else None
        closeup = _closeup(scene, plan) if gif else None

        def snap(caption: str) -> None:
            if camera is None:
                return
            panels = [(world.render(camera, *GIF_SIZE), "scene")]
            if closeup is not None:
                container, close_camera = closeup
                view = interior_view(g, container)
                panels.append((render_view(world, view, *GIF_SIZE, camera=close_camera), view.title))
            frames.append(_caption(panels, caption))

        reference = {o: np.array(T) for o, T in g.pose.items()}
        reported: set[str] = set()

        def check(index: int) -> None:
            held = _held(g)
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
    if gif is not None:
        report.frames = len(frames)
        _write_gif(gif, frames)
    return report


def _replay(
    world: BulletScene, g: ContactGraph, a: Action, i: int, reference: dict, reported: set, settle_steps: int, snap
) -> None:
    label = f"{i}: {a}"
    if a.type == "pick":
        apply_action(g, a)
        # out of the way: the held subtree waits far above, keeping its shape
        for o in g.subtree(a.object):
            world.set_pose(o, tf.translation([0.0, 0.0, _FAR]) @ g.pose[o])
        world.step(settle_steps)
        snap(label)
    elif a.type == "place":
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


def _closeup(scene: ContactGraph, plan: Plan):
    """(container, camera) of the animation's close-up, or None when no container holds movable objects.

    The container is the deepest one holding movable objects after the plan
    (else before it); the camera frames it with its contents both before and after.
    """
    end = plan.goal_scene.copy() if plan.goal_scene is not None else scene.copy()
    if plan.goal_scene is None:
        for a in plan.actions:
            apply_action(end, a)
    for g in (end, scene):
        views = interior_views(g)
        if views and views[0].container in scene.nodes:
            c = views[0].container
            boxes = [interior_view(h, c).aabb for h in (scene, end) if c in h.nodes]
            lo = np.min([b[0] for b in boxes], axis=0)
            hi = np.max([b[1] for b in boxes], axis=0)
            return c, interior_camera(replace(views[0], aabb=np.vstack([lo, hi])), GIF_SIZE[0] / GIF_SIZE[1])
    return None


def _caption(panels: list, text: str):
    """A PIL image of the RGB ``panels`` ``[(image, label), ...]`` side by side, under a white band with ``text``."""
    from PIL import Image, ImageDraw

    font, small = _font(14), _font(11)
    band, gap = 22, 4
    width = sum(rgb.shape[1] for rgb, _ in panels) + gap * (len(panels) - 1)
    im = Image.new("RGB", (width, max(rgb.shape[0] for rgb, _ in panels) + band), (255, 255, 255))
    draw = ImageDraw.Draw(im)
    x = 0
    for rgb, label in panels:
        im.paste(Image.fromarray(rgb), (x, band))
        if len(panels) > 1:
            draw.rectangle(draw.textbbox((x + 4, band + 3), label, font=small), fill=(255, 255, 255))
            draw.text((x + 4, band + 3), label, fill=(60, 60, 60), font=small)
        x += rgb.shape[1] + gap
    draw.text((6, 4), text, fill=(0, 0, 0), font=font)
    return im


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has no sized default font
        return ImageFont.load_default()


def _write_gif(path: str, frames: list) -> None:
    """Save ``frames`` (PIL images) as an animated GIF at ``path``, atomically."""
    buf = io.BytesIO()
    frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:], duration=GIF_FRAME_MS, loop=0)
    atomic_write_bytes(path, buf.getvalue())
