"""Small builders of scene-document fragments (formats.md, ``cgplus-scene/1``).

The built-in examples are plain JSON-ready dicts. These helpers write the
repetitive parts (poses, primitives, surfaces, containers made of panels) so
that each scenario module states only its dimensions and layout.

Every number goes through :func:`num`, which rounds to a micrometre: the
stored files stay readable (``0.3`` rather than ``0.30000000000000004``) and
the rounding is far below every tolerance of the validity rules.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

import numpy as np

SCENE_FORMAT = "cgplus-scene/1"
GOAL_FORMAT = "cgplus-goal/1"


def num(x: float) -> float:
    """Round ``x`` to 1e-6 m and turn ``-0.0`` into ``0.0``."""
    v = round(float(x), 6)
    return 0.0 if v == 0.0 else v


def nums(xs: Sequence[float]) -> list[float]:
    """:func:`num` applied to every element of ``xs``."""
    return [num(x) for x in xs]


def pose(xyz: Sequence[float], yaw: float = 0.0) -> dict:
    """A pose document: translation ``xyz`` and a rotation of ``yaw`` about +z.

    The identity rotation is written without a ``quat`` (formats.md: a missing
    rotation is the identity), which keeps the stored examples short.
    """
    out: dict = {"xyz": nums(xyz)}
    if yaw:
        out["quat"] = nums([0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)])
    return out


def box(size: Sequence[float], xyz: Sequence[float] | None = None) -> dict:
    """A ``box`` primitive of full extents ``size``, centred at ``xyz`` in the object frame."""
    prim: dict = {"type": "box", "size": nums(size)}
    if xyz is not None and any(xyz):
        prim["pose"] = pose(xyz)
    return prim


def cylinder(radius: float, height: float, xyz: Sequence[float] | None = None) -> dict:
    """A ``cylinder`` primitive (axis along the object's z), centred at ``xyz``."""
    prim: dict = {"type": "cylinder", "radius": num(radius), "height": num(height)}
    if xyz is not None and any(xyz):
        prim["pose"] = pose(xyz)
    return prim


def cone(radius: float, height: float, xyz: Sequence[float] | None = None) -> dict:
    """A ``cone`` primitive (base at -height/2, apex at +height/2), centred at ``xyz``."""
    prim: dict = {"type": "cone", "radius": num(radius), "height": num(height)}
    if xyz is not None and any(xyz):
        prim["pose"] = pose(xyz)
    return prim


def rect_polygon(sx: float, sy: float, cx: float = 0.0, cy: float = 0.0) -> list[list[float]]:
    """Counter-clockwise rectangle of extents ``sx`` x ``sy`` centred at ``(cx, cy)``."""
    hx, hy = sx / 2.0, sy / 2.0
    corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    return [nums((cx + x, cy + y)) for x, y in corners]


def disc_polygon(radius: float, n: int = 32) -> list[list[float]]:
    """Regular ``n``-gon inscribed in the circle of ``radius`` (counter-clockwise).

    Inscribed, so the polygon never claims support outside the real cap.
    """
    t = 2.0 * np.pi * np.arange(n) / n
    return [nums((radius * np.cos(a), radius * np.sin(a))) for a in t]


def support(name: str, z: float, polygon: list[list[float]]) -> dict:
    """A ``support`` surface at height ``z`` of the object frame."""
    return {"name": name, "type": "support", "z": num(z), "polygon": polygon}


def box_top(size: Sequence[float], name: str = "top") -> dict:
    """The support surface of the +z face of a box centred on its object frame."""
    return support(name, size[2] / 2.0, rect_polygon(size[0], size[1]))


def cylinder_top(radius: float, height: float, name: str = "top") -> dict:
    """The support surface of the +z cap of a cylinder centred on its object frame."""
    return support(name, height / 2.0, disc_polygon(radius))


def contain(name: str, lo: Sequence[float], hi: Sequence[float]) -> dict:
    """A ``contain`` surface: the free interior box ``[lo, hi]`` of the object frame."""
    return {"name": name, "type": "contain", "box": {"min": nums(lo), "max": nums(hi)}}


def scene_object(
    obj_id: str,
    cls: str,
    *,
    parent: str,
    surface: str,
    xyz: Sequence[float],
    geometry: list[dict],
    surfaces: list[dict] | str,
    yaw: float = 0.0,
    movable: bool = True,
    status: str | None = None,
    joint: dict | None = None,
) -> dict:
    """One entry of a scene's ``objects`` list, with explicit parent and surface (and a ``joint``, motion.md)."""
    obj: dict = {"id": obj_id, "class": cls}
    if not movable:
        obj["movable"] = False
    obj["parent"] = parent
    obj["surface"] = surface
    if status is not None:
        obj["status"] = status
    obj["pose"] = pose(xyz, yaw)
    obj["geometry"] = geometry
    obj["surfaces"] = surfaces
    if joint is not None:
        obj["joint"] = joint
    return obj


def table_object(size: Sequence[float], obj_id: str = "table", xy: Sequence[float] = (0.0, 0.0)) -> dict:
    """A fixture table standing on the ground at ``xy``: a box of ``size`` whose top is its ``top`` surface."""
    return scene_object(
        obj_id,
        "table",
        parent="scene",
        surface="ground",
        xyz=(float(xy[0]), float(xy[1]), float(size[2]) / 2.0),
        geometry=[box(size)],
        surfaces=[box_top(size)],
        movable=False,
    )


def panel_container(
    size: Sequence[float],
    *,
    wall: float,
    back: float,
    bottom: float,
    front: float | None = None,
    top: float | None = None,
    interior_height: float | None = None,
) -> tuple[list[dict], np.ndarray, np.ndarray]:
    """Geometry of a container built from box panels, and its free interior.

    The object frame is at the centre of the outer box ``size = (sx, sy, sz)``;
    the front is the -y face. Panels: a floor of thickness ``bottom``, side
    walls (the +-x faces) of thickness ``wall``, a back wall (+y) of thickness
    ``back``, optionally a front wall (-y, a drawer's front panel; absent for a
    cabinet, whose door is symbolic: only its ``status``) and a roof of
    thickness ``top`` (absent for an open-top drawer or bin). When
    ``interior_height`` is given and lower than the space under the roof, a
    shelf panel (as thick as the floor) closes the interior just above it.

    Parameters
    ----------
    size : (3,) float
        Outer extents.
    wall, back, bottom : float
        Panel thicknesses.
    front, top : float, optional
        Thickness of the front wall and of the roof; ``None`` leaves them out.
    interior_height : float, optional
        Height of the free interior above the floor.

    Returns
    -------
    geometry : list of dict
        Box primitives of the panels (they touch each other, which is fine
        within one object).
    lo, hi : (3,) float
        Corners of the free interior in the object frame: the ``contain``
        box. ``lo[2]`` is the top of the floor panel, where children rest.
    """
    sx, sy, sz = (float(v) for v in size)
    fr = front or 0.0
    tp = top or 0.0
    z0, z1 = -sz / 2.0 + bottom, sz / 2.0 - tp  # between floor and roof
    lo = np.array([-sx / 2.0 + wall, -sy / 2.0 + fr, z0])
    hi = np.array([sx / 2.0 - wall, sy / 2.0 - back, z1])
    if interior_height is not None and z0 + interior_height < z1 - 1e-9:
        hi[2] = z0 + interior_height
    if np.any(hi <= lo):
        raise ValueError(f"size: panels leave no interior in a container of size {list(size)}")

    zc, zh = (z0 + z1) / 2.0, z1 - z0
    geom = [box((sx, sy, bottom), (0.0, 0.0, -sz / 2.0 + bottom / 2.0))]
    if top:
        geom.append(box((sx, sy, top), (0.0, 0.0, sz / 2.0 - top / 2.0)))
    for side in (-1.0, 1.0):
        geom.append(box((wall, sy, zh), (side * (sx / 2.0 - wall / 2.0), 0.0, zc)))
    inner_x = sx - 2.0 * wall
    geom.append(box((inner_x, back, zh), (0.0, sy / 2.0 - back / 2.0, zc)))
    if front:
        geom.append(box((inner_x, front, zh), (0.0, -sy / 2.0 + front / 2.0, zc)))
    if hi[2] < z1 - 1e-9:
        shelf_t = min(bottom, z1 - hi[2])
        depth = sy - fr - back
        geom.append(box((inner_x, depth, shelf_t), (0.0, (fr - back) / 2.0, hi[2] + shelf_t / 2.0)))
    return geom, lo, hi


def to_json(doc: object, indent: int = 2, width: int = 88, _level: int = 0) -> str:
    """Serialise ``doc`` as indented JSON, with every short value on one line.

    The stored examples are meant to be read by people: a pose, a primitive or
    a goal relation on one line reads better than one number per line. A list
    or object is written on one line when that line fits in ``width``.
    """
    pad, inner = " " * (indent * _level), " " * (indent * (_level + 1))
    flat = json.dumps(doc, separators=(", ", ": "))
    if not isinstance(doc, (dict, list)) or not doc or len(pad) + len(flat) <= width:
        return flat
    if isinstance(doc, dict):
        items = [f"{inner}{json.dumps(k)}: {to_json(v, indent, width, _level + 1)}" for k, v in doc.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if all(not isinstance(v, (dict, list)) for v in doc) or all(
        isinstance(v, list) and all(not isinstance(w, (dict, list)) for w in v) for v in doc
    ):
        # A long list of numbers or of points (a polygon): keep it on one line.
        return flat
    items = [inner + to_json(v, indent, width, _level + 1) for v in doc]
    return "[\n" + ",\n".join(items) + "\n" + pad + "]"


def hinged_door(size: Sequence[float], thickness: float, hinge: str = "+x") -> tuple[dict, dict]:
    """A door panel over the open front (-y face) of a container of outer ``size``, and its ``joint``.

    The panel lies just outside the front face, so the interior is unchanged;
    it is hinged on a vertical axis at its ``+x`` or ``-x`` edge, on the outer
    face, and opens outwards by a quarter turn (motion.md, ``revolute``). The
    handle is near the free edge, at mid height.

    Returns
    -------
    primitive : dict
        The panel (a box) in the container's object frame.
    joint : dict
        Its ``joint`` record, without ``part`` (the caller knows the panel's index).
    """
    sx, sy, _ = (float(v) for v in size)
    t = float(thickness)
    side = 1.0 if hinge == "+x" else -1.0
    y_out = -sy / 2.0 - t
    panel = box((sx, t, size[2]), (0.0, -sy / 2.0 - t / 2.0, 0.0))
    joint = {
        "type": "revolute",
        "axis": [0.0, 0.0, 1.0],
        "origin": nums((side * sx / 2.0, y_out, 0.0)),
        "opened": num(side * math.pi / 2.0),
        "handle": {"xyz": nums((-side * (sx / 2.0 - 0.04), y_out - 0.01, 0.0))},
    }
    return panel, joint


def sliding_drawer(travel: float, handle: Sequence[float]) -> dict:
    """The ``joint`` of a drawer (``part: "all"``) that slides ``travel`` out of its carcass's -y front."""
    return {
        "type": "prismatic",
        "part": "all",
        "axis": [0.0, -1.0, 0.0],
        "opened": num(travel),
        "handle": {"xyz": nums(handle)},
    }
