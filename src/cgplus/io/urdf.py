"""URDF import: a robot's or a scene's URDF as a ``cgplus-scene/1`` document (``cgplus import-urdf``).

The URDF is read with ``yourdfpy`` (optional extra ``motion``) and mapped as follows.

- **Links become objects**, with the link's name as id (characters outside
  ``[A-Za-z0-9_.-]`` become ``_``) and its *collision* geometry: URDF boxes,
  cylinders (``length`` is the height, axis z as in formats.md) and spheres
  as primitives, meshes as ``mesh`` primitives whose ``path`` is the mesh
  file (``package://`` and relative names resolved) written relative to the
  output scene, ``scale`` kept. Each element's ``origin`` is the primitive's
  pose in the link frame, which is the object frame. A link without
  collision geometry (``world``, dummies) is not an object; its children
  are still placed. The inertial ``mass`` and ``origin`` give ``mass`` and
  ``com`` when the mass is positive. Support surfaces are ``auto``.
- **Poses**: the root link at the world origin, every other link at its
  world pose in the *closed* configuration (each joint at 0, or at the limit
  nearest 0). A URDF of one free body (one object, no joints but fixed ones,
  positive mass: a mug, a block, the ``random_urdfs`` objects) is turned onto
  its resting face nearest to the URDF's orientation and put on the ground.
- **Fixtures and movable objects**: the root of a URDF with joints, or of
  zero mass (PyBullet's "static"), is a fixture, and so is every link fixed
  to a fixture (fixed joints become fixtures). The child of a ``floating``
  or ``planar`` joint is a movable object. A link fixed to a movable object
  or to a moving part is merged into it (a fixture may not rest on a
  movable object, and what is bolted to a door moves with it).
- **Articulated containers** (motion.md, ``joint``): a ``revolute`` joint
  with finite limits whose child subtree is rigid is a *door*: its
  primitives are merged into the parent's object as the joint's ``part``,
  and the parent gets ``status: "closed"`` and a ``contain`` surface
  ``inside``, the largest free box behind the closed door (grown from just
  behind its centre until it meets the carcass's panels). A ``prismatic``
  one is a *drawer*: the child stays its own object, with ``part: "all"``,
  a ``contain`` surface ``inside`` (its interior, grown from its centre) and
  ``status: "closed"``; it rests on a support surface ``<drawer>_bay`` that
  the carcass gets at the drawer's bottom. The bay is a support surface,
  not a contain one, so that a drawer outside the door's compartment is not
  "inside" the carcass (R3 would ask for the door to be opened to reach
  it). ``opened`` is the far limit minus the closed value; ``handle`` is a
  point 1 cm in front of the door's outer face near its free edge, or of
  the drawer's front. A carcass with a door or a drawer lists its
  surfaces explicitly (the upward faces of its own panels as ``auto``
  would name them, the bays, ``inside``), since ``auto`` never yields a
  ``contain`` surface. Every other joint (an arm's, a wheel's, a second
  door on the same carcass, an interior that cannot be found) is frozen at
  its closed value, its links fixtures, and said so in the notes.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from ..errors import InputError
from ..geometry import primitives as prim
from ..geometry import transforms as tf
from ..graph.surfaces import auto_surfaces
from .models import SCENE_FORMAT

_ID = re.compile(r"[^A-Za-z0-9_.-]")
_MIN_INTERIOR = 0.02
"""A contain box narrower than this (m) in any direction is not an interior."""
_HANDLE_OUT = 0.01
_EPS = 1e-4


@dataclass
class UrdfImport:
    """What :func:`import_urdf` returns: the scene document and notes on what was frozen or skipped."""

    doc: dict
    notes: list[str] = field(default_factory=list)


@dataclass
class _Body:
    """One object being built: its links, its pose, its primitives (documents) and their AABBs."""

    id: str
    link: str
    pose: np.ndarray
    movable: bool
    geometry: list[dict] = field(default_factory=list)
    boxes: list[np.ndarray] = field(default_factory=list)  # (2, 3) per primitive, object frame
    mass: float = 0.0
    com: np.ndarray | None = None
    joint: dict | None = None
    surfaces: Any = "auto"
    parent: tuple[str, str] | None = None
    part: list[int] = field(default_factory=list)  # indices of the door's primitives
    links: list[str] = field(default_factory=list)  # the links merged into it
    interior: np.ndarray | None = None  # (2, 3) contain box behind a door, object frame
    bays: list[dict] = field(default_factory=list)  # support surfaces its drawers rest on


# -- reading --------------------------------------------------------------------------


def _load(path: str):
    yourdfpy = _require()
    p = Path(path)
    if not p.is_file():
        raise InputError("no such URDF file" if not p.exists() else "not a file", path="/robot", file=path)
    try:
        root = ElementTree.parse(p).getroot().tag
    except (ElementTree.ParseError, OSError) as exc:
        raise InputError(f"not a readable URDF: {exc}", path="/robot", file=path) from None
    if root != "robot":
        raise InputError(f"not a URDF: the root element is <{root}>, not <robot>", path="/robot", file=path)
    try:
        # yourdfpy logs its parser's complaints (an XML version "0.0" in pybullet_data's files) and recovers
        with warnings.catch_warnings(), _quiet("yourdfpy"), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            u = yourdfpy.URDF.load(str(p), build_scene_graph=False, load_meshes=False, load_collision_meshes=False)
    except Exception as exc:  # lxml and yourdfpy raise many kinds on a bad file
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"not a readable URDF: {reason}", path="/robot", file=path) from None
    if u is None or u.robot is None or not u.robot.links:
        raise InputError("not a readable URDF: no <link>", path="/robot", file=path)
    return u


@contextlib.contextmanager
def _quiet(logger: str):
    """Silence a library's logger (and its modules') for the duration."""
    logs = [logging.getLogger(n) for n in (logger, f"{logger}.urdf")]
    old = [log.disabled for log in logs]
    for log in logs:
        log.disabled = True
    try:
        yield
    finally:
        for log, was in zip(logs, old):
            log.disabled = was


def _require():
    from .._optional import require

    return require("yourdfpy", extra="motion")


def _origin(T) -> np.ndarray:
    return np.eye(4) if T is None else np.asarray(T, float)


def _motion(joint, q: float) -> np.ndarray:
    """The displacement of a joint's child frame at value ``q`` (in the joint frame)."""
    if joint.type not in ("revolute", "continuous", "prismatic"):
        return np.eye(4)
    axis = _unit(joint.axis)
    if joint.type in ("revolute", "continuous"):
        from scipy.spatial.transform import Rotation

        return tf.make(Rotation.from_rotvec(q * axis).as_matrix())
    if joint.type == "prismatic":
        return tf.translation(q * axis)
    return np.eye(4)


def _limits(joint) -> tuple[float, float] | None:
    lim = joint.limit
    if lim is None or lim.lower is None or lim.upper is None:
        return None
    lo, hi = float(lim.lower), float(lim.upper)
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo <= 1e-9:
        return None
    return lo, hi


def _closed(joint) -> float:
    """The closed value of a joint: 0, or the limit nearest 0 when 0 is outside the limits."""
    lim = _limits(joint)
    return 0.0 if lim is None else float(np.clip(0.0, *lim))


def _xpath(link: str, k: int | None = None) -> str:
    base = f"/robot/link[@name='{link}']"
    return base if k is None else f"{base}/collision[{k}]"


def _geometry(
    link, urdf_dir: Path, out_dir: Path | None, file: str
) -> list[tuple[dict, prim.Primitive | None, np.ndarray]]:
    """A link's collisions: ``(document, primitive or None for a mesh, pose in the link frame)`` each."""
    from .scene import pose_doc

    out = []
    for k, c in enumerate(link.collisions):
        where = _xpath(link.name, k)
        g = c.geometry
        T = _origin(c.origin)
        d: dict[str, Any]
        p = None
        if g.box is not None:
            size = [float(v) for v in g.box.size]
            _positive(size, where + "/geometry/box/@size", file)
            d = {"type": "box", "size": size}
            p = prim.box(size, T)
        elif g.cylinder is not None:
            r, h = float(g.cylinder.radius), float(g.cylinder.length)
            _positive([r, h], where + "/geometry/cylinder", file)
            d = {"type": "cylinder", "radius": r, "height": h}
            p = prim.cylinder(r, h, T)
        elif g.sphere is not None:
            r = float(g.sphere.radius)
            _positive([r], where + "/geometry/sphere/@radius", file)
            d = {"type": "sphere", "radius": r}
            p = prim.sphere(r, T)
        elif g.mesh is not None:
            d = {"type": "mesh", "path": _mesh_path(g.mesh.filename, urdf_dir, out_dir, where, file)}
            if g.mesh.scale is not None:
                s = np.broadcast_to(np.asarray(g.mesh.scale, float), (3,))
                _positive(list(s), where + "/geometry/mesh/@scale", file)
                if not np.allclose(s, 1.0):
                    d["scale"] = float(s[0]) if np.allclose(s, s[0]) else [float(v) for v in s]
        else:
            raise InputError("collision geometry of an unsupported kind", path=where + "/geometry", file=file)
        if not np.allclose(T, np.eye(4)):
            d["pose"] = pose_doc(T)
        out.append((d, p, T))
    return out


def _positive(values, where: str, file: str) -> None:
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise InputError(f"must be finite and greater than zero, got {list(values)}", path=where, file=file)


def _resolve(name: str, urdf_dir: Path) -> Path | None:
    """A mesh file name as URDFs write it: relative, ``file://`` or ``package://PKG/...``.

    ``package://`` is looked up as PyBullet does, from the URDF's folder and
    its parents, with and without the package's own name.
    """
    yourdfpy = _require()
    with _quiet("yourdfpy"):
        first = Path(yourdfpy.filename_handler_magic(name, dir=str(urdf_dir)))
    if first.is_absolute() and first.is_file():
        return first
    rest = re.sub(r"^(package|file)://", "", name)
    tails = [Path(rest)]
    if name.startswith("package://") and "/" in rest:
        tails.append(Path(rest.split("/", 1)[1]))
    for d in [urdf_dir, *list(urdf_dir.parents)[:3]]:
        for t in tails:
            if (d / t).is_file():
                return (d / t).resolve()
    return None


def _mesh_path(name: str, urdf_dir: Path, out_dir: Path | None, where: str, file: str) -> str:
    resolved = _resolve(name, urdf_dir)
    if resolved is None:
        raise InputError(f"mesh file not found: {name}", path=where + "/geometry/mesh/@filename", file=file)
    resolved = resolved.resolve()
    if out_dir is None or not resolved.is_relative_to(out_dir):
        return resolved.as_posix()  # beside the scene: relative; elsewhere (pybullet_data): absolute
    return resolved.relative_to(out_dir).as_posix()


# -- interiors ----------------------------------------------------------------------


def _grow(seed: np.ndarray, obstacles: np.ndarray, bound: np.ndarray, walls: int) -> np.ndarray | None:
    """The box grown from ``seed`` (2, 3) face by face until it meets ``obstacles`` (n, 2, 3), within ``bound``.

    ``None`` when the seed already overlaps an obstacle, the box is thinner
    than :data:`_MIN_INTERIOR` in some direction, or fewer than ``walls`` of
    its six faces stopped at an obstacle (an interior is enclosed: six walls
    behind a closed door, five in an open-top drawer; an arm's last link is
    not a door).
    """
    box = seed.copy()

    def overlapping(b, skip_axis=None):
        m = np.ones(len(obstacles), bool)
        for ax in range(3):
            if ax == skip_axis:
                continue
            m &= (obstacles[:, 0, ax] < b[1, ax] - _EPS) & (obstacles[:, 1, ax] > b[0, ax] + _EPS)
        return m

    if len(obstacles) and overlapping(box).any():
        return None
    blocked = np.zeros((2, 3), bool)
    for _ in range(2):
        for ax in (2, 0, 1):
            m = overlapping(box, skip_axis=ax)
            above = m & (obstacles[:, 0, ax] >= box[1, ax] - _EPS)
            below = m & (obstacles[:, 1, ax] <= box[0, ax] + _EPS)
            blocked[1, ax], blocked[0, ax] = above.any(), below.any()
            box[1, ax] = min([bound[1, ax], *obstacles[above, 0, ax]])
            box[0, ax] = max([bound[0, ax], *obstacles[below, 1, ax]])
    if np.any(box[1] - box[0] < _MIN_INTERIOR) or int(blocked.sum()) < walls:
        return None
    return box


def _door_interior(door: np.ndarray, obstacles: np.ndarray, bound: np.ndarray) -> tuple[np.ndarray, int, int] | None:
    """The free box behind a closed door (its AABB ``door``), the door's normal axis and the inward sign."""
    size = door[1] - door[0]
    n = int(np.argmin(size))
    centre = (bound[0] + bound[1]) / 2.0
    inward = 1 if centre[n] > (door[0, n] + door[1, n]) / 2.0 else -1
    seed = door.copy()
    for ax in range(3):
        if ax != n:
            seed[0, ax] += 0.25 * size[ax]
            seed[1, ax] -= 0.25 * size[ax]
    face = door[1, n] if inward > 0 else door[0, n]
    seed[0, n], seed[1, n] = sorted((face + inward * 1e-3, face + inward * 2e-3))
    box = _grow(seed, obstacles, bound, walls=6)
    return None if box is None else (box, n, inward)


# -- building -----------------------------------------------------------------------


def _box_of(p: prim.Primitive | None, T: np.ndarray, d: dict, base: Path | None, cache: dict) -> np.ndarray:
    """AABB ``(2, 3)`` of a primitive whose frame is ``T`` (a mesh is read here, for its box only)."""
    from ..geometry.collision import aabb

    if p is not None:
        return aabb(p, T)
    import trimesh

    path = Path(d["path"]) if base is None else (base / d["path"])
    if path not in cache:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cache[path] = np.asarray(trimesh.load(str(path), force="mesh").vertices, float)
        except Exception as exc:  # trimesh raises many kinds for a corrupt file
            raise InputError(f"cannot read mesh file {path}: {' '.join(str(exc).split())}", path="/robot") from None
    v = cache[path]
    if len(v) == 0:
        raise InputError(f"mesh file {path} holds no valid vertices (empty, or not numbers)", path="/robot")
    s = d.get("scale", 1.0)
    v = v * (np.full(3, s) if isinstance(s, float) else np.asarray(s))
    v = tf.apply(T, v)
    return np.vstack([v.min(axis=0), v.max(axis=0)])


def import_urdf(
    path: str | os.PathLike, *, out_dir: str | os.PathLike | None = None, movable: bool | None = None
) -> UrdfImport:
    """Read a URDF into a ``cgplus-scene/1`` document (the mapping is in the module docstring).

    Parameters
    ----------
    path : str or path-like
        The URDF file.
    out_dir : str or path-like, optional
        Directory the scene will be written to: mesh paths are relative to
        it. Without it they are absolute.
    movable : bool, optional
        Force the root link to be movable (True) or a fixture (False); by
        default a root is movable only as a free body of positive mass.

    Returns
    -------
    UrdfImport
        ``doc``, and ``notes``: one line per frozen joint or skipped link.

    Raises
    ------
    InputError
        An unreadable URDF, a missing mesh file, a size that is not positive,
        no collision geometry at all; the path is an XPath into the URDF.
    """
    from .scene import pose_doc

    file = os.fspath(path)
    u = _load(file)
    urdf_dir = Path(file).resolve().parent
    base = None if out_dir is None else Path(out_dir).resolve()
    robot = u.robot
    links = {lk.name: lk for lk in robot.links}
    child_joints: dict[str, list] = {}
    parent_joint: dict[str, Any] = {}
    for j in robot.joints:
        if j.parent not in links or j.child not in links:
            raise InputError(
                f"joint {j.name!r} names an unknown link", path=f"/robot/joint[@name='{j.name}']", file=file
            )
        if j.type in ("revolute", "continuous", "prismatic") and j.axis is not None:
            a = np.asarray(j.axis, float)
            if not (np.all(np.isfinite(a)) and np.linalg.norm(a) > 1e-9):
                raise InputError(
                    "the axis must be a non-zero vector", path=f"/robot/joint[@name='{j.name}']/axis", file=file
                )
        if j.child in parent_joint:
            raise InputError(
                f"link {j.child!r} is the child of two joints ({parent_joint[j.child].name!r} too)",
                path=f"/robot/joint[@name='{j.name}']/child",
                file=file,
            )
        child_joints.setdefault(j.parent, []).append(j)
        parent_joint[j.child] = j
    roots = [n for n in links if n not in parent_joint]
    if len(roots) != 1:
        raise InputError(f"the links must form one tree, found roots {roots}", path="/robot", file=file)
    root = roots[0]
    notes: list[str] = []

    # world poses in the closed configuration, top-down
    world: dict[str, np.ndarray] = {root: np.eye(4)}
    order = [root]
    for name in order:
        for j in child_joints.get(name, []):
            world[j.child] = world[name] @ _origin(j.origin) @ _motion(j, _closed(j))
            order.append(j.child)
    if len(order) != len(links):
        lost = sorted(set(links) - set(order))
        raise InputError(f"links not connected to the root {root!r}: {lost}", path="/robot", file=file)

    geoms = {n: _geometry(links[n], urdf_dir, base, file) for n in order}
    if not any(geoms.values()):
        raise InputError("no link has collision geometry", path="/robot", file=file)
    mesh_vertices: dict = {}

    def box_of(link: str, p, T: np.ndarray, d: dict) -> np.ndarray:
        try:
            return _box_of(p, T, d, base, mesh_vertices)
        except InputError as exc:
            raise InputError(exc.message, path=_xpath(link), file=file) from None

    link_box: dict[str, np.ndarray | None] = {}
    for n in order:
        boxes = [box_of(n, p, world[n] @ T0, d) for d, p, T0 in geoms[n]]
        link_box[n] = (
            np.vstack([np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)]) if boxes else None
        )

    def overlaps(a: str, b: str) -> bool:
        """Whether two links' world boxes overlap by more than R6's 1 mm in every direction."""
        A, B = link_box[a], link_box[b]
        return A is not None and B is not None and bool(np.all(np.minimum(A[1], B[1]) - np.maximum(A[0], B[0]) > 1e-3))

    def rigid_subtree(name: str) -> list[str] | None:
        """``name`` and its descendants when only fixed joints lie below it, else ``None``."""
        out, stack = [], [name]
        while stack:
            n = stack.pop()
            out.append(n)
            for j in child_joints.get(n, []):
                if j.type != "fixed":
                    return None
                stack.append(j.child)
        return out

    free_body = all(j.type == "fixed" for j in robot.joints)
    root_mass = sum(float(links[n].inertial.mass or 0.0) for n in order if links[n].inertial is not None)
    root_movable = (free_body and root_mass > 0) if movable is None else movable

    bodies: dict[str, _Body] = {}  # by link that owns the object
    used_ids: set[str] = set()

    def new_body(link: str, mov: bool) -> _Body:
        oid = _ID.sub("_", link) or "link"
        if oid == "scene":
            oid = "scene_link"
        k, stem = 1, oid
        while oid in used_ids:
            k += 1
            oid = f"{stem}_{k}"
        used_ids.add(oid)
        b = _Body(oid, link, world[link], mov)
        bodies[link] = b
        return b

    def add_link(b: _Body, link: str, part: bool = False) -> None:
        """Put ``link``'s primitives into body ``b`` (object frame = b's link frame)."""
        b.links.append(link)
        rel = tf.inverse(b.pose) @ world[link]
        for d, p, T0 in geoms[link]:
            T = rel @ T0
            d = dict(d)
            d.pop("pose", None)
            if not np.allclose(T, np.eye(4)):
                d["pose"] = pose_doc(T)
            if part:
                b.part.append(len(b.geometry))
            b.geometry.append(d)
            b.boxes.append(box_of(link, p, T, d))
        inert = links[link].inertial
        if inert is not None and inert.mass is not None and float(inert.mass) > 0 and not part:
            m = float(inert.mass)
            c = tf.apply(rel @ _origin(inert.origin), np.zeros((1, 3)))[0]
            total = b.mass + m
            b.com = c if b.com is None else (b.com * b.mass + c * m) / total
            b.mass = total

    # -- objects, top-down ------------------------------------------------------------
    def place(link: str, into: _Body | None, mov_default: bool) -> None:
        """Create or merge ``link`` (reached by a fixed joint into ``into``, or as the root of a body)."""
        if into is not None:
            add_link(into, link)
            body = into
        elif geoms[link]:
            body = new_body(link, mov_default)
            add_link(body, link)
        else:
            body = None
        for j in child_joints.get(link, []):
            child = j.child
            if j.type in ("floating", "planar"):
                place(child, None, True)
                continue
            if j.type in ("revolute", "prismatic") and body is not None and not body.movable:
                if _articulate(j, body, child):
                    continue
            elif j.type != "fixed":
                notes.append(f"joint {j.name} ({j.type}) frozen at {_closed(j):g}")
            # bolted to a movable object, overlapping it, on a frozen joint (an arm) or a bare frame: one object
            merge = body is not None and (
                body.movable or j.type != "fixed" or not geoms[child] or any(overlaps(child, n) for n in body.links)
            )
            place(child, body if merge else None, False)

    def _articulate(j, carcass: _Body, child: str) -> bool:
        """Make joint ``j`` a door of ``carcass`` or a drawer on it; False (with a note) if it is not one."""
        lim = _limits(j)
        sub = rigid_subtree(child)
        why = None
        if lim is None:
            why = "no finite limits"
        elif sub is None:
            why = "more joints below it"
        elif not any(geoms[n] for n in sub):
            why = "its links have no collision geometry"
        elif j.type == "revolute" and carcass.joint is not None:
            why = f"{carcass.id} already has a joint"
        if why is None:
            q0 = _closed(j)
            far = lim[1] if abs(lim[1] - q0) >= abs(lim[0] - q0) else lim[0]
            opened = far - q0
            if j.type == "revolute":
                opened = float(np.clip(opened, -math.pi, math.pi))
            ok = (_door if j.type == "revolute" else _drawer)(j, carcass, child, sub, opened)
            if ok:
                return True
            why = "no free interior found behind it" if j.type == "revolute" else "no interior found in it"
        notes.append(f"joint {j.name} ({j.type}) frozen at {_closed(j):g}: {why}")
        return False

    def _joint_frame(j, carcass: _Body) -> np.ndarray:
        """The joint frame (at the closed value) in the carcass's object frame."""
        return tf.inverse(carcass.pose) @ world[j.parent] @ _origin(j.origin)

    def _door(j, carcass: _Body, child: str, sub: list[str], opened: float) -> bool:
        n0 = len(carcass.geometry)
        before = (list(carcass.geometry), list(carcass.boxes), list(carcass.part), list(carcass.links))
        for n in sub:
            add_link(carcass, n, part=True)
        boxes = np.stack(carcass.boxes)
        door = np.vstack([boxes[n0:, 0].min(axis=0), boxes[n0:, 1].max(axis=0)])
        bound = np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
        found = _door_interior(door, boxes, bound)
        if found is None:
            carcass.geometry, carcass.boxes, carcass.part, carcass.links = before
            return False
        interior, n, inward = found
        J = _joint_frame(j, carcass)
        axis = J[:3, :3] @ _unit(j.axis)
        hinge = J[:3, 3]
        # handle: 1 cm out of the door's outer face, 80 % of the way from the hinge to the free edge, mid-height
        centre = (door[0] + door[1]) / 2.0
        h = centre.copy()
        h[n] = (door[0, n] if inward > 0 else door[1, n]) - inward * _HANDLE_OUT
        across = [ax for ax in range(3) if ax != n and abs(axis[ax]) < 0.5]
        if across:
            w = across[0]
            far_edge = door[1, w] if abs(door[1, w] - hinge[w]) > abs(door[0, w] - hinge[w]) else door[0, w]
            h[w] = hinge[w] + 0.8 * (far_edge - hinge[w])
        carcass.joint = {
            "type": "revolute",
            "part": list(carcass.part),
            "axis": _vec(axis),
            "origin": _vec(hinge),
            "opened": _num(opened),
            "handle": {"xyz": _vec(h)},
        }
        carcass.interior = interior
        return True

    def _drawer(j, carcass: _Body, child: str, sub: list[str], opened: float) -> bool:
        d = new_body(child, False)
        for n in sub:
            add_link(d, n)
        boxes = np.stack(d.boxes)
        bound = np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
        c = (bound[0] + bound[1]) / 2.0
        interior = _grow(np.vstack([c - 1e-3, c + 1e-3]), boxes, bound, walls=5)
        if interior is None:
            del bodies[child]
            used_ids.discard(d.id)
            return False
        axis = _unit(j.axis)  # the drawer's frame is the joint frame (rotation), so the axis is as written
        out_dir_ = np.sign(opened) * axis
        ax = int(np.argmax(np.abs(out_dir_)))
        h = c.copy()
        h[ax] = (bound[1, ax] if out_dir_[ax] > 0 else bound[0, ax]) + np.sign(out_dir_[ax]) * _HANDLE_OUT
        d.joint = {
            "type": "prismatic",
            "part": "all",
            "axis": _vec(axis),
            "opened": _num(opened),
            "handle": {"xyz": _vec(h)},
        }
        d.surfaces = [
            {"name": "inside", "type": "contain", "box": {"min": _vec(interior[0]), "max": _vec(interior[1])}}
        ]
        # the bay on the carcass: a support surface at the drawer's bottom, under its footprint
        rel = tf.inverse(carcass.pose) @ d.pose
        corners = np.array([[x, y, bound[0, 2]] for x in bound[:, 0] for y in bound[:, 1]])
        cc = tf.apply(rel, corners)
        z = float(cc[:, 2].min())
        xs, ys = cc[:, 0], cc[:, 1]
        bay = f"{d.id}_bay"
        x0, x1, y0, y1 = _num(xs.min()), _num(xs.max()), _num(ys.min()), _num(ys.max())
        carcass.bays.append(
            {"name": bay, "type": "support", "z": _num(z), "polygon": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]}
        )
        d.parent = (carcass.id, bay)
        return True

    place(root, None, root_movable)

    # -- surfaces of carcasses ------------------------------------------------------------
    for b in bodies.values():
        interior, bays = b.interior, b.bays
        if interior is None and not bays:
            continue
        b.surfaces = _panel_surfaces(b, interior) + bays
        if interior is not None:
            b.surfaces.append(
                {"name": "inside", "type": "contain", "box": {"min": _vec(interior[0]), "max": _vec(interior[1])}}
            )

    objects = []
    for b in bodies.values():
        if not b.geometry:
            continue
        o: dict[str, Any] = {"id": b.id, "class": b.link, "movable": bool(b.movable)}
        if b.parent is not None:
            o["parent"], o["surface"] = b.parent
        o["pose"] = pose_doc(b.pose)
        o["geometry"] = b.geometry
        if b.mass > 0:
            o["mass"] = _num(b.mass)
            o["com"] = _vec(b.com)
        o["surfaces"] = b.surfaces
        if b.joint is not None:
            o["status"] = "closed"
            o["joint"] = b.joint
        objects.append(o)
    doc = {"format": SCENE_FORMAT, "name": _ID.sub("_", robot.name or Path(file).stem), "objects": objects}
    return UrdfImport(doc, notes)


def _pose_of(d: dict) -> np.ndarray:
    if "pose" not in d:
        return np.eye(4)
    return tf.from_quat(d["pose"]["xyz"], d["pose"]["quat"])


def _unit(v) -> np.ndarray:
    """A joint's unit axis (URDF's default is x); a zero one is caught on reading."""
    a = np.asarray(v if v is not None else [1.0, 0.0, 0.0], float)
    return a / np.linalg.norm(a)


def _num(x) -> float:
    return round(float(x), 9) + 0.0


def _vec(v) -> list[float]:
    return [_num(x) for x in v]


def _panel_surfaces(b: _Body, interior: np.ndarray | None) -> list[dict]:
    """The upward faces (object +z) of a carcass's own box and cylinder primitives, named as ``auto`` names them.

    Faces of the door (the joint's part) and faces inside the interior are left
    out; the interior's floor is its ``contain`` surface.
    """
    out = []
    for k, d in enumerate(b.geometry):
        if k in b.part or d["type"] not in ("box", "cylinder"):
            continue
        T = _pose_of(d)
        p = prim.box(d["size"], T) if d["type"] == "box" else prim.cylinder(d["radius"], d["height"], T)
        for s in auto_surfaces((p,)):
            F = s.frame
            if F[2, 2] < 1.0 - 1e-9:
                continue
            poly = np.asarray(s.region.polygon.exterior.coords)[:-1]
            pts = tf.apply(F, np.column_stack([poly, np.zeros(len(poly))]))
            if interior is not None:
                c = pts.mean(axis=0)
                if np.all(c > interior[0] - 1e-6) and np.all(c < interior[1] + 1e-6):
                    continue
            name = f"{k}:{s.name.split(':', 1)[1]}"
            out.append(
                {
                    "name": name,
                    "type": "support",
                    "z": _num(F[2, 3]),
                    "polygon": [[_num(x), _num(y)] for x, y in pts[:, :2]],
                }
            )
    return out


def lower_free_bodies(doc: dict, base_dir=None) -> list[str]:
    """Turn each movable object of ``doc`` onto its nearest resting face and put it on the ground (in place).

    For a URDF of one free body, whose frame is wherever its author put it
    (often its centre). Returns one note per object moved.
    """
    from ..graph.resting import level_pose
    from .scene import load_scene, pose_doc

    g = load_scene(doc, base_dir=base_dir)
    notes = []
    for o in doc["objects"]:
        if not o.get("movable", True):
            continue
        node = g.nodes[o["id"]]
        lev = level_pose(node.resting_faces, node.com, g.pose[o["id"]], math.pi)
        T = g.pose[o["id"]] if lev is None else lev[0]
        T = T.copy()
        T[2, 3] -= float(node.world_aabb(T)[0, 2])
        o["pose"] = pose_doc(T)
        tilt = 0.0 if lev is None else math.degrees(lev[1])
        if not node.resting_faces:
            notes.append(
                f"{o['id']}: no resting face (no hull face over 1 cm2 that holds its centre of mass): "
                "it cannot rest stably (R4)"
            )
        notes.append(
            f"{o['id']}: a free body, put on the ground"
            + (f" on its resting face (turned {tilt:.1f} deg)" if tilt > 1e-6 else "")
        )
    return notes


def urdf_scene(path, *, out_dir=None, movable: bool | None = None) -> UrdfImport:
    """:func:`import_urdf`, and a free body put on the ground: the document ``cgplus import-urdf`` writes."""
    res = import_urdf(path, out_dir=out_dir, movable=movable)
    if len(res.doc["objects"]) == 1 and res.doc["objects"][0]["movable"]:
        try:
            res.notes += lower_free_bodies(res.doc, base_dir=out_dir)
        except InputError as exc:
            raise InputError(
                f"the imported scene is not loadable: {exc}", path="/robot", file=os.fspath(path)
            ) from None
    return res


__all__ = ["UrdfImport", "import_urdf", "urdf_scene", "lower_free_bodies"]
