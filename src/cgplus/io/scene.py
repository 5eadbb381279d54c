"""Scene files (``cgplus-scene/1``, formats.md) to and from a :class:`ContactGraph`.

:func:`load_scene` validates a document with :class:`~cgplus.io.models.SceneDoc`,
checks what needs the whole scene (ids, the parent tree, surface names, mesh
files), builds every :class:`~cgplus.graph.ObjectNode` and infers the missing
``parent`` / ``surface`` fields with :func:`cgplus.graph.infer.infer_parents`.
:func:`scene_to_doc` writes the complete scene back: every object with its
``parent`` and ``surface``, poses as ``xyz`` + ``quat``, the geometry and
surfaces as they were given.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry import primitives as prim
from ..geometry import transforms as tf
from ..geometry.meshes import BIG_FILE_BYTES
from ..graph import ROOT, ContactGraph, ContainerStatus, ObjectNode
from ..graph.articulation import Joint, JointType
from ..graph.infer import infer_parents
from ..graph.surfaces import GROUND, auto_surfaces, contain_surface, support_surface
from ..utils import gc_paused
from .files import source, write_document
from .models import (
    MAX_COORDINATE,
    MAX_LENGTH,
    MIN_LENGTH,
    SCENE_FORMAT,
    MeshDoc,
    ObjectDoc,
    SceneDoc,
    SupportDoc,
    dump,
    pose_doc,
    pose_matrix,
    rounded,
    validate,
)
from .robot import robot_from_model, robot_to_doc

DEFAULT_DENSITY = 500.0
"""kg/m3: the default mass is this times the geometry's volume (formats.md)."""


# -- loading ----------------------------------------------------------------------


def load_scene(path_or_doc: Any, *, base_dir=None, file: str | None = None, deadline=None) -> ContactGraph:
    """Read a scene file or document into a contact graph.

    Parameters
    ----------
    path_or_doc : str, path-like or dict
        A scene file (JSON, or YAML by its suffix) or an already parsed document.
    base_dir : str or path-like, optional
        Directory that relative mesh paths start from; default the scene
        file's directory (for a dict, the directory of ``file``, else the
        working directory).
    file : str, optional
        File name to put in error messages (default: ``path_or_doc`` itself).
    deadline : cgplus.utils.Deadline, optional
        Checked between chunks of objects while validating and building
        (``cgplus plan --time-limit`` counts loading): raises
        :class:`cgplus.errors.PlanningTimeout` once spent.

    Returns
    -------
    ContactGraph
        Every object with a parent and a surface, world poses, statuses.

    Raises
    ------
    InputError
        The one-line error of formats.md for bad input, naming the field's
        JSON path.
    """
    with gc_paused():
        doc, file, base = source(path_or_doc, SCENE_FORMAT, base_dir, file)
        if deadline is not None:
            deadline.check()
        model = validate_scene(doc, file, deadline)
        return scene_from_model(model, base_dir=base, file=file, deadline=deadline)


def validate_scene(doc: Any, file: str | None = None, deadline=None) -> SceneDoc:
    """:func:`validate` of a scene document, the clock read before and after.

    Validation is one call that no clock can interrupt, but it is fast (about
    1 ms per 300 objects), so checking ``deadline`` around it keeps
    ``--time-limit`` within its tolerance at any size a file may have.
    """
    if deadline is not None:
        deadline.check()
    model = validate(SceneDoc, doc, file)
    if deadline is not None:
        deadline.check()
    return model


def scene_from_model(
    model: SceneDoc, *, base_dir=None, file: str | None = None, prefix: str = "$", deadline=None
) -> ContactGraph:
    """Build the contact graph of a validated :class:`SceneDoc`.

    ``prefix`` is the JSON path of the scene inside its file (``$.goal_scene``
    for the goal scene of a plan).
    """
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    objs = model.objects

    def at(i: int, rest: str = "") -> str:
        return f"{prefix}.objects[{i}]{rest}"

    def fail(message: str, path: str) -> InputError:
        return InputError(message, path=path, file=file)

    index: dict[str, int] = {}
    for i, o in enumerate(objs):
        if o.id in index:
            raise fail(f"duplicate id {o.id!r} (first at {at(index[o.id])})", at(i, ".id"))
        index[o.id] = i
    for i, o in enumerate(objs):
        if o.parent is not None and o.parent != ROOT and o.parent not in index:
            raise fail(f"unknown object {o.parent!r}", at(i, ".parent"))
        if o.surface is not None and o.parent is None:
            raise fail("surface given without parent (give both, or neither to infer them)", at(i, ".surface"))
    for k, s in enumerate(model.swap or ()):
        if s not in index:
            raise fail(f"unknown object {s!r}", f"{prefix}.swap[{k}]")

    mesh_cache: dict[str, Any] = {}
    nodes: dict[str, ObjectNode] = {}
    for i, o in enumerate(objs):
        if deadline is not None and i % 256 == 0:
            deadline.check()
        nodes[o.id] = _object_node(o, base, mesh_cache, at(i), fail)

    given_parent = {o.id: o.parent for o in objs}
    given_surface = {o.id: o.surface or (GROUND.name if o.parent == ROOT else None) for o in objs}
    _check_relations(nodes, given_parent, given_surface, index, at, fail)

    poses = {o.id: pose_matrix(o.pose) for o in objs}
    parent, surface = dict(given_parent), dict(given_surface)
    if any(v is None for v in parent.values()) or any(v is None for v in surface.values()):
        parent, surface = _infer(nodes, poses, parent, surface, index, file, prefix, deadline)
        parent, surface = _in_opened_drawers(nodes, poses, given_parent, given_surface, parent, surface, objs, index)
        missing = [o.id for o in objs if parent.get(o.id) is None or surface.get(o.id) is None]
        if missing:
            raise fail(f"parent inference left {missing[0]!r} without a parent", at(index[missing[0]], ".parent"))
        _check_relations(nodes, parent, surface, index, at, fail)

    status = {o.id: o.status for o in objs if o.status is not None}
    swap = None if model.swap is None else tuple(model.swap)
    g = _displaced(nodes, parent, surface, poses, status, swap, model.name)
    if model.robot is not None:
        g.robot = robot_from_model(model.robot, base, file, prefix=f"{prefix}.robot")
    return g


def _displaced(nodes, parent, surface, poses, status, swap, name) -> ContactGraph:
    """The graph of a file's closed-configuration poses, with every opened joint then opened (motion.md)."""
    opened = [o for o, n in nodes.items() if n.joint is not None and status.get(o) == "opened"]
    closed = {**status, **{o: "closed" for o in opened}}
    g = ContactGraph(nodes, parent, surface, poses, status=closed, swap=swap, name=name)
    for o in opened:
        g.set_status(o, "opened")
    return g


def _infer(nodes, poses, parent, surface, index, file, prefix, deadline=None):
    """Fill the missing ``parent`` / ``surface`` entries with :func:`cgplus.graph.infer.infer_parents`."""
    try:
        return infer_parents(nodes, poses, parent, surface, index=index, deadline=deadline)
    except InputError as exc:
        path = exc.path if prefix == "$" or not exc.path.startswith("$") else prefix + exc.path[1:]
        raise InputError(exc.message, path=path, file=exc.file or file) from None


def _in_opened_drawers(nodes, poses, given, given_surface, parent, surface, objs, index):
    """Objects that float in the file's closed configuration but rest in an opened drawer where it is now.

    motion.md writes a drawer's load at closed-configuration poses, so that is
    how the file is read first. An object left without a parent that rests
    on nothing there but does rest in (or on the load of) an opened drawer at
    its displaced pose is taken as written in the world: it joins the drawer
    and its pose becomes the closed one. ``poses`` is updated in place.
    """
    from ..graph.articulation import joint_transform
    from ..graph.infer import infer_parents_report

    status = {o.id: o.status for o in objs}
    drawers = [o for o, n in nodes.items() if n.joint is not None and n.joint.moves_all and status[o] == "opened"]
    if not drawers:
        return parent, surface
    _, _, floating = infer_parents_report(nodes, poses, given, given_surface, index)
    floating = [o for o in floating if given.get(o) is None]
    if not floating:
        return parent, surface
    kids: dict[str, list[str]] = {}
    for o, p in parent.items():
        kids.setdefault(p, []).append(o)
    delta, now = {}, dict(poses)
    for d in drawers:  # displace each opened drawer with the load inferred so far
        D = poses[d] @ joint_transform(nodes[d].joint, nodes[d].joint.opened) @ tf.inverse(poses[d])
        stack = [d]
        while stack:
            x = stack.pop()
            now[x] = D @ now[x]
            stack.extend(k for k in kids.get(x, []) if k not in floating)
        delta[d] = D
    trial_parent = {o: (None if o in floating else p) for o, p in parent.items()}
    trial_surface = {o: (None if o in floating else s) for o, s in surface.items()}
    p2, s2, still = infer_parents_report(nodes, now, trial_parent, trial_surface, index)
    out_p, out_s = dict(parent), dict(surface)
    for o in floating:
        if o in still:
            continue
        chain = [o]
        while chain[-1] not in drawers and p2.get(chain[-1]) not in (None, ROOT):
            chain.append(p2[chain[-1]])
        if chain[-1] in drawers:
            out_p[o], out_s[o] = p2[o], s2[o]
            poses[o] = tf.inverse(delta[chain[-1]]) @ poses[o]
    return out_p, out_s


def _check_relations(nodes, parent, surface, index, at, fail) -> None:
    """Parent tree checks on the (possibly partial) ``parent`` / ``surface`` maps."""
    for oid, p in parent.items():
        if p is None:
            continue
        i = index[oid]
        if p == oid:
            raise fail(f"{oid!r} cannot rest on itself", at(i, ".parent"))
        if p != ROOT and p not in nodes:
            raise fail(f"unknown object {p!r}", at(i, ".parent"))
        if not nodes[oid].movable and p != ROOT and nodes[p].movable:
            raise fail(
                f"fixture {oid!r} (movable false) cannot rest on movable {p!r}; its parent is scene or a fixture",
                at(i, ".parent"),
            )
        name = surface.get(oid)
        if name is not None:
            names = [GROUND.name] if p == ROOT else [s.name for s in nodes[p].surfaces]
            if name not in names:
                offer = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "") if names else "no surfaces"
                raise fail(f"{p!r} has no surface {name!r} (it has: {offer})", at(i, ".surface"))
    done: set[str] = set()
    for start in parent:
        path: list[str] = []
        cur = start
        while cur is not None and cur != ROOT and cur not in done:
            if cur in path:
                cycle = path[path.index(cur) :] + [cur]
                first = min(cycle[:-1], key=lambda o: index[o])
                raise fail("parent cycle: " + " -> ".join(cycle), at(index[first], ".parent"))
            path.append(cur)
            cur = parent.get(cur)
        done.update(path)


def _object_node(o: ObjectDoc, base: Path, cache: dict, where: str, fail) -> ObjectNode:
    """The :class:`ObjectNode` of one object record (``where`` is its JSON path)."""
    prims = []
    for k, g in enumerate(o.geometry):
        frame = pose_matrix(g.pose)
        if g.type == "box":
            prims.append(prim.box(g.size, frame))
        elif g.type == "cylinder":
            prims.append(prim.cylinder(g.radius, g.height, frame))
        elif g.type == "cone":
            prims.append(prim.cone(g.radius, g.height, frame))
        elif g.type == "sphere":
            prims.append(prim.sphere(g.radius, frame))
        else:
            prims.append(_mesh_primitive(g, frame, base, cache, f"{where}.geometry[{k}]", fail))
    prims = tuple(prims)

    if o.surfaces == "auto":
        with warnings.catch_warnings():  # numerical noise of trimesh on odd meshes is not the user's business
            warnings.simplefilter("ignore")
            surfaces = tuple(auto_surfaces(prims))
    else:
        seen: dict[str, int] = {}
        for j, s in enumerate(o.surfaces):
            if s.name in seen:
                raise fail(
                    f"duplicate surface name {s.name!r} (first at surfaces[{seen[s.name]}])",
                    f"{where}.surfaces[{j}].name",
                )
            seen[s.name] = j
        surfaces = tuple(
            support_surface(s.name, s.z, s.polygon)
            if isinstance(s, SupportDoc)
            else contain_surface(s.name, s.box.min, s.box.max)
            for s in o.surfaces
        )
    joint = None if o.joint is None else _joint(o, len(prims), surfaces, where, fail)
    if o.status is not None and not any(s.is_contain for s in surfaces):
        raise fail("status is allowed only on an object with a contain surface", f"{where}.status")

    volumes = np.array([p.volume for p in prims])
    centroids = np.array([tf.apply(p.frame, np.asarray(p.centroid, float)[None])[0] for p in prims])
    mass = o.mass if o.mass is not None else DEFAULT_DENSITY * float(volumes.sum())
    com = np.asarray(o.com, float) if o.com is not None else (volumes[:, None] * centroids).sum(axis=0) / volumes.sum()

    spec: dict[str, Any] = {
        "geometry": [_primitive_spec(g) for g in o.geometry],
        "surfaces": "auto" if o.surfaces == "auto" else [dump(s) for s in o.surfaces],
    }
    for key in ("mass", "com", "description"):
        if getattr(o, key) is not None:
            spec[key] = getattr(o, key)
    if o.joint is not None:
        spec["joint"] = dump(o.joint, exclude_none=True)
    return ObjectNode(
        id=o.id,
        cls=o.cls or o.id,
        primitives=prims,
        movable=o.movable,
        mass=float(mass),
        com=com,
        surfaces=surfaces,
        has_status=o.status is not None,
        spec=spec,
        joint=joint,
    )


def _joint(o: ObjectDoc, n_prims: int, surfaces, where: str, fail) -> Joint:
    """The :class:`Joint` of an object record, checked against its geometry (motion.md's bad inputs)."""
    j = o.joint
    if o.status is None:
        raise fail('a joint needs a status ("opened" or "closed") on its object', f"{where}.joint")
    if j.part == "all":
        if not any(s.is_contain for s in surfaces):
            raise fail(
                'part "all" (a drawer) needs a contain surface on the object to carry its load', f"{where}.joint.part"
            )
        part = None
    else:
        for k, i in enumerate(j.part):
            if not 0 <= i < n_prims:
                raise fail(
                    f"geometry index {i} out of range (the object has {n_prims} primitives)", f"{where}.joint.part[{k}]"
                )
        part = tuple(dict.fromkeys(j.part))
    axis = np.asarray(j.axis, float)
    return Joint(
        type=JointType(j.type),
        part=part,
        axis=axis / np.linalg.norm(axis),
        origin=np.zeros(3) if j.origin is None else np.asarray(j.origin, float),
        opened=float(j.opened),
        handle=None if j.handle is None else np.asarray(j.handle.xyz, float),
    )


def _primitive_spec(g) -> dict:
    """The record of a primitive to write back (its pose as ``xyz`` + ``quat``)."""
    d = dump(g, exclude_none=True)
    if g.pose is not None:
        d["pose"] = pose_doc(g.pose.matrix())
    return d


def _mesh_primitive(g: MeshDoc, frame: np.ndarray, base: Path, cache: dict, where: str, fail) -> prim.Primitive:
    """Load, scale and check a mesh file (a missing, unreadable or empty one is bad input)."""
    import trimesh

    try:
        resolved = (base / g.path).resolve()
        is_dir, is_file = resolved.is_dir(), resolved.is_file()
    except RuntimeError:  # Python < 3.13 raises this for a symlink loop
        raise fail(f"mesh path is a symlink loop: {base / g.path}", f"{where}.path") from None
    except (OSError, ValueError) as exc:  # too long, a NUL byte, no permission
        why = getattr(exc, "strerror", None) or str(exc)
        raise fail(f"mesh path cannot be opened: {why}", f"{where}.path") from None
    if is_dir:
        raise fail(f"mesh path is a directory, not a file: {resolved}", f"{where}.path")
    if not is_file:
        why = "a symlink loop" if os.path.islink(base / g.path) else "not found"
        raise fail(f"mesh file {why}: {resolved}", f"{where}.path")
    key = str(resolved)
    if key not in cache and resolved.stat().st_size > BIG_FILE_BYTES:
        return _big_mesh_primitive(g, frame, resolved, cache, where, fail)
    if key not in cache:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                loaded = trimesh.load(key, force="mesh")
        except ImportError as exc:  # trimesh tried an optional decoder: the file is not what its suffix says
            raise fail(
                f"cannot read mesh file {g.path}: not a valid {resolved.suffix or 'mesh'} file "
                f"(trimesh needed the optional module {exc.name!r} to try further)",
                f"{where}.path",
            ) from None
        except Exception as exc:  # trimesh raises many kinds for a corrupt file
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise fail(f"cannot read mesh file {g.path}: {reason}", f"{where}.path") from None
        if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
            raise fail(f"mesh file {g.path} holds no triangles (empty or corrupt)", f"{where}.path")
        cache[key] = loaded
    mesh = cache[key].copy()
    if g.scale is not None:
        s = [g.scale] * 3 if isinstance(g.scale, float) else list(g.scale)
        mesh.apply_transform(np.diag([*s, 1.0]))
    with np.errstate(all="ignore"):
        reach = float(np.abs(mesh.vertices).max()) if np.all(np.isfinite(mesh.vertices)) else np.inf
        extent = float(mesh.extents.max()) if np.isfinite(reach) else np.inf
    if not reach <= MAX_COORDINATE or not extent <= MAX_LENGTH:
        raise fail(
            f"mesh {g.path} (scaled) reaches {reach:.3g} m from its frame and spans {extent:.3g} m; "
            f"at most {MAX_COORDINATE:g} m and {MAX_LENGTH:g} m (is the scale right?)",
            f"{where}.scale" if g.scale is not None else f"{where}.path",
        )
    if not extent >= MIN_LENGTH:
        raise fail(
            f"mesh {g.path} (scaled) spans {extent:.3g} m, less than {MIN_LENGTH:g} m (is the scale right?)",
            f"{where}.scale" if g.scale is not None else f"{where}.path",
        )
    src = {"path": g.path, "file": key}
    if g.scale is not None:
        src["scale"] = g.scale
    p = prim.mesh(mesh, frame, source=src)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            volume = p.volume
    except Exception:
        volume = 0.0
    if not (np.isfinite(volume) and volume > 0.0):
        raise fail(f"mesh file {g.path} has no volume (flat or degenerate)", f"{where}.path")
    return p


def _big_mesh_primitive(g: MeshDoc, frame: np.ndarray, resolved: Path, cache: dict, where: str, fail):
    """A large mesh file as its reduced convex hull, with the mesh's own volume and centroid (scaled)."""
    import trimesh

    from ..geometry.meshes import reduce_mesh_file

    key = ("reduced", str(resolved))
    if key not in cache:
        cache[key] = reduce_mesh_file(resolved, lambda msg: fail(f"{g.path}: {msg}", f"{where}.path"))
    red = cache[key]
    s = np.ones(3) if g.scale is None else np.array([g.scale] * 3 if isinstance(g.scale, float) else g.scale, float)
    hull = trimesh.Trimesh(red.hull_vertices * s).convex_hull
    src = {"path": g.path, "file": str(resolved), "reduced": red.key}
    if g.scale is not None:
        src["scale"] = g.scale
    props = {"volume": red.volume * float(np.prod(s)), "centroid": red.centroid * s}
    if not (np.isfinite(props["volume"]) and props["volume"] > 0.0):
        raise fail(f"mesh file {g.path} has no volume (flat or degenerate)", f"{where}.path")
    return prim.mesh(hull, frame, source=src, props=props)


# -- writing ----------------------------------------------------------------------


def _mesh_path(p: prim.Primitive, given: str, base_dir) -> str:
    file = p.source.get("file")
    if file is None:
        return given
    if base_dir is None:
        return Path(file).as_posix()
    try:
        return Path(os.path.relpath(file, os.fspath(base_dir))).as_posix()
    except ValueError:  # another drive (Windows)
        return Path(file).as_posix()


def _geometry_doc(node: ObjectNode, base_dir) -> list[dict]:
    """The geometry list of ``node``: as given when read from a file, else from its primitives."""
    given = node.spec.get("geometry")
    if given is None:
        given = [_primitive_from_geometry(p) for p in node.primitives]
    out = []
    for p, g in zip(node.primitives, given):
        g = dict(g)
        if g.get("type") == "mesh":
            g["path"] = _mesh_path(p, g.get("path", ""), base_dir)
        out.append(g)
    return out


def _primitive_from_geometry(p: prim.Primitive) -> dict:
    d: dict[str, Any] = {"type": p.kind}
    if p.kind == "box":
        d["size"] = [float(v) for v in p.size]
    elif p.kind in ("cylinder", "cone"):
        d["radius"], d["height"] = float(p.radius), float(p.height)
    elif p.kind == "sphere":
        d["radius"] = float(p.radius)
    else:
        d["path"] = p.source.get("path", "")
        if "scale" in p.source:
            d["scale"] = p.source["scale"]
    if not np.allclose(p.frame, np.eye(4)):
        d["pose"] = pose_doc(p.frame)
    return d


def _surfaces_doc(node: ObjectNode) -> Any:
    given = node.spec.get("surfaces")
    if given is not None:
        return given
    if all("type" in s.spec for s in node.surfaces):
        return [dict(s.spec) for s in node.surfaces]
    return "auto"


def scene_to_doc(g: ContactGraph, base_dir=None) -> dict:
    """The complete ``cgplus-scene/1`` document of ``g``.

    Every object is written with its ``parent``, ``surface`` and world
    ``pose`` (``xyz`` + ``quat``), its geometry and surfaces as originally
    given, ``mass`` / ``com`` only when they were given, and ``status`` and
    ``joint`` when it has them; ``swap`` only when it differs from the default.
    Poses are those of the closed configuration of every joint (motion.md):
    an opened drawer and its load are written where they are when it is closed.

    Parameters
    ----------
    g : ContactGraph
        No object may be held (every object needs a parent).
    base_dir : str or path-like, optional
        Directory the document will live in: mesh paths are written relative
        to it. Without it they are written as absolute paths, so the document
        loads from anywhere.
    """
    for oid in g.nodes:
        if g.parent.get(oid) is None:
            raise ValueError(f"object {oid!r} is held (has no parent): a scene needs every object placed")
    status = g.status
    g = closed_configuration(g)
    objects = []
    for oid, node in g.nodes.items():
        p = g.parent.get(oid)
        d: dict[str, Any] = {"id": oid, "class": node.cls}
        if "description" in node.spec:
            d["description"] = node.spec["description"]
        d["movable"] = bool(node.movable)
        d["parent"] = p
        d["surface"] = g.surface[oid]
        d["pose"] = pose_doc(g.pose[oid])
        d["geometry"] = _geometry_doc(node, base_dir)
        if "geometry" not in node.spec:  # built in code: its mass properties are not defaults
            d["mass"] = float(node.mass)
            d["com"] = [rounded(v) for v in node.com]
        else:
            if "mass" in node.spec:
                d["mass"] = node.spec["mass"]
            if "com" in node.spec:
                d["com"] = list(node.spec["com"])
        d["surfaces"] = _surfaces_doc(node)
        if node.has_status:
            d["status"] = str(status.get(oid, ContainerStatus.OPENED))
        if node.joint is not None:
            d["joint"] = node.spec.get("joint") or joint_doc(node.joint)
        objects.append(d)
    doc: dict[str, Any] = {"format": SCENE_FORMAT}
    if g.name:
        doc["name"] = g.name
    default_swap = ContactGraph(g.nodes, {}, {}, {}).swap
    if tuple(g.swap) != tuple(default_swap):
        doc["swap"] = list(g.swap)
    doc["objects"] = objects
    if g.robot is not None:
        doc["robot"] = robot_to_doc(g.robot, base_dir)
    return doc


def closed_configuration(g: ContactGraph) -> ContactGraph:
    """``g`` with every joint closed (a copy; ``g`` itself when nothing is opened): the poses a file holds."""
    opened = [o for o, q in g.q.items() if q != 0.0]
    if not opened:
        return g
    c = g.copy()
    for o in opened:
        c.set_status(o, "closed")
    return c


def joint_doc(j: Joint) -> dict:
    """The ``joint`` record of a :class:`Joint` built in code."""
    d: dict[str, Any] = {
        "type": str(j.type),
        "part": "all" if j.part is None else list(j.part),
        "axis": [rounded(v) for v in j.axis],
    }
    if j.type is JointType.REVOLUTE:
        d["origin"] = [rounded(v) for v in j.origin]
    d["opened"] = float(j.opened)
    if j.handle is not None:
        d["handle"] = {"xyz": [rounded(v) for v in j.handle]}
    return d


def save_scene(g: ContactGraph, path) -> None:
    """Write ``g`` to ``path`` atomically (JSON, or YAML by the suffix); mesh paths relative to it."""
    if not isinstance(g, ContactGraph):
        raise TypeError(f"g must be a ContactGraph (cgplus.load_scene), not {type(g).__name__}")
    write_document(path, scene_to_doc(g, base_dir=Path(os.fspath(path)).resolve().parent))
