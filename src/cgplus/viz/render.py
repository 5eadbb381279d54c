"""Pictures of a scene: PyBullet's software TinyRenderer (no GPU, no display).

Each object is drawn with its own geometry in its colour (:mod:`.palette`;
fixtures grey) on a light floor tile, seen from the front (-y) side and above,
with the camera framing the scene's bounding box.

Objects inside containers (a drawer in a cabinet in a wardrobe, paper Fig. 5)
are hidden by the containers' panels, so :func:`interior_views` describes a
*cutaway* close-up of each container that holds movable objects: a camera
looking down into it, and the panels of the container and of its enclosing
containers (roofs and shelves above the contents, walls in front of them)
that are left out of the picture. :func:`render_interior` draws one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..geometry.collision import aabb
from ..graph import ContactGraph, articulation
from .palette import GROUND, scene_colors

INTERIOR_AZIMUTH = 15.0
INTERIOR_ELEVATION = 52.0
"""Viewing direction (degrees) of the close-ups: steep enough to see over a drawer's side walls."""
INTERIOR_FOV = 30.0
"""Vertical field of view (degrees) of the close-ups: narrow, so near panels do not loom."""

CUTAWAY_TOL = 5e-3
"""A panel within this distance (m) of a contain box's face still counts as outside it (panels touch the box)."""

CUTAWAY_AXIS_MIN = 0.25
"""Only box faces whose normal has at least this component towards the eye are cut open."""


@dataclass(frozen=True)
class InteriorView:
    """A cutaway close-up of one container.

    Attributes
    ----------
    container : str
        The container looked into.
    box : (2, 3) float
        World box of its contain volumes that hold the movable objects.
    contents : tuple of str
        Movable objects inside it (through any depth of stacking), by id.
    hidden : dict of str to tuple of int
        Primitives left out of the picture, by object (every primitive of an
        object that lies wholly above or in front of the box, e.g. a book on
        the shelf above).
    aabb : (2, 3) float
        World box the camera frames: the container and its contents.
    azimuth, elevation : float
        Viewing direction in degrees, as in :func:`render_scene`.
    """

    container: str
    box: np.ndarray
    contents: tuple[str, ...]
    hidden: dict
    aabb: np.ndarray
    azimuth: float = INTERIOR_AZIMUTH
    elevation: float = INTERIOR_ELEVATION

    @property
    def title(self) -> str:
        return f"inside {self.container} (cutaway)"


def view_direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector ``(3,)`` from the target towards the eye (see :class:`~cgplus.sim.bullet.Camera`)."""
    az, el = np.radians(azimuth), np.radians(elevation)
    return np.array([np.sin(az) * np.cos(el), -np.cos(az) * np.cos(el), np.sin(el)])


def _world_box(T: np.ndarray, box: np.ndarray) -> np.ndarray:
    """World AABB ``(2, 3)`` of the object-frame box ``box`` at pose ``T``."""
    lo, hi = np.asarray(box, float)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    w = tf.apply(T, corners)
    return np.vstack([w.min(axis=0), w.max(axis=0)])


def _occludes(boxes: np.ndarray, box: np.ndarray, back: np.ndarray, tol: float = CUTAWAY_TOL) -> np.ndarray:
    """Which of ``boxes`` ``(n, 2, 3)`` lie wholly on the eye's side of a face of ``box`` ``(2, 3)``, over it.

    A box occludes through the top face when it lies above ``box`` and overlaps
    it in x and y, through the front face when it lies in front of it and
    overlaps it in x and z, and so on for each face turned towards the eye.
    """
    lo, hi = boxes[:, 0], boxes[:, 1]
    out = np.zeros(len(boxes), bool)
    for axis in range(3):
        if abs(back[axis]) < CUTAWAY_AXIS_MIN:
            continue
        beyond = lo[:, axis] >= box[1, axis] - tol if back[axis] > 0 else hi[:, axis] <= box[0, axis] + tol
        others = [a for a in range(3) if a != axis]
        over = np.all((lo[:, others] < box[1, others]) & (hi[:, others] > box[0, others]), axis=1)
        out |= beyond & over
    return out


def _entry_surface(g: ContactGraph, obj: str, container: str) -> str:
    """Name of ``container``'s surface on the path from ``obj`` up to it."""
    cur = obj
    while g.parent[cur] != container:
        cur = g.parent[cur]
    return g.surface[cur]


def interior_view(
    g: ContactGraph, container: str, *, azimuth: float = INTERIOR_AZIMUTH, elevation: float = INTERIOR_ELEVATION
) -> InteriorView:
    """The cutaway close-up of ``container`` in ``g`` seen from ``(azimuth, elevation)``.

    Hidden are the primitives of ``container`` and of the containers around it
    (:meth:`ContactGraph.containers_of`) that lie wholly on the eye's side of
    the contain box, and every other object (not inside ``container``) that
    lies wholly there. Without movable contents the box is that of all the
    container's contain surfaces.
    """
    if container not in g.nodes or not g.nodes[container].contain_surfaces:
        raise ValueError(f"container {container!r} is not an object of g with a contain surface")
    held = g.in_hand()
    contents = tuple(
        sorted(o for o in g.nodes if o not in held and g.nodes[o].movable and container in g.containers_of(o))
    )
    node = g.nodes[container]
    names = {_entry_surface(g, o, container) for o in contents} or {s.name for s in node.contain_surfaces}
    boxes = np.stack([_world_box(g.pose[container], s.box) for s in node.contain_surfaces if s.name in names])
    box = np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
    back = view_direction(azimuth, elevation)

    hidden: dict[str, tuple[int, ...]] = {}
    for c in (container, *g.containers_of(container)):
        prims = g.nodes[c].primitives
        pb = np.stack([aabb(p, M) for p, M in zip(prims, articulation.primitive_frames(g, c))])  # doors as they are
        ks = tuple(int(k) for k in np.flatnonzero(_occludes(pb, box, back)))
        if ks:
            hidden[c] = ks
    keep = {container, *g.containers_of(container), *contents, *held}
    others = [o for o in g.nodes if o not in keep]
    if others:
        ob = np.stack([g.world_aabb(o) for o in others])
        for o, hide in zip(others, _occludes(ob, box, back)):
            if hide:
                hidden[o] = tuple(range(len(g.nodes[o].primitives)))

    framed = [g.world_aabb(o) for o in (container, *contents)]
    frame = np.vstack([np.min([b[0] for b in framed], axis=0), np.max([b[1] for b in framed], axis=0)])
    return InteriorView(container, box, contents, hidden, frame, azimuth, elevation)


def interior_views(g: ContactGraph, **view) -> list[InteriorView]:
    """Cutaway close-ups of the containers that hold movable objects, the one to show first.

    A movable object is shown in its nearest container fixture; containers come
    deepest first (a drawer before the cabinet it stands in), then with the
    most contents, then by id. Empty list when no movable object is inside a
    container. ``view`` is passed on to :func:`interior_view`.
    """
    held = g.in_hand()
    holders: dict[str, int] = {}
    for o, n in g.nodes.items():
        if n.movable and o not in held:
            fixed = [c for c in g.containers_of(o) if not g.nodes[c].movable]
            if fixed:
                holders[fixed[0]] = holders.get(fixed[0], 0) + 1
    order = sorted(holders, key=lambda c: (-g.depth(c), -holders[c], c))
    return [interior_view(g, c, **view) for c in order]


def render_scene(
    g: ContactGraph, width: int = 640, height: int = 480, *, azimuth: float = 15.0, elevation: float = 38.0
) -> np.ndarray:
    """Render ``g`` at its poses.

    Parameters
    ----------
    g : ContactGraph
    width, height : int
        Image size in pixels.
    azimuth, elevation : float
        Viewing direction in degrees: turned from the front (-y) towards +x, and raised above the horizontal.

    Returns
    -------
    (height, width, 3) uint8
        RGB image.
    """
    _check_size(width, height)
    from ..sim.bullet import Camera

    shown = _shown(g)
    if not shown.nodes:
        return np.full((height, width, 3), 255, np.uint8)
    with open_world(shown) as world:
        camera = Camera(world.scene_aabb(), azimuth=azimuth, elevation=elevation, aspect=width / height)
        return world.render(camera, width, height)


def render_interior(
    g: ContactGraph, view: InteriorView | str | None = None, width: int = 640, height: int = 480
) -> np.ndarray:
    """Render the cutaway close-up ``view`` of ``g`` (an :class:`InteriorView`, a container's id, or the first
    of :func:`interior_views`).

    Returns
    -------
    (height, width, 3) uint8
        RGB image.
    """
    _check_size(width, height)
    if view is None:
        views = interior_views(g)
        if not views:
            raise ValueError("view: no container of g holds a movable object")
        view = views[0]
    elif isinstance(view, str):
        view = interior_view(g, view)
    with open_world(_shown(g)) as world:
        return render_view(world, view, width, height)


def open_world(g: ContactGraph):
    """A :class:`~cgplus.sim.bullet.BulletScene` of ``g`` with visual shapes in the palette's colours."""
    from ..sim.bullet import BulletScene

    return BulletScene(g, visual=True, colors=scene_colors(g), ground_color=GROUND)


def interior_camera(view: InteriorView, aspect: float):
    """The :class:`~cgplus.sim.bullet.Camera` of ``view``."""
    from ..sim.bullet import Camera

    return Camera(
        view.aabb, azimuth=view.azimuth, elevation=view.elevation, aspect=aspect, fov=INTERIOR_FOV, margin=1.12
    )


def render_view(world, view: InteriorView, width: int, height: int, camera=None) -> np.ndarray:
    """Render ``view`` in the open :class:`~cgplus.sim.bullet.BulletScene` ``world``, hiding its panels meanwhile."""
    camera = camera or interior_camera(view, width / height)
    hidden = {o: ks for o, ks in view.hidden.items() if o in world.body}
    try:
        for o, ks in hidden.items():
            world.set_visible(o, False, ks)
        # hidden panels still cast shadows in the TinyRenderer, darkening the inside
        return world.render(camera, width, height, shadow=False)
    finally:
        for o, ks in hidden.items():
            world.set_visible(o, True, ks)


def _check_size(width: int, height: int) -> None:
    if width <= 0 or height <= 0:
        raise ValueError(f"width and height must be positive, got {width} x {height}")


def _shown(g: ContactGraph) -> ContactGraph:
    held = g.in_hand()
    return g if not held else _without(g, held)


def _without(g: ContactGraph, drop: set[str]) -> ContactGraph:
    """``g`` without the objects in ``drop`` (what the hand holds is not in the scene)."""
    keep = [o for o in g.nodes if o not in drop]
    return ContactGraph(
        {o: g.nodes[o] for o in keep},
        {o: g.parent[o] for o in keep},
        {o: g.surface[o] for o in keep},
        {o: g.pose[o] for o in keep},
        {o: s for o, s in g.status.items() if o in keep},
        swap=(),
        name=g.name,
        q={o: v for o, v in g.q.items() if o in keep},
    )
