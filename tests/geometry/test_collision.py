"""Signed distance (paper eq. 1): positive apart, zero touching, minus the depth when penetrating."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_cases import REAL_MESHES, real_mesh
from scipy.spatial.transform import Rotation

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.geometry.collision import DistanceQuery

Q = DistanceQuery()


@pytest.mark.parametrize(
    "offset, expect",
    [
        ([0.5, 0, 0], 0.3),
        ([0, 0.3, 0], 0.1),
        ([0.2, 0, 0], 0.0),
        ([0.15, 0, 0], -0.05),
        ([0, 0, 0.12], -0.08),
        ([0.15, 0.18, 0], -0.02),  # the shallower axis decides the depth
    ],
)
def test_boxes(offset, expect):
    a = P.box([0.2, 0.2, 0.2])
    assert Q(a, np.eye(4), a, tf.translation(offset)) == pytest.approx(expect, abs=1e-6)


@pytest.mark.parametrize("d", [0.5, 0.25, 0.2, 0.15, 0.05])
def test_spheres_exact(d):
    a, b = P.sphere(0.12), P.sphere(0.08)
    assert Q(a, np.eye(4), b, tf.translation([0, d, 0])) == pytest.approx(d - 0.2, abs=1e-5)


def test_rotated_box_touching_a_box_on_its_edge():
    a = P.box([0.2, 0.2, 0.2])
    R = Rotation.from_euler("z", 45, degrees=True).as_matrix()
    half_diag = 0.1 * np.sqrt(2)
    for gap in (0.05, 0.0, -0.02):
        T = tf.make(R, [0.1 + half_diag + gap, 0, 0])
        assert Q(a, np.eye(4), a, T) == pytest.approx(gap, abs=1e-6)


PAIRS = [
    (P.box([0.2, 0.1, 0.3]), P.cylinder(0.05, 0.2)),
    (P.cylinder(0.05, 0.2), P.cone(0.1, 0.2)),
    (P.cone(0.1, 0.2), P.sphere(0.05)),
    (P.box([0.1, 0.1, 0.1]), P.sphere(0.1)),
]


@pytest.mark.parametrize("a, b", PAIRS)
def test_signs_along_a_line(a, b):
    """Far apart: positive; at the centres: negative; the sign flips once in between, where coal collides."""
    import coal

    R = Rotation.from_euler("xyz", [0.3, 0.5, 0.7]).as_matrix()
    poses = [tf.make(R, [x, 0.01, 0.02]) for x in np.linspace(0, 1.0, 41)]
    ds = np.array([Q(a, np.eye(4), b, T) for T in poses])
    assert ds[0] < 0 and ds[-1] > 0
    assert np.sum(np.diff(np.sign(ds)) != 0) == 1  # convex shapes: the overlap along a line is an interval
    for d, T in zip(ds, poses):
        if abs(d) < 1e-6:
            continue  # touching: either answer
        hit = coal.collide(
            a.collision_geometry,
            coal.Transform3s(),
            b.collision_geometry,
            coal.Transform3s(T[:3, :3], T[:3, 3]),
            coal.CollisionRequest(),
            coal.CollisionResult(),
        )
        assert (d < 0) == bool(hit)


@pytest.mark.parametrize("i", range(4))
def test_real_meshes_far_touching_inside(i):
    name, scale = REAL_MESHES[i]
    p = real_mesh(name, scale)
    c = p.hull.centroid
    ext = p.hull.extents
    T0 = tf.translation(-c)
    # a copy shifted along x past its width: at least the slab gap apart, at most its extreme points' distance
    ex = np.array([[1.0, 0, 0]])
    w = p.support(ex)[0] + p.support(-ex)[0]
    shift = np.array([w + 0.05, 0, 0])
    far = Q(p, T0, p, tf.translation(-c + shift))
    assert far >= 0.05 - 1e-6
    assert far <= np.linalg.norm(p.support_point(-ex[0]) + shift - p.support_point(ex[0])) + 1e-6
    assert Q(p, T0, p, T0) < -0.5 * min(ext) * 0.5


@pytest.mark.parametrize("seed", range(4))
def test_parallel_cylinders_match_coal(seed):
    import coal

    from cgplus.geometry.collision import _parallel_cylinders

    r = np.random.default_rng(seed)
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    for _ in range(200):
        a = P.cylinder(r.uniform(0.02, 0.2), r.uniform(0.01, 0.2))
        b = P.cylinder(r.uniform(0.02, 0.2), r.uniform(0.01, 0.2))
        Ra = Rotation.random(random_state=int(r.integers(1 << 30))).as_matrix()
        flip = np.diag([1.0, -1.0, -1.0]) if r.random() < 0.3 else np.eye(3)  # antiparallel axes too
        Rb = Ra @ flip @ Rotation.from_euler("z", r.uniform(-3, 3)).as_matrix()
        Ta = tf.make(Ra, r.uniform(-0.2, 0.2, 3))
        Tb = tf.make(Rb, r.uniform(-0.2, 0.2, 3))
        mine = _parallel_cylinders(a, Ta, b, Tb)
        res = coal.DistanceResult()
        ref = coal.distance(
            a.collision_geometry,
            coal.Transform3s(Ta[:3, :3], Ta[:3, 3]),
            b.collision_geometry,
            coal.Transform3s(Tb[:3, :3], Tb[:3, 3]),
            req,
            res,
        )
        assert mine == pytest.approx(ref, abs=2e-5), (mine, ref)
    tilted = tf.make(Rotation.from_euler("x", 0.1).as_matrix())
    assert _parallel_cylinders(a, np.eye(4), b, tilted) is None


@pytest.mark.parametrize("seed", range(4))
def test_cylinder_box_with_parallel_axes_match_coal(seed):
    import coal

    from cgplus.geometry.collision import _cylinder_box

    r = np.random.default_rng(seed)
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    for _ in range(200):
        c = P.cylinder(r.uniform(0.02, 0.2), r.uniform(0.01, 0.2))
        b = P.box(r.uniform(0.02, 0.4, 3))
        Rb = Rotation.random(random_state=int(r.integers(1 << 30))).as_matrix()
        flip = np.diag([1.0, -1.0, -1.0]) if r.random() < 0.3 else np.eye(3)
        Rc = Rb @ flip @ Rotation.from_euler("z", r.uniform(-3, 3)).as_matrix()
        Tb = tf.make(Rb, r.uniform(-0.2, 0.2, 3))
        Tc = tf.make(Rc, r.uniform(-0.2, 0.2, 3))
        mine = _cylinder_box(c, Tc, b, Tb)
        res = coal.DistanceResult()
        ref = coal.distance(
            c.collision_geometry,
            coal.Transform3s(Tc[:3, :3], Tc[:3, 3]),
            b.collision_geometry,
            coal.Transform3s(Tb[:3, :3], Tb[:3, 3]),
            req,
            res,
        )
        assert mine == pytest.approx(ref, abs=2e-5), (mine, ref)
        assert DistanceQuery()(b, Tb, c, Tc) == pytest.approx(ref, abs=2e-5)
