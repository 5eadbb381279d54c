"""``cgplus view``: the scene, its contact graph and a plan in a web browser (viser).

The page shows the scene in 3D (each primitive as a viser box or triangle
mesh, in the colours of :mod:`.palette`, an id label over every object), and
in the side panel the contact graph+ of the shown step (paper Fig. 2a, drawn
by :func:`.graph_plot.draw_contact_graph`), a slider with play / pause buttons
that step through the plan's actions (step ``k`` is the scene after ``k``
actions, replayed with :func:`cgplus.problem.apply_action`), the goal
configuration as transparent ghosts, and the violations of ``cgplus check``
(rules R1-R7 of formats.md): the objects of the violations at the shown step
are boxed in red and the list is in the panel.

An articulated container (``ObjectNode.joint``, motion.md) with a door has the
door's primitives under their own scene node, moved by ``joint_transform`` to
the joint value of the shown step; a drawer moves with its pose;
a robot trajectory (motion.md, ``cgplus-trajectory/1``) adds a time slider
that drives the arm (:mod:`.viewer_robot`).

:func:`capture` is the screenshot: a headless Chromium opens the served page,
the viewer waits until the browser has drawn a frame of the scene (viser's
``get_render`` round trip), and the whole page, panel included, is captured
over the Chrome DevTools protocol.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .._optional import require
from ..errors import CgplusError
from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..problem import Goal, Plan, apply_action
from .viewer_robot import RobotTrack

GHOST_OPACITY = 0.25
"""Opacity of the goal configuration's ghosts."""
HELD_LIFT = 0.08
"""A held subtree is drawn this far (m) above where it was picked, so the pick shows."""
VIOLATION_RGB = (230, 30, 30)
PLAY_PERIOD = 0.8
"""Seconds per plan step while playing."""
GRAPH_DPI = 90
LABEL_CONTENTS = 4
"""Objects named on a container's label (its contents); the rest are counted."""
SETTLE_CAPTURES = 6
"""Screenshots taken at most while waiting for two in a row to be identical (the page has settled)."""
HIDE_NOTIFICATIONS = "document.querySelectorAll('.mantine-Notifications-root').forEach(e => e.style.display = 'none')"
"""Run in the page before a screenshot: viser warns there that WebGL runs in software, which headless Chromium does."""


@dataclass
class Step:
    """One position of the slider: the scene after ``index`` actions and what is wrong in it."""

    index: int
    graph: ContactGraph
    caption: str
    violations: list = field(default_factory=list)


def plan_steps(initial: ContactGraph, plan: Plan | None, violations=()) -> list[Step]:
    """The scenes a plan passes through: step 0 is ``initial``, step k the scene after action k-1.

    ``violations`` (:class:`cgplus.rules.Violation`) are attached to the step
    they happen at: a scene violation (``action`` None) to step 0, one of
    action i to step i + 1.
    """
    g = initial.copy()
    steps = [Step(0, g.copy(), "initial scene")]
    for i, a in enumerate(plan.actions if plan is not None else ()):
        try:
            apply_action(g, a)
        except (KeyError, ValueError) as exc:  # a broken plan: show what can be shown, say where it stops
            steps.append(Step(i + 1, g.copy(), f"{i}. {a} (cannot be replayed: {exc})"))
            break
        steps.append(Step(i + 1, g.copy(), f"{i}. {a}"))
    for v in violations:
        k = 0 if v.action is None else min(v.action + 1, len(steps) - 1)
        steps[k].violations.append(v)
    return steps


def _rgb255(rgb) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in rgb)


_wxyz_position = tf.to_wxyz_position


def primitive_mesh(p) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(n, 3)`` and faces ``(m, 3)`` of a non-box primitive in its own frame (axes as formats.md)."""
    import trimesh

    if p.kind == "cylinder":
        m = trimesh.creation.cylinder(radius=p.radius, height=p.height, sections=48)
    elif p.kind == "cone":  # trimesh's cone has its base at z = 0; formats.md centres it
        m = trimesh.creation.cone(radius=p.radius, height=p.height, sections=48)
        m.apply_translation([0.0, 0.0, -p.height / 2])
    elif p.kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=p.radius)
    else:
        m = p.mesh
    return np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)


def moving_part(node) -> tuple[object, set[int]]:
    """The joint of a door-like container and the indices of the primitives it moves (motion.md).

    A drawer (``part: "all"``) has no separate moving part: its pose in the
    graph, and its subtree's, already are the displaced ones
    (:mod:`cgplus.graph.articulation`).
    """
    joint = node.joint
    if joint is None or joint.moves_all:
        return None, set()
    return joint, set(joint.part)


def graph_image(g: ContactGraph, title: str, node_highlight=None) -> np.ndarray:
    """The contact graph of ``g`` drawn as an RGB image ``(h, w, 3)`` uint8."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    from .graph_plot import draw_contact_graph, figure_size

    fig = Figure(figsize=figure_size(g), dpi=GRAPH_DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.01, 0.01, 0.98, 0.92))
    draw_contact_graph(g, ax, title=title, node_highlight=node_highlight)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=GRAPH_DPI)
    return np.asarray(Image.open(buf).convert("RGB"))


def tree_markdown(g: ContactGraph) -> str:
    """The parse tree of ``g`` as a nested Markdown list: each object under its parent, with the surface and status."""
    from ..graph import ROOT

    lines = []

    def walk(obj: str, depth: int) -> None:
        for c in sorted(g.children(obj)):
            status = f" ({g.status[c]})" if c in g.status else ""
            lines.append(f"{'  ' * depth}- **{c}**{status} on {obj}:{g.surface[c]}")
            walk(c, depth + 1)

    walk(ROOT, 0)
    held = [o for o in g.nodes if g.parent.get(o, "") is None]
    lines += [f"- **{o}** in the hand" for o in sorted(held)]
    return "\n".join(lines) or "(empty scene)"


def box_edges(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 12 edges ``(12, 2, 3)`` of the axis-aligned box from ``lo`` to ``hi``."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]  # differ in one axis
    return np.array([[corners[a], corners[b]] for a, b in pairs])


def scene_bounds(g: ContactGraph) -> np.ndarray:
    """World box ``(2, 3)`` of every object of ``g``."""
    boxes = np.stack([g.world_aabb(o) for o in g.nodes])
    return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])


class SceneViewer:
    """A viser server showing a scene, and optionally a plan, its goal, violations and a trajectory.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene.
    plan : Plan, optional
        Its actions become slider steps; its ``goal_scene`` (else the scene
        after the actions) is drawn as ghosts.
    goal : Goal, optional
        For R7 in the check; without it the plan is checked against R1-R6 only.
    trajectory : optional
        A ``cgplus.trajectory.Trajectory`` to play with the scene's robot.
    host, port : str, int
        Where to serve; port 0 picks a free one.
    """

    def __init__(self, scene: ContactGraph, plan: Plan | None = None, goal: Goal | None = None, *, trajectory=None,
                 host: str = "127.0.0.1", port: int = 8080, title: str = ""):  # fmt: skip
        viser = require("viser", extra="viewer")
        from ..rules import check_plan, check_scene

        self.scene, self.plan, self.goal = scene, plan, goal
        if plan is not None:
            self.violations = check_plan(scene, plan, goal if goal is not None else Goal())
        else:
            self.violations = check_scene(scene)
        self.steps = plan_steps(scene, plan, self.violations)
        self.goal_graph = self._goal_graph()
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner of its own; cgplus prints the URL
            self.server = viser.ViserServer(host=host, port=port or _free_port(host), verbose=False)
        self.server.gui.configure_theme(control_width="large")
        self.title = title or scene.name or "scene"
        self._lock = threading.RLock()
        self._graph_cache: dict[int, np.ndarray] = {}
        self._playing = threading.Event()
        self._stop = threading.Event()
        self._violation_nodes: list = []
        self._following = False  # the arm's slider is moving the step slider (viewer_robot)
        self._frames: dict[str, object] = {}
        self._moving: dict[str, object] = {}
        self._labels: dict[str, object] = {}
        self._labels_on = True
        self._inside_labels: set[str] = set()
        self._build_scene()
        self._build_gui()
        self.robot = None
        if trajectory is not None:
            self.robot = RobotTrack(self, trajectory)
        self.show_step(0)
        self._player = threading.Thread(target=self._play_loop, name="cgplus-viewer-play", daemon=True)
        self._player.start()

    # -- what is shown ------------------------------------------------------------
    def _goal_graph(self) -> ContactGraph | None:
        if self.plan is None or not self.plan.actions:
            return self.plan.goal_scene if self.plan is not None else None
        return self.plan.goal_scene if self.plan.goal_scene is not None else self.steps[-1].graph

    @property
    def url(self) -> str:
        host = self.server.get_host()
        return f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.server.get_port()}"

    def _add_object(self, root: str, g: ContactGraph, obj: str, rgb, opacity: float | None):
        """Scene node ``root/obj`` with the object's primitives under it; returns the object's frame."""
        node = g.nodes[obj]
        joint, moving = moving_part(node)
        scene = self.server.scene
        frame = scene.add_frame(f"{root}/{obj}", show_axes=False)
        if root == "/objects":
            self._frames[obj] = frame
        if joint is not None:
            part = scene.add_frame(f"{root}/{obj}/moving", show_axes=False)
            if root == "/objects":
                self._moving[obj] = part
            else:
                part.wxyz, part.position = _wxyz_position(self._joint_T(g, obj))
        for k, p in enumerate(node.primitives):
            name = f"{root}/{obj}/{'moving/' if k in moving else ''}p{k}"
            wxyz, pos = _wxyz_position(p.frame)
            color = _rgb255(rgb)
            if p.kind == "box":
                scene.add_box(name, color=color, dimensions=tuple(p.size), opacity=opacity, wxyz=wxyz, position=pos)
            else:
                v, f = primitive_mesh(p)
                scene.add_mesh_simple(name, v, f, color=color, opacity=opacity, flat_shading=p.kind == "mesh",
                                      wxyz=wxyz, position=pos)  # fmt: skip
        if root == "/objects":
            box = node.local_aabb()
            top = np.array([(box[0, 0] + box[1, 0]) / 2, (box[0, 1] + box[1, 1]) / 2, box[1, 2] + 0.01])
            self._labels[obj] = scene.add_label(f"{root}/{obj}/label", obj, position=top, anchor="bottom-center")
        return frame

    def _joint_T(self, g: ContactGraph, obj: str) -> np.ndarray:
        """Displacement, in the object frame, of the door of ``obj`` at its joint value in ``g``."""
        from ..graph.articulation import joint_transform, joint_value

        return np.asarray(joint_transform(g.nodes[obj].joint, joint_value(g, obj)), float)

    def _build_scene(self) -> None:
        from .palette import GROUND, scene_colors

        scene = self.server.scene
        scene.set_up_direction("+z")
        lo, hi = scene_bounds(self.scene)
        size = float(max(hi[0] - lo[0], hi[1] - lo[1], 0.5)) * 1.6
        centre = (lo + hi) / 2
        scene.add_grid("/ground", width=size, height=size, position=(centre[0], centre[1], 0.0),
                       plane="xy", cell_size=0.1, section_size=0.5, cell_color=_rgb255(GROUND))  # fmt: skip
        colors = scene_colors(self.scene)
        for o in self.scene.nodes:
            self._add_object("/objects", self.scene, o, colors[o], None)
        self._ghosts = []
        if self.goal_graph is not None:  # only what the plan moves: a ghost on top of its object hides nothing
            for o, n in self.goal_graph.nodes.items():
                if n.movable and not np.allclose(self.goal_graph.pose[o], self.scene.pose[o], atol=1e-6):
                    frame = self._add_object("/ghosts", self.goal_graph, o, colors[o], GHOST_OPACITY)
                    frame.wxyz, frame.position = _wxyz_position(self.goal_graph.pose[o])
                    self._ghosts.append(frame)
        extent = hi - lo
        distance = max(float(np.linalg.norm(extent)), 0.6) * 0.95
        eye = centre + distance * np.array([0.55, -0.75, 0.55])
        self.server.initial_camera.position = tuple(eye)
        self.server.initial_camera.look_at = tuple(centre)
        self.camera = (eye, centre)

    def _build_gui(self) -> None:
        gui = self.server.gui
        verdict = (
            "valid" if not self.violations else f"**{len(self.violations)} violation(s)** (red boxes at their step)"
        )
        if self.plan is None:
            head = f"### {self.title}\n{len(self.scene.nodes)} objects; check: {verdict}"
        else:
            reason = f" ({self.plan.reason})" if self.plan.reason else ""
            head = (
                f"### {self.title}\nplan **{self.plan.status.value}**{reason}, {len(self.plan.actions)} actions; "
                f"check: {verdict}"
            )
        gui.add_markdown(head)
        n = len(self.steps) - 1
        self.slider = None
        if n > 0:
            self.slider = gui.add_slider("step", min=0, max=n, step=1, initial_value=0)
            self.slider.on_update(lambda _: None if self._following else self.show_step(int(self.slider.value)))
            buttons = gui.add_button_group("play", options=("play", "pause", "<", ">"))

            @buttons.on_click
            def _(event) -> None:
                choice = event.target.value
                if choice == "play":
                    if int(self.slider.value) >= n:
                        self.slider.value = 0
                    self._playing.set()
                elif choice == "pause":
                    self._playing.clear()
                else:
                    self._playing.clear()
                    self.slider.value = int(np.clip(int(self.slider.value) + (1 if choice == ">" else -1), 0, n))

        self.caption = gui.add_markdown("")
        if self._ghosts:
            ghosts = gui.add_checkbox("goal ghosts", initial_value=True)

            @ghosts.on_update
            def _(_) -> None:
                for h in self._ghosts:
                    h.visible = ghosts.value

        labels = gui.add_checkbox("labels", initial_value=True)

        @labels.on_update
        def _(_) -> None:
            self._labels_on = bool(labels.value)
            for o, h in self._labels.items():
                h.visible = self._labels_on and o not in self._inside_labels

        self.problems = gui.add_markdown("")  # above the graph, so that a screenshot shows it
        self.graph = gui.add_image(self._graph(0), label="contact graph+")
        with gui.add_folder("contact graph+ as text", expand_by_default=False):
            self.tree = gui.add_markdown(tree_markdown(self.steps[0].graph))

    def _graph(self, k: int) -> np.ndarray:
        if k not in self._graph_cache:
            step = self.steps[k]
            bad = {o: "#d62728" for v in step.violations for o in v.objects if o in step.graph.nodes}
            self._graph_cache[k] = graph_image(step.graph, f"step {k}", node_highlight=bad or None)
        return self._graph_cache[k]

    def show_step(self, k: int, graph: ContactGraph | None = None) -> None:
        """Put every object where it is after ``k`` actions, and update the panel.

        ``graph`` (the arm's track, :mod:`.viewer_robot`) replaces the step's
        scene for the poses: a held object on the tool, a door half open.
        """
        with self._lock:
            step = self.steps[int(np.clip(k, 0, len(self.steps) - 1))]
            g = step.graph if graph is None else graph
            held = set() if graph is not None else {o for h in g.held() for o in g.subtree(h)}
            for o, frame in self._frames.items():
                T = g.pose[o].copy()
                if o in held:
                    T[2, 3] += HELD_LIFT
                frame.wxyz, frame.position = _wxyz_position(T)
            self._label_objects(g)
            for o, part in self._moving.items():
                part.wxyz, part.position = _wxyz_position(self._joint_T(g, o))
            if getattr(self, "shown", None) == step.index and graph is not None:
                return  # same step: the panel and the violation boxes stand
            for h in self._violation_nodes:
                h.remove()
            self._violation_nodes = []
            for i, o in enumerate(sorted({o for v in step.violations for o in v.objects if o in g.nodes})):
                lo, hi = step.graph.world_aabb(o)
                self._violation_nodes.append(
                    self.server.scene.add_line_segments(
                        f"/violations/v{i}",
                        box_edges(lo - 0.005, hi + 0.005),
                        VIOLATION_RGB,
                        thickness=3.0,
                        thickness_units="screen",
                    )  # fmt: skip
                )
            self.caption.content = f"**step {step.index}/{len(self.steps) - 1}**: {step.caption}"
            self.problems.content = (
                "\n".join(f"- {v}" for v in step.violations) if step.violations else "no violation at this step"
            )
            self.graph.image = self._graph(step.index)
            self.tree.content = tree_markdown(step.graph)
            self.shown = step.index

    def _label_objects(self, g: ContactGraph) -> None:
        """One label per object, but movable objects inside a container are listed on the container's label.

        Labels of everything in a cabinet or a drawer would pile up in one
        unreadable clump; a held object says so.
        """
        within = {o: g.containers_of(o) for o in self._labels if o in g.nodes and g.parent.get(o, "") is not None}
        inside = {o for o, cs in within.items() if cs and g.nodes[o].movable}
        contents: dict[str, list[str]] = {}
        for o in sorted(inside):  # on the nearest container whose own label shows
            host = next((c for c in within[o] if c not in inside), within[o][-1])
            contents.setdefault(host, []).append(o)
        for o, label in self._labels.items():
            if g.parent.get(o, "") is None:
                text = f"{o} (held)"
            elif o in contents:
                shown = contents[o][:LABEL_CONTENTS]
                more = len(contents[o]) - len(shown)
                text = f"{o}: {', '.join(shown)}" + (f" and {more} more" if more else "")
            else:
                text = o
            label.text = text
            label.visible = self._labels_on and o not in inside
        self._inside_labels = inside

    def look_from(self, eye) -> None:
        """Put the camera at ``eye`` (world x, y, z), looking at the scene's centre."""
        eye = np.asarray(eye, float)
        centre = self.camera[1]
        if np.allclose(eye, centre):
            raise ValueError("the camera cannot stand at the scene's centre it looks at")
        self.server.initial_camera.position = tuple(eye)
        self.camera = (eye, centre)

    def go_to(self, k: int) -> None:
        """Show step ``k`` and move the slider there."""
        k = int(np.clip(k, 0, len(self.steps) - 1))
        if self.slider is not None:
            self.slider.value = k
        self.show_step(k)

    def _play_loop(self) -> None:
        while not self._stop.is_set():
            if not self._playing.wait(0.2) or self.slider is None:
                continue
            time.sleep(PLAY_PERIOD)
            if not self._playing.is_set():
                continue
            nxt = int(self.slider.value) + 1
            if nxt > self.slider.max:
                self._playing.clear()
            else:
                self.slider.value = nxt

    def close(self) -> None:
        self._stop.set()
        self._playing.clear()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()


def _free_port(host: str) -> int:
    import socket

    with socket.socket() as s:
        s.bind((host if host not in ("", "0.0.0.0") else "127.0.0.1", 0))
        return s.getsockname()[1]


class ScreenshotTimeout(CgplusError):
    """The browser did not show the page in time: a negative answer (exit 1), not bad input."""


def capture(viewer: SceneViewer, out_png: str, width: int = 1400, height: int = 900, timeout: float = 60.0) -> None:
    """Screenshot of the served page in a headless Chromium, written to ``out_png`` (see :mod:`.browser`).

    Raises :class:`ScreenshotTimeout` when no screenshot came within ``timeout`` seconds.
    """
    try:
        _capture(viewer, out_png, width, height, timeout)
    except TimeoutError as exc:  # a websocket's or viser's wait, past the deadline
        raise ScreenshotTimeout(f"no screenshot within {timeout:g} s (the browser is slow: try --timeout)") from exc


def _capture(viewer: SceneViewer, out_png: str, width: int, height: int, timeout: float) -> None:
    from ..io.files import atomic_write_bytes
    from .browser import capture_page, headless_browser

    before = set(viewer.server.get_clients())
    with headless_browser(viewer.url, width, height) as port:
        deadline = time.monotonic() + timeout
        while not set(viewer.server.get_clients()) - before:
            if time.monotonic() > deadline:
                raise ScreenshotTimeout(f"headless Chromium did not connect to {viewer.url} within {timeout:g} s")
            time.sleep(0.1)
        client = viewer.server.get_clients()[min(set(viewer.server.get_clients()) - before)]
        eye, centre = viewer.camera
        client.camera.position, client.camera.look_at = tuple(eye), tuple(centre)
        # a frame of the canvas comes back only once the browser has applied and drawn the scene
        client.get_render(
            height // 2, width // 2, transport_format="jpeg", timeout=max(1.0, deadline - time.monotonic())
        )
        # the page fades in and the panel's image arrives after the canvas: capture until two captures agree
        png, previous = None, b""
        for _ in range(SETTLE_CAPTURES):
            time.sleep(0.5)
            png = capture_page(port, timeout=max(1.0, deadline - time.monotonic()), script=HIDE_NOTIFICATIONS)
            if png == previous or time.monotonic() > deadline:
                break
            previous = png
    atomic_write_bytes(out_png, png)


def view(scene: ContactGraph, plan: Plan | None = None, goal: Goal | None = None, *, trajectory=None,
         port: int = 8080, host: str = "127.0.0.1", screenshot: str | None = None, step: int | None = None,
         camera=None, timeout: float = 60.0, announce=print) -> None:  # fmt: skip
    """Serve the viewer until interrupted (Ctrl-C), or write one screenshot and return.

    ``step`` is the plan step shown first (default 0: the initial scene, with the goal as ghosts).
    ``camera`` ``(x, y, z)`` is where the camera stands (it looks at the scene's centre); ``timeout`` bounds
    the screenshot (:class:`ScreenshotTimeout` past it).
    """
    import logging

    # a browser that reconnects while the server starts or stops makes websockets log a handshake traceback
    logging.getLogger("websockets.server").setLevel(logging.CRITICAL)
    viewer = SceneViewer(scene, plan, goal, trajectory=trajectory, host=host, port=port)
    try:
        if camera is not None:
            viewer.look_from(camera)
        if step is not None:
            viewer.go_to(step)
        if screenshot:
            capture(viewer, screenshot, timeout=timeout)
            return
        announce(f"viewer at {viewer.url} (Ctrl-C to stop)")
        while True:
            time.sleep(1.0)
    finally:
        viewer.close()
