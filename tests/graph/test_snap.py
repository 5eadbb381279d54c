"""Snapping perception-grade scenes onto their supports (``cgplus infer --snap``)."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.examples import get_example
from cgplus.examples.noise import perception_noise
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT
from cgplus.graph.snap import infer_scene, snap_scene
from cgplus.io import load_scene, scene_to_doc
from cgplus.rules import check_scene

TOL_SNAP = 0.005

SCENES = [
    ("wardrobe", None, 0),
    ("two-boxes-cabinet", None, 0),
    ("motivation", None, 0),
    ("four-objects", None, 0),
    ("stacking", 6, 3),
    *[("random", n, s) for n, s in ((4, 0), (6, 1), (8, 2), (10, 3), (12, 4))],
]


def _tree(g):
    return {o: (g.parent[o], g.surface[o]) for o in g.nodes}


@pytest.mark.parametrize(("name", "n", "seed"), SCENES)
@pytest.mark.parametrize("noise", [0, 1])
def test_noisy_scene_snaps_to_the_clean_tree(name, n, seed, noise):
    clean = load_scene(get_example(name, n=n, seed=seed)[0])
    assert check_scene(clean) == []
    noisy = load_scene(perception_noise(scene_to_doc(clean), seed=100 * seed + noise))
    assert check_scene(noisy), "the noise must break the scene, or the test proves nothing"
    report = snap_scene(noisy, TOL_SNAP)
    assert check_scene(report.scene) == []
    assert _tree(report.scene) == _tree(clean)
    assert report.unassigned == [] and report.unresolved == []
    # every object moved, and each move is reported within the tolerances
    assert {c.object for c in report.corrections} == set(clean.nodes)
    for c in report.corrections:
        assert abs(c.lift) <= TOL_SNAP + 1e-9 and c.push <= TOL_SNAP + 1e-9
        assert np.degrees(c.tilt) == pytest.approx(0.5, abs=0.05)


def test_snapping_is_deterministic_and_keeps_a_valid_scene():
    clean = load_scene(get_example("wardrobe")[0])
    again = snap_scene(clean, TOL_SNAP)
    assert again.corrections == [] and _tree(again.scene) == _tree(clean)
    noisy = load_scene(perception_noise(scene_to_doc(clean), seed=7))
    a, b = snap_scene(noisy, TOL_SNAP), snap_scene(noisy, TOL_SNAP)
    assert a.lines() == b.lines()
    assert all(np.array_equal(a.scene.pose[o], b.scene.pose[o]) for o in clean.nodes)


def _table(z_top=0.75):
    return {
        "id": "table",
        "movable": False,
        "pose": {"xyz": [0, 0, z_top / 2]},
        "geometry": [{"type": "box", "size": [1.2, 0.8, z_top]}],
    }


def _box(oid, xyz, size=(0.1, 0.1, 0.1), rpy=(0, 0, 0)):
    return {"id": oid, "pose": {"xyz": list(xyz), "rpy": list(rpy)}, "geometry": [{"type": "box", "size": list(size)}]}


def _doc(*objects):
    return {"format": "cgplus-scene/1", "objects": list(objects)}


def test_floating_object_names_its_nearest_surface_and_gap():
    g = load_scene(_doc(_table(), _box("box", (0.1, 0, 0.8025))))
    assert g.parent["box"] == ROOT  # plain inference: 2.5 mm is beyond its 2 mm
    plain = infer_scene(g)
    assert [(u.object, u.parent, u.surface) for u in plain.unassigned] == [("box", "table", "0:+z")]
    assert plain.unassigned[0].gap == pytest.approx(0.0025)
    assert "table:0:+z" in str(plain.unassigned[0]) and "2.5 mm above" in str(plain.unassigned[0])
    tight = snap_scene(g, 0.002)
    assert [u.object for u in tight.unassigned] == ["box"] and "2.5 mm" in str(tight.unassigned[0])
    snapped = snap_scene(g, TOL_SNAP)
    assert snapped.scene.parent["box"] == "table" and check_scene(snapped.scene) == []
    (c,) = [c for c in snapped.corrections if c.object == "box"]
    assert c.lift == pytest.approx(-0.0025) and c.was == "scene:ground"
    assert "lowered 2.5 mm" in str(c)


def test_tilt_is_levelled_about_the_centre_of_mass():
    g = load_scene(_doc(_table(), _box("box", (0.1, 0.2, 0.801), rpy=(0.0, np.radians(0.5), 0.3))))
    r = snap_scene(g, TOL_SNAP)
    T = r.scene.pose["box"]
    assert tf.angle_between(T[:3, 2], [0, 0, 1]) < 1e-9
    assert T[:3, 3] == pytest.approx([0.1, 0.2, 0.8], abs=1e-6)
    assert tf.planar_of(T)[2] == pytest.approx(0.3, abs=1e-6)  # the yaw stays as seen
    (c,) = [c for c in r.corrections if c.object == "box"]
    assert np.degrees(c.tilt) == pytest.approx(0.5, abs=1e-6)


def test_a_large_tilt_is_not_levelled_and_is_reported():
    g = load_scene(_doc(_table(), _box("box", (0.1, 0.2, 0.806), rpy=(0.0, np.radians(6.0), 0.0))))
    r = snap_scene(g, 0.01)
    assert any("tilted more than" in line for line in r.unresolved) or r.unassigned


def test_sideways_penetration_is_pushed_out():
    g = load_scene(_doc(_table(), _box("a", (0.0, 0, 0.8)), _box("b", (0.097, 0, 0.8))))
    assert check_scene(g)  # 3 mm of overlap
    r = snap_scene(g, TOL_SNAP)
    assert check_scene(r.scene) == []
    (c,) = [c for c in r.corrections if c.object in ("a", "b")]
    assert c.push == pytest.approx(0.003, abs=3e-4)
    assert "pushed 3.1 mm" in str(c)  # out, plus 0.1 mm of clearance


def test_penetration_deeper_than_the_tolerance_is_left_and_reported():
    g = load_scene(_doc(_table(), _box("a", (0.0, 0, 0.8)), _box("b", (0.09, 0, 0.8))))
    r = snap_scene(g, 0.005)
    assert any("more than the snapping tolerance" in line for line in r.unresolved)
    assert check_scene(r.scene)


def test_sunk_into_a_thin_plate_means_on_the_plate():
    plate = {
        "id": "plate",
        "pose": {"xyz": [0, 0, 0.7525]},
        "geometry": [{"type": "cylinder", "radius": 0.12, "height": 0.005}],
    }
    cup = {
        "id": "cup",
        "pose": {"xyz": [0, 0, 0.752 + 0.05]},
        "geometry": [{"type": "cylinder", "radius": 0.04, "height": 0.1}],
    }
    # the cup's bottom is 3 mm inside the plate and 2 mm above the table's plane
    g = load_scene(_doc(_table(), plate, cup))
    r = snap_scene(g, TOL_SNAP)
    assert r.scene.parent["cup"] == "plate" and check_scene(r.scene) == []


def test_contained_object_is_moved_back_inside_its_box():
    bin_ = {
        "id": "bin",
        "movable": False,
        "pose": {"xyz": [0, 0, 0.8]},
        "geometry": [{"type": "box", "size": [0.3, 0.3, 0.02], "pose": {"xyz": [0, 0, -0.04]}}],
        "surfaces": [
            {"name": "inside", "type": "contain", "box": {"min": [-0.15, -0.15, -0.03], "max": [0.15, 0.15, 0.1]}}
        ],
        "parent": "table",
        "surface": "0:+z",
    }
    bin_["pose"]["xyz"][2] = 0.75 + 0.05
    g = load_scene(_doc(_table(), bin_, _box("box", (0.102, 0, 0.8 - 0.03 + 0.05 + 0.002))))
    r = snap_scene(g, TOL_SNAP)
    assert (r.scene.parent["box"], r.scene.surface["box"]) == ("bin", "inside")
    assert check_scene(r.scene) == []


def test_tolerance_must_be_positive():
    g = load_scene(_doc(_table()))
    with pytest.raises(ValueError, match="tol"):
        snap_scene(g, 0.0)


def test_public_api_infer_and_plan_with_snap():
    import cgplus

    scene_doc, goal_doc = get_example("two-boxes-cabinet")
    clean = load_scene(scene_doc)
    noisy = load_scene(perception_noise(scene_to_doc(clean), seed=11))
    goal = cgplus.load_goal(goal_doc, noisy)
    with pytest.raises(cgplus.InputError, match="violation"):
        cgplus.plan(noisy, goal, seed=0, time_limit=30)
    report = cgplus.infer(noisy, snap=TOL_SNAP)
    assert _tree(report.scene) == _tree(clean)
    plan = cgplus.plan(noisy, goal, seed=0, time_limit=30, snap=TOL_SNAP)
    assert plan.solved and plan.stats["snap"] == report.lines()
    assert cgplus.check(report.scene, plan, goal) == []


@pytest.mark.parametrize("status", ["closed", "opened"])
@pytest.mark.parametrize("kind", ["door", "drawer"])
def test_noisy_articulated_scene_snaps_in_its_closed_configuration(kind, status):
    from cgplus.examples.articulated import door_scene, drawer_scene

    clean = load_scene(door_scene(status=status) if kind == "door" else drawer_scene(status))
    assert check_scene(clean) == []
    for seed in range(2):
        noisy = load_scene(perception_noise(scene_to_doc(clean), seed=seed))
        report = snap_scene(noisy, TOL_SNAP)
        assert check_scene(report.scene) == [] and _tree(report.scene) == _tree(clean)
        assert report.scene.status == clean.status


@pytest.mark.parametrize("name", ["wardrobe", "four-objects"])
def test_noisy_scene_that_keeps_its_parents_snaps_too(name):
    clean = load_scene(get_example(name)[0])
    noisy = load_scene(perception_noise(scene_to_doc(clean), seed=5, keep_supports=True))
    assert _tree(noisy) == _tree(clean) and check_scene(noisy)
    report = snap_scene(noisy, TOL_SNAP)
    assert check_scene(report.scene) == [] and _tree(report.scene) == _tree(clean)
    assert all(c.was is None for c in report.corrections)


def _row_of_three(order: str, overlap: float) -> dict:
    """Three 10 cm boxes side by side on a table, the middle one overlapping both neighbours by ``overlap``."""
    xs = {"a": -0.1 + overlap, "b": 0.0, "c": 0.1 - overlap}
    table = {
        "id": "table", "movable": False, "pose": {"xyz": [0, 0, 0.375]},
        "geometry": [{"type": "box", "size": [1.2, 0.8, 0.75]}],
        "surfaces": [{"name": "top", "type": "support", "z": 0.375,
                      "polygon": [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]}],
    }  # fmt: skip
    boxes = [
        {"id": i, "pose": {"xyz": [xs[i], 0, 0.8]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]}
        for i in order
    ]
    return {"format": "cgplus-scene/1", "objects": [table, *boxes]}


@pytest.mark.parametrize("order", ["abc", "acb", "bac", "cab"])
def test_three_in_a_row_are_pushed_apart_together(order):
    scene = load_scene(_row_of_three(order, 0.002))
    assert check_scene(scene)  # 2 mm into each neighbour: R6
    report = snap_scene(scene, 0.005)
    assert check_scene(report.scene) == [] and report.unresolved == []
    for o in "abc":
        moved = np.linalg.norm(report.scene.pose[o][:3, 3] - scene.pose[o][:3, 3])
        assert moved <= 0.005 + 1e-9  # never beyond the tolerance


def test_what_cannot_be_pushed_apart_within_the_tolerance_is_reported():
    report = snap_scene(load_scene(_row_of_three("acb", 0.012)), 0.005)  # 12 mm into each: too deep for 5 mm
    assert check_scene(report.scene) and report.unresolved
    assert all("more than the snapping tolerance" in u for u in report.unresolved)
