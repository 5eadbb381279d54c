"""Resting faces: which ways an object stands, its height, and that each rest is stable."""

from __future__ import annotations

import numpy as np
import pytest
from graph_scenes import REAL_MESHES, com_of, node, real_mesh
from shapely.geometry import MultiPoint, Point

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph.resting import contact_points, rest_transform, resting_faces
from cgplus.tolerances import TOL


def _faces(prims):
    prims = tuple(prims)
    return resting_faces(prims, com_of(prims))


def _lowest(prims, T) -> float:
    return min(
        float(-p.support(-((T @ p.frame)[:3, :3].T @ [0, 0, 1.0])[None])[0] + (T @ p.frame)[2, 3]) for p in prims
    )


@pytest.mark.parametrize(
    "prim, names",
    [
        (P.box([0.1, 0.2, 0.3]), {"0:-z", "0:+z", "0:+x", "0:-x", "0:+y", "0:-y"}),
        (P.cylinder(0.05, 0.2), {"0:-z", "0:+z", "0:side0"}),
        (P.cylinder(0.2, 0.03), {"0:-z", "0:+z", "0:side0"}),
        (P.cone(0.1, 0.2), {"0:-z"}),
        (P.sphere(0.1), set()),
    ],
)
def test_resting_faces_of_single_primitives(prim, names):
    faces = _faces([prim])
    assert {f.name for f in faces} == names
    if faces:
        assert faces[0].upright and faces[0].name == "0:-z"


@pytest.mark.parametrize("size", [[0.1, 0.2, 0.3], [0.3, 0.05, 0.2], [0.04, 0.04, 0.5]])
def test_box_heights_per_face(size):
    faces = {f.name[2:]: f for f in _faces([P.box(size)])}
    for axis, k in (("x", 0), ("y", 1), ("z", 2)):
        for sign in "+-":
            assert faces[sign + axis].height == pytest.approx(size[k])
    lying = min(faces.values(), key=lambda f: f.height)
    assert lying.height == pytest.approx(min(size))  # on its side a box stands as high as its smaller side


def test_lying_cylinder_height_is_its_diameter():
    (side,) = [f for f in _faces([P.cylinder(0.05, 0.3)]) if "side" in f.name]
    assert side.height == pytest.approx(0.1)
    assert abs(side.down[2]) < 1e-12  # perpendicular to the axis


@pytest.mark.parametrize("prim", [P.box([0.1, 0.2, 0.3]), P.cylinder(0.05, 0.2), P.cone(0.1, 0.2)])
def test_rest_transform_sends_down_to_minus_z_and_the_lowest_point_to_zero(prim):
    for f in _faces([prim]):
        np.testing.assert_allclose(f.rest[:3, :3] @ f.down, [0, 0, -1], atol=1e-12)
        assert _lowest([prim], f.rest) == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(f.rest[:3, :3] @ f.rest[:3, :3].T, np.eye(3), atol=1e-12)


def test_box_footprint_is_the_face_buffered():
    faces = {f.name: f for f in _faces([P.box([0.1, 0.2, 0.3])])}
    assert faces["0:-z"].footprint.area == pytest.approx(0.02, rel=0.05)
    b = TOL.footprint_buffer
    assert faces["0:-z"].footprint.buffer(-b * 0.99).area == pytest.approx(0.02, rel=0.01)


def test_top_heavy_overhang_does_not_stand_on_its_small_base():
    base = P.box([0.1, 0.1, 0.1])
    arm = P.box([0.6, 0.1, 0.05], tf.translation([0.3, 0.0, 0.075]))  # centre of mass far beyond the base
    faces = {f.name for f in _faces([base, arm])}
    assert "0:-z" not in faces
    assert "1:+z" in faces  # upside down it lies on the arm's top face... with the base in the air
    # a light arm keeps it standing
    small = P.box([0.12, 0.02, 0.02], tf.translation([0.05, 0.0, 0.06]))
    assert "0:-z" in {f.name for f in _faces([base, small])}


def test_composite_rest_touches_with_the_named_primitive():
    prims = (P.box([0.2, 0.2, 0.02]), P.cylinder(0.02, 0.3, tf.translation([0, 0, 0.16])))  # a stand with a pole
    faces = _faces(prims)
    assert faces[0].name == "0:-z" and faces[0].height == pytest.approx(0.32)


def test_rest_transform_reports_extents():
    T, low, high = rest_transform((P.box([0.1, 0.2, 0.3]),), np.array([0, 0, -1.0]))
    assert (low, high) == (pytest.approx(0.15), pytest.approx(0.15))
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.15])


def test_contact_points_of_a_box_on_a_plane():
    pts = contact_points((P.box([0.1, 0.2, 0.3]),), tf.translation([0, 0, 0.15]))
    assert len(pts) >= 4 and np.allclose(pts[:, 2], 0)
    assert MultiPoint(pts[:, :2]).convex_hull.area == pytest.approx(0.02)
    assert len(contact_points((P.box([0.1, 0.2, 0.3]),), tf.translation([0, 0, 0.16]))) == 0


@pytest.mark.parametrize("name, scale", REAL_MESHES)
def test_real_mesh_rests_are_stable(name, scale):
    prim = real_mesh(name, scale)
    obj = node("thing", [prim])
    faces = obj.resting_faces
    assert faces, name
    verts = np.asarray(prim.hull.vertices)
    for f in faces:
        np.testing.assert_allclose(f.rest[:3, :3] @ f.down, [0, 0, -1], atol=1e-9)
        w = tf.apply(f.rest, verts)
        assert w[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # lowest point on the plane
        assert w[:, 2].max() == pytest.approx(f.height, abs=1e-9)
        c = tf.apply(f.rest, obj.com[None])[0]
        assert f.footprint.contains(Point(c[0], c[1]))  # centre of mass over the footprint: it stays
        # the footprint is the hull of the points within 2 mm of the plane, buffered
        touching = w[w[:, 2] <= TOL.contact]
        assert MultiPoint(touching[:, :2]).convex_hull.buffer(TOL.footprint_buffer).area <= f.footprint.area * 1.01
        # it rests on a face, not on an edge or a point: its footprint has area beyond the buffer
        assert f.footprint.buffer(-TOL.footprint_buffer).area > 0
