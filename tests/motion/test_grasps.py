"""Grasps from the real geometry: widths as M4 measures them, every family, the cheap tests before IK."""

from __future__ import annotations

import numpy as np
import pytest
from motion_scenes import table_scene

from cgplus.geometry import transforms as tf
from cgplus.io import load_scene
from cgplus.motion.grasps import (
    Boxes,
    candidate_grasps,
    extent,
    hand_cost,
    narrowest,
    order,
    overlap,
    primitive_boxes,
)
from cgplus.rules.motion import _extent as m4_extent


def _node(geometry: list[dict]):
    doc = table_scene(
        {
            "id": "a",
            "parent": "table",
            "surface": "top",
            "pose": {"xyz": [0.4, 0.0, 0.5]},
            "geometry": geometry,
            "surfaces": [],
        }
    )
    return load_scene(doc).nodes["a"]


TURNED_POST = [{"type": "box", "size": [0.055, 0.055, 0.12], "pose": {"xyz": [0, 0, 0], "rpy": [0, 0, np.pi / 4]}}]
TIN = [{"type": "cylinder", "radius": 0.038, "height": 0.09}]
LYING = [{"type": "cylinder", "radius": 0.025, "height": 0.1, "pose": {"xyz": [0, 0, 0], "rpy": [0, np.pi / 2, 0]}}]
MUG = [
    {"type": "cylinder", "radius": 0.03, "height": 0.09},
    {"type": "box", "size": [0.03, 0.01, 0.05], "pose": {"xyz": [0.045, 0, 0]}},
]


def test_a_turned_post_is_as_wide_as_its_box_not_its_frame():
    """A 55 mm post whose box is turned 45 degrees in its frame: 55 mm between the fingers, 78 across its frame."""
    node = _node(TURNED_POST)
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    assert min(g.width for g in gs) == pytest.approx(0.055, abs=1e-9)
    lo, hi = node.local_aabb()
    assert hi[0] - lo[0] == pytest.approx(0.055 * np.sqrt(2), abs=1e-6)
    # with a 60 mm gripper only the box's own faces fit
    narrow = candidate_grasps(node, max_width=0.06, depth=0.11)
    assert narrow and {g.family.split(":")[0] for g in narrow} <= {"p0", "frame"}
    assert narrowest(node) == pytest.approx(0.055, abs=1e-9)


@pytest.mark.parametrize("geometry", [TURNED_POST, TIN, LYING, MUG], ids=["turned-post", "tin", "lying", "mug"])
def test_every_width_is_the_extent_rule_m4_measures(geometry):
    node = _node(geometry)
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    assert gs
    for g in gs:
        assert g.width <= 0.08 + 1e-9
        assert g.width == pytest.approx(m4_extent(node, g.pose, np.array([0.0, 1.0, 0.0])), abs=1e-9)


def test_a_tin_near_the_gripper_width_fits_and_opens_fully():
    """76 mm for an 80 mm gripper: taken (motion.md allows extent <= max_width), the fingers open all the way."""
    node = _node(TIN)
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    side = [g for g in gs if g.family.endswith("side")]
    assert side and all(g.width == pytest.approx(0.076) for g in side)
    assert all(g.opening(0.08, 0.01) == pytest.approx(0.08) for g in side)
    assert candidate_grasps(node, max_width=0.075, depth=0.11) == [] or all(
        g.width <= 0.075 for g in candidate_grasps(node, max_width=0.075, depth=0.11)
    )


def test_cylinder_has_side_and_cap_grasps_and_a_lying_one_is_taken_across():
    fam = {g.family for g in candidate_grasps(_node(TIN), max_width=0.08, depth=0.11)}
    assert {"p0:side", "p0:cap+z", "p0:cap-z"} <= fam
    lying = candidate_grasps(_node(LYING), max_width=0.08, depth=0.11)
    # from above, across the lying can's diameter: 50 mm
    down = [g for g in lying if g.approach @ [0, 0, -1] > 0.99]
    assert down and min(g.width for g in down) == pytest.approx(0.05, abs=1e-9)


def test_a_mesh_gets_antipodal_facet_grasps(tmp_path):
    import trimesh

    # a hexagonal prism 50 mm across its flats: three antipodal pairs of sides, at most one along its oriented box
    r = 0.025 / np.cos(np.pi / 6)
    verts = [[r * np.cos(k * np.pi / 3), r * np.sin(k * np.pi / 3), z] for k in range(6) for z in (-0.04, 0.04)]
    trimesh.convex.convex_hull(np.array(verts)).export(tmp_path / "prism.stl")
    doc = table_scene(
        {
            "id": "a",
            "parent": "table",
            "surface": "top",
            "pose": {"xyz": [0.4, 0.0, 0.44]},
            "geometry": [{"type": "mesh", "path": "prism.stl"}],
            "surfaces": [],
        }
    )
    node = load_scene(doc, base_dir=tmp_path).nodes["a"]
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    fams = {g.family for g in gs}
    assert any(":f" in f for f in fams), fams
    assert any(":obb:" in f for f in fams)
    flats = [g for g in gs if ":f" in g.family and abs(g.approach[2]) < 1e-6]
    assert flats and min(g.width for g in flats) == pytest.approx(0.05, abs=1e-6)
    for g in gs:
        assert g.width == pytest.approx(m4_extent(node, g.pose, np.array([0.0, 1.0, 0.0])), abs=1e-9)


def test_too_wide_everywhere_has_no_grasp():
    node = _node([{"type": "box", "size": [0.09, 0.09, 0.09]}])
    assert candidate_grasps(node, max_width=0.08, depth=0.11) == []
    assert narrowest(node) == pytest.approx(0.09)


def test_extent_is_exact_for_a_turned_box():
    node = _node(TURNED_POST)
    lo, hi = extent(node, np.array([1.0, 0.0, 0.0]))
    assert hi - lo == pytest.approx(0.055 * np.sqrt(2))


def test_overlap_of_boxes_by_separating_axes():
    a = Boxes(np.zeros((1, 3)), np.eye(3)[None], np.full((1, 3), 0.5))
    R = tf.from_rpy([0, 0, 0], [0, 0, np.pi / 4])[:3, :3]
    b = Boxes(
        np.array([[1.2, 0, 0], [2.0, 0, 0], [0.9, 0.0, 0.0]]), np.array([R, np.eye(3), np.eye(3)]), np.full((3, 3), 0.5)
    )
    d = overlap(a, b)[0]
    assert d[0] == pytest.approx(0.5 + 0.5 * np.sqrt(2) - 1.2)  # a corner of the turned box reaches in
    assert d[1] == 0.0
    assert d[2] == pytest.approx(0.1)


def test_the_cheap_tests_put_top_down_first_into_an_open_tray_and_side_first_under_a_roof():
    """The hand's boxes against the neighbours: a roof just above the object rules out coming from above."""
    node = _node([{"type": "box", "size": [0.04, 0.04, 0.12]}])
    gs = candidate_grasps(node, max_width=0.08, depth=0.11)
    T = tf.translation([0.4, 0.0, 0.56])  # on a floor whose top is at 0.5
    hand = Boxes(
        np.array([[0.0, 0.0, 0.03], [0.0, 0.05, 0.085], [0.0, -0.05, 0.085]]),
        np.repeat(np.eye(3)[None], 3, axis=0),
        np.array([[0.03, 0.1, 0.03], [0.01, 0.01, 0.025], [0.01, 0.01, 0.025]]),
    )
    floor = Boxes(np.array([[0.4, 0.0, 0.49]]), np.eye(3)[None], np.array([[0.3, 0.3, 0.01]]))
    open_top = order(gs, T, [T], hand_cost(gs, T, hand, floor, 0.08, 0.08), None)
    assert open_top[0].approach @ [0, 0, -1] > 0.99
    roof = Boxes(
        np.array([[0.4, 0.0, 0.49], [0.4, 0.0, 0.64]]),
        np.repeat(np.eye(3)[None], 2, axis=0),
        np.array([[0.3, 0.3, 0.01]] * 2),
    )
    under = order(gs, T, [T], hand_cost(gs, T, hand, roof, 0.08, 0.08), None)
    assert abs(under[0].approach @ [0, 0, 1]) < 0.1  # from the side
    assert len(under) == len(open_top)  # ranked, none dropped


def test_primitive_boxes_cover_their_primitives():
    node = _node(MUG)
    F = np.array([tf.translation([0.1, 0.2, 0.3]) @ p.frame for p in node.primitives])
    b = primitive_boxes(node.primitives, F)
    assert len(b) == 2
    assert np.allclose(b.half[0], [0.03, 0.03, 0.045])
