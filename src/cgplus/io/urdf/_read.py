"""Reading a URDF: the file, its kinematic tree, the closed configuration and the asset's semantics."""

from __future__ import annotations

import contextlib
import io
import json
import logging
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np

from ...errors import InputError
from ...geometry import transforms as tf

ID = re.compile(r"[^A-Za-z0-9_.-]")
MOVING = ("revolute", "continuous", "prismatic")


def require():
    from ..._optional import require as req

    return req("yourdfpy", extra="motion")


@contextlib.contextmanager
def quiet(logger: str):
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


def load(path: str):
    """The parsed URDF (yourdfpy, meshes not read); one :class:`InputError` at ``/robot`` if unreadable."""
    yourdfpy = require()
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
        with warnings.catch_warnings(), quiet("yourdfpy"), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            u = yourdfpy.URDF.load(str(p), build_scene_graph=False, load_meshes=False, load_collision_meshes=False)
    except Exception as exc:  # lxml and yourdfpy raise many kinds on a bad file
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"not a readable URDF: {reason}", path="/robot", file=path) from None
    if u is None or u.robot is None or not u.robot.links:
        raise InputError("not a readable URDF: no <link>", path="/robot", file=path)
    return u


def origin(T) -> np.ndarray:
    return np.eye(4) if T is None else np.asarray(T, float)


def unit(v) -> np.ndarray:
    """A joint's unit axis (URDF's default is x); a zero one is caught on reading."""
    a = np.asarray(v if v is not None else [1.0, 0.0, 0.0], float)
    return a / np.linalg.norm(a)


def motion(joint, q: float) -> np.ndarray:
    """The displacement of a joint's child frame at value ``q`` (in the joint frame)."""
    if joint.type in ("revolute", "continuous"):
        from scipy.spatial.transform import Rotation

        return tf.make(Rotation.from_rotvec(q * unit(joint.axis)).as_matrix())
    if joint.type == "prismatic":
        return tf.translation(q * unit(joint.axis))
    return np.eye(4)


def limits(joint) -> tuple[float, float] | None:
    lim = joint.limit
    if joint.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
        return None
    lo, hi = float(lim.lower), float(lim.upper)
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo <= 1e-9:
        return None
    return lo, hi


def closed(joint) -> float:
    """The closed value of a joint: 0, or the limit nearest 0 when 0 is outside the limits."""
    lim = limits(joint)
    return 0.0 if lim is None else float(np.clip(0.0, *lim))


def link_path(link: str) -> str:
    return f"/robot/link[@name='{link}']"


def joint_path(joint: str) -> str:
    return f"/robot/joint[@name='{joint}']"


@dataclass
class Tree:
    """A URDF's links as a tree, with every link's pose in the closed configuration (URDF root frame)."""

    robot: Any
    links: dict[str, Any]
    root: str
    order: list[str]  # top-down
    children: dict[str, list] = field(default_factory=dict)  # link -> joints below it
    parent: dict[str, Any] = field(default_factory=dict)  # link -> joint above it
    world: dict[str, np.ndarray] = field(default_factory=dict)


def tree(u, file: str) -> Tree:
    """The kinematic tree of ``u``; bad input for unknown links, zero axes, two parents, no single root."""
    robot = u.robot
    links = {lk.name: lk for lk in robot.links}
    children: dict[str, list] = {}
    parent: dict[str, Any] = {}
    for j in robot.joints:
        where = joint_path(j.name)
        if j.parent not in links or j.child not in links:
            raise InputError(f"joint {j.name!r} names an unknown link", path=where, file=file)
        if j.type in MOVING and j.axis is not None:
            a = np.asarray(j.axis, float)
            if not (np.all(np.isfinite(a)) and np.linalg.norm(a) > 1e-9):
                raise InputError("the axis must be a non-zero vector", path=where + "/axis", file=file)
        if j.child in parent:
            raise InputError(
                f"link {j.child!r} is the child of two joints ({parent[j.child].name!r} too)",
                path=where + "/child",
                file=file,
            )
        children.setdefault(j.parent, []).append(j)
        parent[j.child] = j
    roots = [n for n in links if n not in parent]
    if len(roots) != 1:
        raise InputError(f"the links must form one tree, found roots {roots}", path="/robot", file=file)
    root = roots[0]
    world = {root: np.eye(4)}
    order = [root]
    for name in order:
        for j in children.get(name, []):
            world[j.child] = world[name] @ origin(j.origin) @ motion(j, closed(j))
            order.append(j.child)
    if len(order) != len(links):
        lost = sorted(set(links) - set(order))
        raise InputError(f"links not connected to the root {root!r}: {lost}", path="/robot", file=file)
    return Tree(robot, links, root, order, children, parent, world)


def semantics(urdf: Path) -> tuple[dict[str, str], str | None]:
    """PartNet-Mobility's labels beside the URDF: ``{link: label}`` from ``semantics.txt`` and the category
    of ``meta.json`` (``model_cat``), each empty when absent or unreadable."""
    labels: dict[str, str] = {}
    try:
        for line in (urdf.parent / "semantics.txt").read_text(encoding="utf-8", errors="replace").splitlines():
            parts = line.split()
            if len(parts) >= 3:
                labels[parts[0]] = parts[-1]
    except OSError:
        pass
    category = None
    try:
        meta = json.loads((urdf.parent / "meta.json").read_text(encoding="utf-8", errors="replace"))
        cat = meta.get("model_cat") if isinstance(meta, dict) else None
        if isinstance(cat, str) and cat.strip():
            category = cat.strip()
    except (OSError, ValueError):
        pass
    return labels, category


def class_name(text: str) -> str:
    """A label as a class name: ``StorageFurniture`` -> ``storage_furniture``, ``cabinet body`` -> ``cabinet_body``."""
    s = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", text.strip())
    return ID.sub("_", s).lower().strip("_") or "object"
