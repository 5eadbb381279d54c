"""Pictures of a scene: PyBullet's software TinyRenderer (no GPU, no display).

Each object is drawn with its own geometry in the colour of its class
(:mod:`.palette`; fixtures grey) on a light floor tile, seen from the front
(-y) side and above, with the camera framing the scene's bounding box.
"""

from __future__ import annotations

import numpy as np

from ..graph import ContactGraph


def render_scene(g: ContactGraph, width: int = 640, height: int = 480, *, azimuth: float = 15.0,
                 elevation: float = 38.0) -> np.ndarray:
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
    if width <= 0 or height <= 0:
        raise ValueError(f"width and height must be positive, got {width} x {height}")
    from ..sim.bullet import BulletScene, Camera

    held = {o for h in g.held() for o in g.subtree(h)}
    shown = g if not held else _without(g, held)
    if not shown.nodes:
        return np.full((height, width, 3), 255, np.uint8)
    with BulletScene(shown, visual=True) as world:
        camera = Camera(world.scene_aabb(), azimuth=azimuth, elevation=elevation, aspect=width / height)
        return world.render(camera, width, height)


def _without(g: ContactGraph, drop: set[str]) -> ContactGraph:
    """``g`` without the objects in ``drop`` (what the hand holds is not in the scene)."""
    keep = [o for o in g.nodes if o not in drop]
    return ContactGraph({o: g.nodes[o] for o in keep}, {o: g.parent[o] for o in keep},
                        {o: g.surface[o] for o in keep}, {o: g.pose[o] for o in keep},
                        {o: s for o, s in g.status.items() if o in keep}, swap=(), name=g.name)
