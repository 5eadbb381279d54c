"""Robot-scale problems for the arm, each solvable (or unreachable) by construction.

Every generator takes a ``seed`` and returns an :class:`ArmProblem`: a scene
with a Franka Panda, a goal, and what the answer must be. The solvable ones
are built so that a witness exists: every object to move stands, and every
place the goal needs lies, within the arm's reach from a station
(:data:`REACH` m from its base, well inside the Panda's 0.855 m), with a
grasp the gripper takes (widths up to ``max_width``), and room around it for
the hand. The unreachable ones have one action no plan can carry out, named
with its true cause (:class:`cgplus.constraints.Cause`).

- :func:`table_edge`: blocks near the far edge of a wide table, one of
  them beyond reach but staying where it is (a valid scene; reach only
  guides);
- :func:`shelf`: a can into an open shelf turned towards the robot, a bottle
  standing in the shelf's front;
- :func:`tray`: blocks from the table into a low open tray (a top-down
  grasp into a contain surface);
- :func:`drawer`: a cup into a drawer opened by its handle, the drawer closed after;
- :func:`turned`: a 55 mm post whose box is turned 45 degrees in its own
  frame (78 mm across its frame's axes), and a can lying on its side;
- :func:`near_width`: a 76 mm tin for the 80 mm gripper;
- :func:`stations`: a mobile base with two stations, a block carried from
  one table to the other;
- :func:`clutter`: ten blocks on a table, three of them stacked;
- :func:`far_away` (unreachable): a block beyond reach of every station
  must move: ``out-of-reach`` at its pick;
- :func:`too_wide` (unreachable): a 9 cm cube for an 8 cm gripper: ``no-grasp``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._docs import (
    GOAL_FORMAT,
    SCENE_FORMAT,
    box,
    box_top,
    cylinder,
    cylinder_top,
    panel_container,
    table_object,
)
from ._docs import scene_object as obj
from .articulated import drawer_scene
from .robot_scenes import TABLE_TOP, _fixed_container, panda

BASE = (-0.15, 0.0)
"""The robot's base on the table (x, y)."""
REACH = 0.62
"""m: every object to move and every goal place lies at most this far from a base."""


@dataclass(frozen=True)
class ArmProblem:
    """A scene, a goal, and the answer by construction: ``solved``, or ``unreachable`` at ``object``'s action with ``cause``."""

    name: str
    scene: dict
    goal: dict
    expect: str = "solved"
    object: str | None = None
    cause: str | None = None


def _block(oid: str, s: float, xy, yaw: float = 0.0, parent: str = "table", z0: float = TABLE_TOP) -> dict:
    return obj(
        oid,
        "block",
        parent=parent,
        surface="top",
        xyz=(xy[0], xy[1], z0 + s / 2),
        yaw=yaw,
        geometry=[box((s, s, s))],
        surfaces=[box_top((s, s, s))],
    )


def _can(oid: str, r: float, h: float, xy, parent: str = "table") -> dict:
    return obj(
        oid,
        "can",
        parent=parent,
        surface="top",
        xyz=(xy[0], xy[1], TABLE_TOP + h / 2),
        geometry=[cylinder(r, h)],
        surfaces=[cylinder_top(r, h)],
    )


def _polar(r: float, th: float, base=BASE) -> tuple[float, float]:
    return (base[0] + r * np.cos(th), base[1] + r * np.sin(th))


def _spots(rng, n: int, r_lo: float, r_hi: float, th: float, spacing: float, base=BASE, taken=()) -> list:
    """``n`` points at ``r_lo..r_hi`` from ``base`` within ``+-th`` rad, ``spacing`` apart (and from ``taken``)."""
    out = list(taken)
    for _ in range(5000):
        if len(out) == len(taken) + n:
            break
        p = np.array(_polar(rng.uniform(r_lo, r_hi), rng.uniform(-th, th), base))
        if all(np.linalg.norm(p - q) >= spacing for q in out):
            out.append(p)
    if len(out) < len(taken) + n:
        raise ValueError(f"no room for {n} objects")
    return [tuple(map(float, p)) for p in out[len(taken) :]]


def _scene(name: str, objects: list, bases=None, swap=("table",)) -> dict:
    bases = bases or [(BASE[0], BASE[1], TABLE_TOP, 0.0)]
    return {"format": SCENE_FORMAT, "name": name, "swap": list(swap), "objects": objects, "robot": panda(bases)}


def _goal(relations: list, status: dict | None = None) -> dict:
    out = {"format": GOAL_FORMAT, "relations": relations}
    if status:
        out["status"] = status
    return out


def _fixture(oid: str, cls: str, xy, size, geom, lo, hi) -> dict:
    """A container standing on the table, its open front (-y) turned towards the base."""
    yaw = float(np.arctan2(xy[1] - BASE[1], xy[0] - BASE[0]) - np.pi / 2)
    return _fixed_container(oid, cls, xy, yaw, size, geom, lo, hi)


def table_edge(seed: int = 0) -> ArmProblem:
    """Three blocks near the far edge of a wide table, to stack; a fourth beyond reach stays where it is."""
    rng = np.random.default_rng(seed)
    table = table_object((0.8, 1.8, TABLE_TOP), "table", (0.2, 0.0))  # far edge at x = 0.6
    pts = _spots(rng, 3, 0.55, REACH, 0.5, 0.1)
    objects = [
        table,
        *[_block(f"b{k}", 0.045 - 0.005 * k, p, float(rng.uniform(-0.6, 0.6))) for k, p in enumerate(pts)],
    ]
    objects.append(_block("stray", 0.04, (0.5, float(rng.choice([-0.8, 0.8])))))  # ~1 m from the base
    goal = _goal([{"object": "b1", "on": "b0"}, {"object": "b2", "on": "b1"}])
    return ArmProblem(f"table-edge-{seed}", _scene(f"table-edge-{seed}", objects), goal)


def shelf(seed: int = 0) -> ArmProblem:
    """A can into an open shelf turned towards the robot, a bottle standing in its front."""
    rng = np.random.default_rng(seed)
    th = float(rng.uniform(0.35, 0.6)) * rng.choice([-1, 1])
    size = (0.34, 0.22, 0.32)
    geom, lo, hi = panel_container(size, wall=0.015, back=0.015, bottom=0.02, top=0.02)
    xy = _polar(0.6, th)
    shelf = _fixture("shelf", "shelf", xy, size, geom, lo, hi)
    yaw = float(np.arctan2(xy[1] - BASE[1], xy[0] - BASE[0]) - np.pi / 2)
    c, s_ = np.cos(yaw), np.sin(yaw)
    bx, by = -0.09, -0.05  # in the shelf's frame: its front (-y) left
    bottle = obj(
        "bottle",
        "bottle",
        parent="shelf",
        surface="inside",
        xyz=(xy[0] + c * bx - s_ * by, xy[1] + s_ * bx + c * by, TABLE_TOP + size[2] / 2 + lo[2] + 0.075),
        geometry=[cylinder(0.025, 0.15)],
        surfaces=[],
    )
    cxy = _polar(float(rng.uniform(0.4, 0.5)), -th)  # on the other side of the base: clear of the shelf's front
    can = _can("can", 0.03, 0.1, cxy)
    goal = _goal([{"object": "can", "in": "shelf"}])
    return ArmProblem(
        f"shelf-{seed}",
        _scene(f"shelf-{seed}", [table_object((1.1, 1.4, TABLE_TOP), "table", (0.3, 0.0)), shelf, bottle, can]),
        goal,
    )


def tray(seed: int = 0) -> ArmProblem:
    """Two blocks from the table into a low open tray (walls 5 cm high)."""
    rng = np.random.default_rng(seed)
    size = (0.24, 0.2, 0.05)
    geom, lo, hi = panel_container(size, wall=0.01, back=0.01, bottom=0.01, front=0.01)
    hi = hi.copy()
    hi[2] = 0.12  # the space above an open tray holds what sticks out of it
    xy = _polar(0.5, float(rng.uniform(-0.5, 0.5)))
    t = _fixture("tray", "tray", xy, size, geom, lo, hi)
    pts = _spots(rng, 2, 0.38, 0.58, 0.9, 0.1, taken=[np.array(xy), np.array(xy) + 0.08, np.array(xy) - 0.08])
    blocks = [_block(f"b{k}", 0.04, p, float(rng.uniform(-0.5, 0.5))) for k, p in enumerate(pts)]
    objects = [table_object((1.1, 1.4, TABLE_TOP), "table", (0.3, 0.0)), t, *blocks]
    goal = _goal([{"object": b["id"], "in": "tray"} for b in blocks])
    return ArmProblem(f"tray-{seed}", _scene(f"tray-{seed}", objects), goal)


def drawer(seed: int = 0) -> ArmProblem:
    """A box on the table into a drawer taken by its handle; the drawer ends closed."""
    rng = np.random.default_rng(seed)
    doc = drawer_scene(box_xy=(0.55, float(rng.uniform(0.25, 0.35))))
    doc["objects"] = [o for o in doc["objects"] if o["id"] != "cup"]
    for o in doc["objects"]:
        if o["id"] == "box":
            o["geometry"] = [box((0.05, 0.05, 0.05))]
            o["pose"]["xyz"][2] = 0.425
            o.pop("surfaces", None)
    doc["robot"] = panda([(0.95, 0.0, 0.4, np.pi)])
    doc["name"] = f"drawer-{seed}"
    goal = _goal([{"object": "box", "in": "drawer"}], {"drawer": "closed"})
    return ArmProblem(f"drawer-{seed}", doc, goal)


def turned(seed: int = 0) -> ArmProblem:
    """A 55 mm post whose box is turned 45 degrees in its frame, and a can lying on its side, onto a block each."""
    rng = np.random.default_rng(seed)
    pts = _spots(rng, 4, 0.38, REACH, 0.8, 0.13)
    post = obj(
        "post",
        "post",
        parent="table",
        surface="top",
        xyz=(pts[0][0], pts[0][1], TABLE_TOP + 0.06),
        geometry=[{"type": "box", "size": [0.055, 0.055, 0.12], "pose": {"xyz": [0, 0, 0], "rpy": [0, 0, np.pi / 4]}}],
        surfaces=[],
    )
    lying = obj(
        "roll",
        "can",
        parent="table",
        surface="top",
        xyz=(pts[1][0], pts[1][1], TABLE_TOP + 0.025),
        geometry=[
            {"type": "cylinder", "radius": 0.025, "height": 0.1, "pose": {"xyz": [0, 0, 0], "rpy": [0, np.pi / 2, 0]}}
        ],
        surfaces=[],
    )
    objects = [
        table_object((1.1, 1.4, TABLE_TOP), "table", (0.3, 0.0)),
        post,
        lying,
        _block("base1", 0.08, pts[2]),
        _block("base2", 0.08, pts[3]),
    ]
    goal = _goal([{"object": "post", "on": "base1"}, {"object": "roll", "on": "base2"}])
    return ArmProblem(f"turned-{seed}", _scene(f"turned-{seed}", objects), goal)


def near_width(seed: int = 0) -> ArmProblem:
    """A 76 mm tin (the gripper opens 80 mm) onto a platform block."""
    rng = np.random.default_rng(seed)
    pts = _spots(rng, 2, 0.4, REACH, 0.8, 0.15)
    objects = [
        table_object((1.1, 1.4, TABLE_TOP), "table", (0.3, 0.0)),
        _can("tin", 0.038, 0.09, pts[0]),
        _block("platform", 0.1, pts[1]),
    ]
    goal = _goal([{"object": "tin", "on": "platform"}])
    return ArmProblem(f"near-width-{seed}", _scene(f"near-width-{seed}", objects), goal)


def stations(seed: int = 0) -> ArmProblem:
    """Two tables 1.2 m apart, a station in front of each: a block carried from one onto a block on the other."""
    rng = np.random.default_rng(seed)
    a = _spots(rng, 1, 0.4, 0.55, 0.5, 0.1)[0]
    b0 = (BASE[0], 1.2)
    b = _spots(rng, 1, 0.4, 0.55, 0.5, 0.1, base=b0)[0]
    objects = [
        table_object((0.8, 0.9, TABLE_TOP), "table", (0.3, 0.0)),
        table_object((0.8, 0.9, TABLE_TOP), "far_table", (0.3, 1.2)),
        _block("cargo", 0.04, a),
        _block("dock", 0.06, b, parent="far_table"),
    ]
    bases = [(BASE[0], BASE[1], TABLE_TOP, 0.0), (b0[0], b0[1], TABLE_TOP, 0.0)]
    goal = _goal([{"object": "cargo", "on": "dock"}])
    return ArmProblem(f"stations-{seed}", _scene(f"stations-{seed}", objects, bases, ("table", "far_table")), goal)


def clutter(seed: int = 0) -> ArmProblem:
    """Ten 4 cm blocks spread on a table; three of them into one tower."""
    rng = np.random.default_rng(seed)
    pts = _spots(rng, 10, 0.36, REACH, 1.1, 0.085)
    objects = [table_object((1.1, 1.6, TABLE_TOP), "table", (0.3, 0.0))]
    objects += [_block(f"b{k}", 0.04, p, float(rng.uniform(-0.7, 0.7))) for k, p in enumerate(pts)]
    pick = rng.choice(10, size=3, replace=False)
    goal = _goal([{"object": f"b{pick[1]}", "on": f"b{pick[0]}"}, {"object": f"b{pick[2]}", "on": f"b{pick[1]}"}])
    return ArmProblem(f"clutter-{seed}", _scene(f"clutter-{seed}", objects), goal)


def far_away(seed: int = 0) -> ArmProblem:
    """A block 1.05-1.2 m from the only base must go onto a block within reach: ``out-of-reach`` at its pick."""
    rng = np.random.default_rng(seed)
    th = float(rng.uniform(0.3, 0.6)) * rng.choice([-1, 1])
    far = _polar(float(rng.uniform(1.05, 1.2)), th)
    near = _spots(rng, 1, 0.4, 0.55, 0.5, 0.1)[0]
    objects = [
        table_object((1.6, 2.0, TABLE_TOP), "table", (0.5, 0.0)),
        _block("lost", 0.04, far),
        _block("home_block", 0.06, near),
    ]
    goal = _goal([{"object": "lost", "on": "home_block"}])
    return ArmProblem(
        f"far-away-{seed}", _scene(f"far-away-{seed}", objects), goal, "unreachable", "lost", "out-of-reach"
    )


def too_wide(seed: int = 0) -> ArmProblem:
    """A 9 cm cube (8 cm gripper) must go onto a platform: ``no-grasp``."""
    rng = np.random.default_rng(seed)
    pts = _spots(rng, 2, 0.4, 0.58, 0.8, 0.2)
    objects = [
        table_object((1.1, 1.4, TABLE_TOP), "table", (0.3, 0.0)),
        _block("crate", 0.09, pts[0]),
        _block("platform", 0.12, pts[1]),
    ]
    goal = _goal([{"object": "crate", "on": "platform"}])
    return ArmProblem(f"too-wide-{seed}", _scene(f"too-wide-{seed}", objects), goal, "unreachable", "crate", "no-grasp")


GENERATORS = {
    "table-edge": table_edge,
    "shelf": shelf,
    "tray": tray,
    "drawer": drawer,
    "turned": turned,
    "near-width": near_width,
    "stations": stations,
    "clutter": clutter,
    "far-away": far_away,
    "too-wide": too_wide,
}
"""Every family of arm problems by name."""
