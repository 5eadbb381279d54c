"""The packing proof: objects the goal puts on one small fixture surface need room for their centres of mass.

R4 holds each one's centre of mass over the surface and R6 keeps the balls
inside them apart; the impossible goals must be proven before any search,
and the near misses (the same objects where they fit) must still be solved.
"""

from __future__ import annotations

import numpy as np
import pytest

from cgplus import pipeline
from cgplus.errors import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.goal.feasibility import _inscribed_radius
from cgplus.graph import ObjectNode
from cgplus.io.goal import load_goal
from cgplus.io.scene import load_scene
from cgplus.rules import check_scene


def _scene(pedestal, cubes, extra=()):
    """A table with a fixture pedestal (``pedestal`` = (x, y) sides, 10 cm tall) at x = 0.5 and cubes of side ``cubes``."""
    objects = [
        {
            "id": "table",
            "movable": False,
            "pose": {"xyz": [0, 0, 0.2]},
            "geometry": [{"type": "box", "size": [1.4, 1.0, 0.4]}],
        },
        {
            "id": "ped",
            "movable": False,
            "pose": {"xyz": [0.5, 0, 0.45]},
            "geometry": [{"type": "box", "size": [pedestal[0], pedestal[1], 0.1]}],
        },
    ]
    for k, a in enumerate(cubes):
        objects.append(
            {
                "id": f"b{k + 1}",
                "pose": {"xyz": [-0.55 + 0.17 * k, -0.3, 0.4 + a / 2]},
                "geometry": [{"type": "box", "size": [a] * 3}],
            }
        )
    objects.extend(extra)
    return load_scene({"format": "cgplus-scene/1", "objects": objects})


def _goal(g, names):
    return load_goal({"format": "cgplus-goal/1", "relations": [{"object": n, "on": "ped"} for n in names]}, g)


def _plan(pedestal, cubes, names=None, extra=(), time_limit=60):
    g = _scene(pedestal, cubes, extra)
    names = names or [f"b{k + 1}" for k in range(len(cubes))]
    return g, pipeline.plan(g, _goal(g, names), seed=0, time_limit=time_limit)


def test_two_10cm_cubes_on_a_5cm_pedestal_are_proven_impossible():
    _, p = _plan((0.05, 0.05), [0.1, 0.1])
    assert p.status is Status.INFEASIBLE, p.reason
    assert p.reason.startswith("proof (packing): b1 and b2 must both be on ped")
    assert "0.073 m across" in p.reason  # the 5 cm square grown by R4's 1 mm: 0.07 * sqrt(2) + 2 mm


def test_four_10cm_cubes_on_a_7cm_pedestal_are_proven_by_area():
    # any two fit (the pedestal is 10.5 cm across, more than the 9.9 cm two centres need): only the area bound proves it
    _, p = _plan((0.072, 0.072), [0.1] * 4)
    assert p.status is Status.INFEASIBLE, p.reason
    assert p.reason.startswith("proof (packing): b1, b2, b3, b4 must all be on ped")
    assert "disjoint disks" in p.reason


@pytest.mark.parametrize(
    "pedestal, cubes",
    [((0.1, 0.1), [0.04, 0.04]), ((0.05, 0.05), [0.1]), ((0.2, 0.1), [0.1, 0.1])],
    ids=["two-small-cubes", "one-big-cube", "two-side-by-side"],
)
def test_the_same_objects_where_they_fit_are_solved(pedestal, cubes):
    g, p = _plan(pedestal, cubes)
    assert p.status is Status.SOLVED, p.reason
    assert check_scene(p.goal_scene) == []
    assert all(p.goal_scene.parent[f"b{k + 1}"] == "ped" for k in range(len(cubes)))


def test_a_heavy_counterweight_keeps_it_from_being_proven_a_light_one_does_not():
    # a movable that could stand on a cube shifts its stack's centre of mass: a heavy one far enough
    # (the cube could overhang with the weight over the pedestal), a light one too little
    def weight(kg):
        box = {"type": "box", "size": [0.05, 0.05, 0.05]}
        return [{"id": "w", "mass": kg, "pose": {"xyz": [0.3, 0.3, 0.425]}, "geometry": [box]}]

    _, p = _plan((0.05, 0.05), [0.1, 0.1], extra=weight(2.0), time_limit=3)
    assert not (p.reason or "").startswith("proof (packing)"), p.reason
    _, p = _plan((0.05, 0.05), [0.1, 0.1], extra=weight(0.05), time_limit=30)
    assert p.status is Status.INFEASIBLE, p.reason
    assert p.reason.startswith("proof (packing): b1 and b2 must both be on ped")


def test_the_inscribed_radius_is_that_of_the_largest_ball_about_the_centre_of_mass():
    box = ObjectNode("b", "b", (P.box([0.1, 0.2, 0.3]),))
    assert _inscribed_radius(box) == pytest.approx(0.05)
    off = ObjectNode("b", "b", (P.box([0.1, 0.2, 0.3]),), com=np.array([0.03, 0.0, 0.0]))
    assert _inscribed_radius(off) == pytest.approx(0.02)
    outside = ObjectNode("b", "b", (P.box([0.1, 0.1, 0.1], tf.translation([0.2, 0, 0])),))
    assert _inscribed_radius(outside) == 0.0


def _standing(rng, n):
    """A valid scene where ``n`` random boxes and cylinders already stand on a random pedestal (overhangs allowed)."""
    sx, sy = rng.uniform(0.03, 0.3, 2)
    objects = []
    for k in range(n):
        if rng.random() < 0.5:
            a, b, c = rng.uniform(0.02, 0.2, 3)
            geo, h = {"type": "box", "size": [a, b, c]}, c
        else:
            r, h = rng.uniform(0.01, 0.1), rng.uniform(0.02, 0.2)
            geo = {"type": "cylinder", "radius": r, "height": h}
        x, y = rng.uniform(-sx / 2, sx / 2), rng.uniform(-sy / 2, sy / 2)
        yaw = rng.uniform(0, 2 * np.pi)
        quat = [0, 0, float(np.sin(yaw / 2)), float(np.cos(yaw / 2))]
        objects.append({"id": f"b{k + 1}", "pose": {"xyz": [0.5 + x, y, 0.5 + h / 2], "quat": quat}, "geometry": [geo]})
    g = _scene((sx, sy), [], objects)
    return g if check_scene(g) == [] else None


def test_no_packing_proof_where_the_goal_already_holds():
    from cgplus.goal.feasibility import _packing_reason
    from cgplus.goal.problem import SynthesisProblem

    rng, seen = np.random.default_rng(7), 0
    for _ in range(200):
        n = int(rng.integers(2, 6))
        g = _standing(rng, n)
        if g is None:
            continue
        seen += 1
        goal = _goal(g, [f"b{k + 1}" for k in range(n)])
        assert _packing_reason(SynthesisProblem.build(g, goal)) is None
    assert seen >= 10


def test_no_packing_proof_for_cylinders_touching_across_the_diagonal():
    """The tightest case the bound meets: two tall cylinders whose inscribed balls almost span the diagonal."""
    from cgplus.goal.feasibility import _inscribed_radius, _packing_reason
    from cgplus.goal.problem import SynthesisProblem

    rng, tightest = np.random.default_rng(3), 0.0
    for _ in range(30):
        s = rng.uniform(0.03, 0.2)
        c = s / 2 * rng.uniform(0.9, 1.0)
        R = c * np.sqrt(2) - rng.uniform(0.0002, 0.001)
        h = rng.uniform(2 * R, 4 * R)
        objs = [
            {
                "id": f"b{k + 1}",
                "pose": {"xyz": [0.5 + sg * c, sg * c, 0.5 + h / 2]},
                "geometry": [{"type": "cylinder", "radius": R, "height": h}],
            }
            for k, sg in enumerate((1, -1))
        ]
        g = _scene((s, s), [], objs)
        assert check_scene(g) == []
        assert _packing_reason(SynthesisProblem.build(g, _goal(g, ["b1", "b2"]))) is None
        tightest = max(tightest, 2 * _inscribed_radius(g.nodes["b1"]) / (s * np.sqrt(2)))
    assert tightest > 0.98


@pytest.mark.parametrize("kg", [10.0, 1.0])
def test_no_packing_proof_where_counterweights_hold_overhanging_cubes(kg):
    """Valid by construction: each 10 cm cube has its own centre of mass off the 5 cm pedestal, a weight on it holds it."""
    from cgplus.goal.feasibility import _packing_reason
    from cgplus.goal.problem import SynthesisProblem

    objs = []
    for k, sg in enumerate((-1, 1)):
        cube, small = {"type": "box", "size": [0.1, 0.1, 0.1]}, {"type": "box", "size": [0.02, 0.02, 0.02]}
        objs.append({"id": f"b{k + 1}", "pose": {"xyz": [0.5 + sg * 0.0505, 0, 0.55]}, "geometry": [cube]})
        objs.append({"id": f"w{k + 1}", "mass": kg, "pose": {"xyz": [0.5 + sg * 0.011, 0, 0.61]}, "geometry": [small]})
    g = _scene((0.05, 0.05), [], objs)
    assert check_scene(g) == []
    assert _packing_reason(SynthesisProblem.build(g, _goal(g, ["b1", "b2"]))) is None
