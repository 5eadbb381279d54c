"""Perturbed executions of a plan: what a robot may see after ``k`` actions (re-planning).

:func:`perturb` carries out the first ``k`` actions of a plan and then
disturbs the scene the way a real execution does, in one of four ways:

- ``displace``: an object pushed across its surface (it and what it carries), half the time also turned;
- ``slide``: the object just placed slides a little on its support;
- ``fall``: an object with nothing on it falls off its support onto a fixture's top (or the ground);
- ``obstacle``: a new box appears where a remaining place will put something, or on a fixture's top
  near the objects the plan moves.

Every observed scene it returns is valid (R4-R6, checked), so a correct
re-planner must answer it: the goal is as reachable as from the start (the
objects are the same, or one box more on a large surface). Randomness flows
from the generator passed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import ActionType, Plan, apply_action

KINDS = ("displace", "slide", "fall", "obstacle")


@dataclass
class Perturbed:
    """One perturbed execution: after the first ``done`` actions, the ``observed`` scene; ``what`` says how."""

    kind: str
    done: int
    observed: ContactGraph
    what: str


def _valid(g: ContactGraph, changed: list[str]) -> bool:
    from ..rules import check_scene

    return not check_scene(g)


def _after(scene: ContactGraph, plan: Plan, done: int) -> ContactGraph:
    g = scene.copy()
    for a in plan.actions[:done]:
        apply_action(g, a)
    return g


def _empty_hand_points(plan: Plan) -> list[int]:
    """Action counts after which the hand is empty (never right after a pick)."""
    return [k for k in range(len(plan.actions) + 1) if k == 0 or plan.actions[k - 1].type != ActionType.PICK]


def _fixture_tops(g: ContactGraph) -> list[tuple[str, str]]:
    out = []
    for o, n in g.nodes.items():
        if n.movable:
            continue
        for s in g.surfaces_of(o):
            surf = g.node_surface(o, s.name)
            if surf.is_contain or surf.region.unbounded or surf.region.polygon is None:
                continue
            if g.surface_frame(o, s.name)[2, 2] > 0.999:
                out.append((o, s.name))
    return out or [(ROOT, "ground")]


def _on_surface(g: ContactGraph, obj: str, p: str, s: str, face: int, rng, tries: int = 60) -> np.ndarray | None:
    """A pose of ``obj`` resting on ``p:s`` (face ``face``) where the scene stays valid, or ``None``."""
    surf = g.node_surface(p, s)
    if surf.region.unbounded or surf.region.polygon is None:
        lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    else:
        b = surf.region.polygon.bounds
        lo, hi = np.array(b[:2]), np.array(b[2:])
    f = g.nodes[obj].resting_faces[face]
    for _ in range(tries):
        x, y = rng.uniform(lo, hi)
        T = g.placement(p, s, f, float(x), float(y), float(rng.uniform(-np.pi, np.pi)))
        trial = g.copy()
        trial.move_subtree(obj, p, s, T)
        if _valid(trial, trial.subtree(obj)):
            return T
    return None


def shifted(g: ContactGraph, obj: str, dx: float, dy: float, turn: float = 0.0) -> ContactGraph | None:
    """``g`` with ``obj`` (and what it carries) shifted by ``(dx, dy)`` in its surface's plane and turned by ``turn``
    (rad, about the surface's normal through the object), if still valid."""
    F = g.surface_frame(g.parent[obj], g.surface[obj])
    here = (tf.inverse(F) @ g.pose[obj])[:3, 3]
    R = tf.translation([here[0], here[1], 0.0]) @ tf.planar(0.0, 0.0, turn) @ tf.translation([-here[0], -here[1], 0.0])
    T = F @ tf.translation([dx, dy, 0.0]) @ R @ tf.inverse(F) @ g.pose[obj]
    out = g.copy()
    out.move_subtree(obj, g.parent[obj], g.surface[obj], T)
    return out if _valid(out, out.subtree(obj)) else None


def _box_scene(g: ContactGraph, name: str, p: str, s: str, size, xy, rng) -> ContactGraph | None:
    """``g`` with a new movable box ``name`` resting on ``p:s`` at ``xy`` (surface frame), if valid."""
    from ..io import load_scene, scene_to_doc

    doc = scene_to_doc(g)
    F = g.surface_frame(p, s) if p != ROOT else np.eye(4)
    yaw = float(rng.uniform(-np.pi, np.pi))
    T = F @ tf.planar(float(xy[0]), float(xy[1]), yaw) @ tf.translation([0, 0, size[2] / 2])
    pose = {"xyz": [float(v) for v in T[:3, 3]], "quat": [float(v) for v in tf.matrix_to_quat(T[:3, :3])]}
    doc["objects"].append(
        {"id": name, "class": "box", "parent": p, "surface": s, "pose": pose, "geometry": [
            {"type": "box", "size": [float(v) for v in size]}], "mass": 0.3}
    )  # fmt: skip
    try:
        out = load_scene(doc)
    except Exception:  # an invalid spot (it collides): try another
        return None
    return out if _valid(out, [name]) else None


def perturb(scene: ContactGraph, plan: Plan, kind: str, rng: np.random.Generator, done: int | None = None):
    """One perturbed execution of ``plan`` of the given ``kind``, or ``None`` when none could be made.

    ``done`` (default: drawn among the points where the hand is empty, the
    end included) is how many actions were carried out.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    points = _empty_hand_points(plan)
    if done is None:  # the end too: a plan carried out, then a plate knocked off
        done = int(rng.choice(points))
    g = _after(scene, plan, done)
    movable = [o for o, n in g.nodes.items() if n.movable and g.parent[o] is not None]
    if kind == "slide":
        last = [a for a in plan.actions[:done] if a.type == ActionType.PLACE]
        if not last:
            return None
        obj = last[-1].object
        for _ in range(20):
            d = rng.uniform(0.005, 0.03) * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
            out = shifted(g, obj, *d)
            if out is not None:
                return Perturbed(kind, done, out, f"{obj} slid by ({d[0]:+.3f}, {d[1]:+.3f}) m after action {done}")
        return None
    if kind == "displace":
        for _ in range(40):
            obj = str(rng.choice(movable))
            d = rng.uniform(0.02, 0.15) * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
            turn = float(rng.uniform(-0.5, 0.5)) if rng.random() < 0.5 else 0.0
            out = shifted(g, obj, *d, turn)
            if out is not None:
                how = f"{obj} pushed by ({d[0]:+.3f}, {d[1]:+.3f}) m" + (
                    f", turned {np.degrees(turn):+.0f} deg" if turn else ""
                )
                return Perturbed(kind, done, out, f"{how} after action {done}")
        return None
    if kind == "fall":
        stacked = [o for o in movable if not g.children(o) and g.parent[o] in g.nodes and g.nodes[g.parent[o]].movable]
        if not stacked:
            stacked = [o for o in movable if not g.children(o)]
        tops = _fixture_tops(g)
        for _ in range(10):
            if not stacked:
                return None
            obj = str(rng.choice(stacked))
            p, s = tops[int(rng.integers(len(tops)))]
            faces = g.nodes[obj].resting_faces
            if not faces:
                continue
            T = _on_surface(g, obj, p, s, int(rng.integers(len(faces))), rng, tries=30)
            if T is not None:
                out = g.copy()
                out.move_subtree(obj, p, s, T)
                return Perturbed(kind, done, out, f"{obj} fell onto {p}:{s} after action {done}")
        return None
    # obstacle: a box near the objects the plan moves, on a fixture's top
    tops = _fixture_tops(g)
    name = "obstacle"
    while name in g.nodes:
        name += "_"
    moved = [a.object for a in plan.actions if a.type == ActionType.PLACE] or movable
    # half the time where a remaining place goes (on a goal placement: the plan cannot stay as it is)
    coming = [a for a in plan.actions[done:] if a.type == ActionType.PLACE and a.target in g.nodes]
    for i in range(40):
        if coming and i % 2 == 0:
            a = coming[int(rng.integers(len(coming)))]
            p, s, near, spread = a.target, a.surface, a.pose[:3, 3], 0.01
            if g.node_surface(p, s).is_contain:
                continue
        else:
            p, s = tops[int(rng.integers(len(tops)))]
            near, spread = g.pose[str(rng.choice(moved))][:3, 3], 0.15
        F = g.surface_frame(p, s) if p != ROOT else np.eye(4)
        xy = (tf.inverse(F) @ np.array([*near, 1.0]))[:2] + rng.normal(0, spread, 2)
        size = rng.uniform([0.04, 0.04, 0.04], [0.10, 0.10, 0.12])
        out = _box_scene(g, name, p, s, size, xy, rng)
        if out is not None:
            return Perturbed(
                kind, done, out, f"a {size[0]:.2f} x {size[1]:.2f} x {size[2]:.2f} m box appeared on {p}:{s}"
            )
    return None
