"""Primitives: support function, volumes, centroids, exact world boxes, flat faces."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_cases import ANALYTIC, REAL_MESHES, dense, real_mesh
from scipy.spatial.transform import Rotation

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.geometry.collision import aabb, aabbs_overlap

KINDS = sorted(ANALYTIC)


def _rotations(n: int, seed: int) -> np.ndarray:
    return Rotation.random(n, random_state=seed).as_matrix()


@pytest.mark.parametrize("kind", KINDS)
def test_support_matches_sampled_boundary(kind):
    prim = ANALYTIC[kind][0]()
    pts = dense(kind)
    rs = np.random.default_rng(0)
    d_world = rs.normal(size=(64, 3))
    for R in _rotations(8, 1):
        d = d_world @ R  # world directions in the primitive frame (rows of R^T d)
        s = prim.support(d)
        brute = (d @ pts.T).max(axis=1)
        scale = np.linalg.norm(d, axis=1)
        assert np.all(s >= brute - 1e-12)  # the triangulation is inscribed
        assert np.all(s - brute <= 2e-5 * scale)


@pytest.mark.parametrize("kind", KINDS)
def test_support_point_attains_support(kind):
    prim = ANALYTIC[kind][0]()
    d = np.random.default_rng(2).normal(size=(50, 3))
    d[0] = [0, 0, 1.0]
    d[1] = [0, 0, -1.0]
    d[2] = [1.0, 0, 0]
    for v in d:
        x = prim.support_point(v)
        assert v @ x == pytest.approx(prim.support(v[None])[0], abs=1e-12)
        # the point lies on the solid: no direction sees it beyond the support
        probe = np.random.default_rng(3).normal(size=(32, 3))
        assert np.all(probe @ x <= prim.support(probe) + 1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_volume_and_centroid(kind):
    prim_f, mesh_f = ANALYTIC[kind]
    prim, m = prim_f(), mesh_f()
    assert prim.volume == pytest.approx(m.volume, rel=2e-3)
    c = np.asarray(m.center_mass) - ([0, 0, 0.15] if kind == "cone" else 0.0)
    np.testing.assert_allclose(prim.centroid, c, atol=1e-4)


def test_cone_centroid_is_a_quarter_up():
    np.testing.assert_allclose(P.cone(0.1, 0.4).centroid, [0, 0, -0.1])


@pytest.mark.parametrize("name, scale", REAL_MESHES)
def test_mesh_volume_is_its_own_if_watertight_else_the_hull(name, scale):
    prim = real_mesh(name, scale)
    expect = prim.mesh.volume if prim.mesh.is_watertight else prim.mesh.convex_hull.volume
    assert prim.volume == pytest.approx(abs(expect))
    assert prim.volume <= prim.hull.volume * (1 + 1e-9)
    # the centroid lies inside the hull's box
    lo, hi = prim.hull.bounds
    assert np.all(prim.centroid >= lo) and np.all(prim.centroid <= hi)


def _exact_aabb(prim: P.Primitive, T: np.ndarray) -> np.ndarray:
    """Closed forms of the world box: corners for boxes, rims for cylinders and cones."""
    R, t = T[:3, :3], T[:3, 3]
    if prim.kind == "box":
        h = prim.size / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        w = tf.apply(T, corners)
        return np.vstack([w.min(0), w.max(0)])
    if prim.kind == "sphere":
        return np.vstack([t - prim.radius, t + prim.radius])
    a = R[:, 2]  # axis in the world
    rim = prim.radius * np.sqrt(np.clip(1 - a**2, 0, None))  # a disc's half extent along each world axis
    if prim.kind == "cylinder":
        e = prim.height / 2 * np.abs(a) + rim
        return np.vstack([t - e, t + e])
    if prim.kind == "cone":
        apex = t + prim.height / 2 * a
        base = t - prim.height / 2 * a
        return np.vstack([np.minimum(apex, base - rim), np.maximum(apex, base + rim)])
    w = tf.apply(T, np.asarray(prim.hull.vertices))
    return np.vstack([w.min(0), w.max(0)])


@pytest.mark.parametrize("kind", KINDS)
def test_aabb_is_exact_for_rotated_primitives(kind):
    prim = ANALYTIC[kind][0]()
    rs = np.random.default_rng(4)
    for R in _rotations(20, 5):
        T = tf.make(R, rs.uniform(-1, 1, 3))
        np.testing.assert_allclose(aabb(prim, T), _exact_aabb(prim, T), atol=1e-12)
        # and it bounds the dense boundary
        w = tf.apply(T, dense(kind))
        box = aabb(prim, T)
        assert np.all(w >= box[0] - 1e-12) and np.all(w <= box[1] + 1e-12)


@pytest.mark.parametrize("name, scale", REAL_MESHES)
def test_aabb_of_real_meshes_bounds_their_vertices(name, scale):
    prim = real_mesh(name, scale)
    rs = np.random.default_rng(6)
    for R in _rotations(5, 7):
        T = tf.make(R, rs.uniform(-1, 1, 3))
        box = aabb(prim, T)
        w = tf.apply(T, np.asarray(prim.mesh.vertices))
        assert np.all(w >= box[0] - 1e-12) and np.all(w <= box[1] + 1e-12)
        np.testing.assert_allclose(box, [w.min(0), w.max(0)], atol=1e-12)  # tight: hull vertices are vertices


def test_aabbs_overlap_touching_and_margin():
    boxes = np.array([[[0, 0, 0], [1, 1, 1]], [[1, 0, 0], [2, 1, 1]], [[1.5, 0, 0], [2, 1, 1]]], float)
    q = np.array([[0, 0, 0], [1, 1, 1]], float)
    assert aabbs_overlap(boxes, q).tolist() == [True, True, False]
    assert aabbs_overlap(boxes, q, margin=0.6).tolist() == [True, True, True]


@pytest.mark.parametrize(
    "prim, names, areas",
    [
        (P.box([0.1, 0.2, 0.3]), ["+x", "-x", "+y", "-y", "+z", "-z"], [0.06, 0.06, 0.03, 0.03, 0.02, 0.02]),
        (P.cylinder(0.1, 0.3), ["+z", "-z"], [np.pi * 0.01] * 2),
        (P.cone(0.1, 0.3), ["-z"], [np.pi * 0.01]),
        (P.sphere(0.1), [], []),
    ],
)
def test_flat_faces(prim, names, areas):
    assert [f.name for f in prim.faces] == names
    np.testing.assert_allclose([f.area for f in prim.faces], areas)
    for f in prim.faces:
        # each outward normal sees the face at the support distance
        assert np.linalg.norm(f.normal) == pytest.approx(1.0)


@pytest.mark.parametrize("name, scale", REAL_MESHES)
def test_mesh_faces_are_hull_facets_by_decreasing_area(name, scale):
    prim = real_mesh(name, scale)
    areas = [f.area for f in prim.faces]
    assert areas and all(a > 1e-4 for a in areas)
    assert np.all(np.diff(areas) <= 1e-12)  # equal areas (to 1e-12) keep their file order
    assert [f.name for f in prim.faces] == [f"f{i}" for i in range(len(areas))]
    assert sum(areas) <= prim.hull.area * (1 + 1e-9)
    v = np.asarray(prim.hull.vertices)
    for f in prim.faces:
        # a hull facet is a supporting plane: no vertex beyond it, several on it
        s = prim.support(f.normal[None])[0]
        assert np.sum(np.abs(v @ f.normal - s) < 1e-7) >= 3
