"""Animated GIFs of a plan's physics replay (``cgplus simulate --gif``).

:func:`animate_plan` runs :func:`cgplus.sim.simulate` with a
:class:`GifRecorder` watching it. Each frame shows, beside the whole scene, a
cutaway close-up of the container the plan fills (:func:`.render.interior_views`
of the scene after the plan, else before it), so that objects put into a
closed drawer in a cabinet in a wardrobe can be seen arriving.
"""

from __future__ import annotations

import io
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from .._optional import require
from ..graph import ContactGraph
from ..io.files import atomic_write_bytes
from ..problem import Plan, apply_action
from .palette import GROUND, scene_colors
from .render import interior_camera, interior_view, interior_views, render_view

GIF_SIZE = (400, 300)
"""Width and height of each panel of an animation frame (pixels)."""
GIF_FRAME_MS = 600
"""Time each frame is shown (milliseconds)."""


class GifRecorder:
    """A :class:`cgplus.sim.replay.Recorder` that keeps one captioned picture per step.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene (its colours and the close-up's container come from it).
    plan : Plan
        The plan replayed.
    """

    def __init__(self, scene: ContactGraph, plan: Plan):
        require("PIL.Image", extra="viz")  # fail before a long replay, not after it
        self.colors = scene_colors(scene)
        self.ground = GROUND
        self.frames: list = []
        self._closeup = _closeup(scene, plan)
        self._camera = None

    def start(self, world, scene: ContactGraph, plan: Plan) -> None:
        from ..sim.bullet import Camera

        self._camera = Camera(world.scene_aabb(), aspect=GIF_SIZE[0] / GIF_SIZE[1])

    def frame(self, world, g: ContactGraph, caption: str) -> None:
        panels = [(world.render(self._camera, *GIF_SIZE), "scene")]
        if self._closeup is not None:
            container, close_camera = self._closeup
            view = interior_view(g, container)
            panels.append((render_view(world, view, *GIF_SIZE, camera=close_camera), view.title))
        self.frames.append(_caption(panels, caption))

    def save(self, path) -> None:
        """Write the frames as an animated GIF at ``path``, atomically."""
        write_gif(path, self.frames)


def write_gif(path, frames: list) -> None:
    """Write PIL ``frames`` as an animated GIF at ``path``, atomically."""
    if not frames:
        raise ValueError("no frames recorded")
    buf = io.BytesIO()
    first, *rest = frames
    first.save(buf, format="GIF", save_all=True, append_images=rest, duration=GIF_FRAME_MS, loop=0)
    atomic_write_bytes(path, buf.getvalue())


def animate_plan(
    scene: ContactGraph,
    plan: Plan,
    path,
    *,
    settle_steps: int = 240,
    drift_tol: tuple[float, float] = (0.01, math.radians(5)),
):
    """Replay ``plan`` in simulation (:func:`cgplus.sim.simulate`) and write its animation to ``path`` (GIF).

    Returns
    -------
    cgplus.sim.SimReport
        What the replay saw; ``frames`` is the number of frames written.
    """
    from ..sim import simulate

    if Path(path).suffix.lower() != ".gif":
        raise ValueError(f"path: an animation is written as GIF, got {str(path)!r}")
    recorder = GifRecorder(scene, plan)
    report = simulate(scene, plan, settle_steps=settle_steps, drift_tol=drift_tol, recorder=recorder)
    recorder.save(path)
    return report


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
    Image = require("PIL.Image", extra="viz")
    ImageDraw = require("PIL.ImageDraw", extra="viz")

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
    ImageFont = require("PIL.ImageFont", extra="viz")
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has no sized default font
        return ImageFont.load_default()


class CaptionedFrames:
    """A recorder for :func:`cgplus.sim.arm.simulate_arm`: captioned frames for :func:`write_gif`."""

    def __init__(self):
        require("PIL.Image", extra="viz")
        self.frames: list = []

    def frame(self, image, caption: str) -> None:
        self.frames.append(_caption([(image, "scene")], caption))


def animate_trajectory(scene: ContactGraph, plan: Plan, traj, gif: str) -> int:
    """Write an animated GIF of the arm carrying out ``plan`` along ``traj`` (kinematic); returns the frame count."""
    from ..motion.world import RobotWorld
    from ..sim.arm import FRAMES_PER_SEGMENT, GIF_SIZE, _camera, _samples

    g = scene.copy()
    frames = []
    acts = plan.actions
    with RobotWorld(g, scene.robot, visual=True) as world:
        camera = _camera(world, scene)

        def snap(text: str) -> None:
            frames.append(_caption([(world.scene.render(camera, *GIF_SIZE), "scene")], text))

        applied = 0
        world.set_gripper(scene.robot.max_width)
        snap("initial scene")
        for s in traj.segments:
            while applied < min(s.action, len(acts)):
                apply_action(g, acts[applied])
                applied += 1
            world.release()
            world.set_base(s.base)
            world.sync(g)
            if s.gripper is not None:
                world.set_gripper(s.gripper)
            if s.holding is not None and s.holding.object in g.nodes:
                world.set_q(s.path[0])
                world.hold(g, s.holding.object, s.holding.grasp)
            label = f"action {s.action}: {acts[s.action] if s.action < len(acts) else ''} ({s.kind.value})"
            for w in _samples(s, FRAMES_PER_SEGMENT):
                world.set_q(s.path[w])
                snap(label)
            if s.kind.value in ("transfer", "open", "close", "retreat"):
                while applied < min(s.action + 1, len(acts)):
                    apply_action(g, acts[applied])
                    applied += 1
        world.release()
        world.sync(g)
        snap("done")
    write_gif(gif, frames)
    return len(frames)
