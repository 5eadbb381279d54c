"""The arm in the browser viewer: a robot trajectory (motion.md, ``cgplus-trajectory/1``) on a time slider.

The scene's robot (``ContactGraph.robot``, a :class:`cgplus.robot.RobotSpec`)
is drawn from its URDF with viser's ``ViserUrdf`` (yourdfpy), standing at the
base station of the shown segment. The trajectory's waypoints, with straight
pieces in joint space cut at most :data:`MAX_STEP` rad apart, are the
positions of an ``arm`` slider; at each one

- the arm takes the joint values (the fingers the segment's ``gripper`` opening),
- the scene is the plan step of the segment's action (after it from the
  action's ``retreat`` on, and after its ``open`` / ``close`` segment), and
- a held object rides on the tool at its ``grasp`` with its descendants, and
  during an ``open`` / ``close`` segment the joint moves in proportion to the
  segment's progress.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from .._optional import require
from ..errors import InputError
from ..geometry import transforms as tf

MAX_STEP = 0.05
"""Largest joint change (rad) between two positions of the arm slider."""
ARM_PERIOD = 1 / 30
"""Seconds per arm slider position while playing."""
EFFECT = ("retreat", "open", "close")
"""Segment kinds from which on the segments of an action show the scene after it (a retreat from a placed
object; the segments that follow an open or a close)."""


def samples(trajectory) -> list[tuple[int, np.ndarray, float]]:
    """``(segment index, joint values (n,), fraction of the segment done)`` along the whole trajectory."""
    out = []
    for k, seg in enumerate(trajectory.segments):
        path = np.asarray(seg.path, float).reshape(len(seg.path), -1)
        pieces = [path[:1]]
        for a, b in zip(path[:-1], path[1:], strict=True):
            n = max(1, int(np.ceil(np.abs(b - a).max() / MAX_STEP)))
            pieces.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
        qs = np.vstack(pieces)
        for i, q in enumerate(qs):
            out.append((k, q, i / max(1, len(qs) - 1)))
    return out


def after_action(trajectory) -> list[bool]:
    """For each segment, whether it shows the scene after its action: from the action's retreat on
    (a place or a pick done), and after its open or close segment (which sweeps the joint itself)."""
    out, seen = [], set()
    for seg in trajectory.segments:
        kind = str(seg.kind)
        out.append(seg.action in seen or kind == "retreat")
        if kind in EFFECT:
            seen.add(seg.action)
    return out


class RobotTrack:
    """The scene's robot in ``viewer``, moved along ``trajectory`` by an ``arm`` slider (see the module docstring)."""

    def __init__(self, viewer, trajectory):
        robot = getattr(viewer.scene, "robot", None)
        if robot is None:
            raise InputError(
                "a trajectory needs a scene with a robot (docs/motion.md, top-level robot)", path="$.robot"
            )
        yourdfpy = require("yourdfpy", extra="motion")
        extras = require("viser.extras", extra="viewer")
        self.viewer, self.trajectory, self.robot = viewer, trajectory, robot
        self.urdf = yourdfpy.URDF.load(
            robot.urdf_path, load_meshes=True, build_scene_graph=True, filename_handler=_mesh_files(robot.urdf_path)
        )
        server = viewer.server
        self.base = server.scene.add_frame("/robot", show_axes=False)
        self.arm = extras.ViserUrdf(server, self.urdf, root_node_name="/robot")
        self.names = list(self.urdf.actuated_joint_names)
        self.arm_index = [self.names.index(j) for j in trajectory.joints]
        fingers = set(getattr(robot, "finger_links", ()))
        self.finger_index = [
            i for i, j in enumerate(self.names) if self.urdf.joint_map[j].child in fingers or "finger" in j
        ]
        self.samples = samples(trajectory)
        self.after = after_action(trajectory)
        home = np.asarray(getattr(robot, "home", np.zeros(len(self.arm_index))), float)
        if not self.samples:  # an empty trajectory (failed on the first action): the arm at home
            self.samples = [(-1, home, 0.0)]
        self._playing = threading.Event()
        gui = server.gui
        gui.add_markdown(
            f"**arm**: trajectory {trajectory.status.value}, {len(trajectory.segments)} segments"
            + (f" ({trajectory.reason})" if trajectory.reason else "")
        )
        self.slider = gui.add_slider("arm", min=0, max=len(self.samples) - 1, step=1, initial_value=0)
        self.slider.on_update(lambda _: self.show(int(self.slider.value)))
        buttons = gui.add_button_group("arm play", options=("play arm", "pause arm"))

        @buttons.on_click
        def _(event) -> None:
            if event.target.value == "play arm":
                if int(self.slider.value) >= len(self.samples) - 1:
                    self.slider.value = 0
                self._playing.set()
            else:
                self._playing.clear()

        threading.Thread(target=self._play, name="cgplus-viewer-arm", daemon=True).start()
        self.show(0)  # the arm where the trajectory starts, before its slider is touched

    def _cfg(self, q: np.ndarray, gripper: float | None) -> np.ndarray:
        cfg = np.zeros(len(self.names))
        cfg[self.arm_index] = q
        if gripper is not None:
            for i in self.finger_index:  # a parallel gripper: each finger half the opening
                cfg[i] = gripper / 2
        return cfg

    def _tool(self, base: np.ndarray) -> np.ndarray:
        return base @ np.asarray(self.urdf.get_transform(self.robot.tool_link, self.urdf.base_link), float)

    def show(self, k: int) -> None:
        """The arm, and the scene around it, at position ``k`` of the slider."""
        from ..graph import articulation

        seg_i, q, frac = self.samples[int(np.clip(k, 0, len(self.samples) - 1))]
        if seg_i < 0:
            self.arm.update_cfg(self._cfg(q, None))
            return
        seg = self.trajectory.segments[seg_i]
        base = np.asarray(self.robot.bases[seg.base], float)
        self.base.wxyz, self.base.position = tf.to_wxyz_position(base)
        self.arm.update_cfg(self._cfg(q, seg.gripper))
        step = seg.action + (1 if self.after[seg_i] else 0)
        steps = self.viewer.steps
        step = int(np.clip(step, 0, len(steps) - 1))
        g = steps[step].graph.copy()
        if str(seg.kind) in ("open", "close"):
            obj = self.viewer.plan.actions[seg.action].object if self.viewer.plan is not None else None
            if obj in g.nodes and g.nodes[obj].joint is not None:
                q0 = articulation.joint_value(steps[seg.action].graph, obj)
                q1 = articulation.joint_value(steps[min(seg.action + 1, len(steps) - 1)].graph, obj)
                articulation.set_joint(g, obj, q0 + frac * (q1 - q0))
        if seg.holding is not None and seg.holding.object in g.nodes:
            o = seg.holding.object
            T = self._tool(base) @ np.asarray(seg.holding.grasp, float)
            delta = T @ tf.inverse(g.pose[o])
            for d in g.subtree(o):
                g.pose[d] = delta @ g.pose[d]
        v = self.viewer
        if v.slider is not None and int(v.slider.value) != step:
            v._following = True  # the step slider follows the arm, without redrawing the step's own scene
            try:
                v.slider.value = step
            finally:
                v._following = False
        v.show_step(step, graph=g)

    def _play(self) -> None:
        while not self.viewer._stop.is_set():
            if not self._playing.wait(0.2):
                continue
            time.sleep(ARM_PERIOD)
            nxt = int(self.slider.value) + 1
            if nxt >= len(self.samples):
                self._playing.clear()
            else:
                self.slider.value = nxt


def _mesh_files(urdf_path: str):
    """A yourdfpy filename handler: ``package://x/y.obj`` and relative names looked up beside the URDF and above it.

    pybullet_data's URDFs name their meshes ``package://meshes/...`` relative to
    the URDF's own folder, which yourdfpy's default handlers do not find.
    """
    import os

    here = os.path.dirname(os.path.abspath(urdf_path))
    bases = [here, os.path.dirname(here), os.path.dirname(os.path.dirname(here))]

    def handler(fname: str) -> str:
        name = fname.split("://", 1)[-1]
        for base in bases:
            for candidate in (os.path.join(base, name), os.path.join(base, name.split("/", 1)[-1])):
                if os.path.isfile(candidate):
                    return candidate
        return fname

    return handler
