"""The numpy rotation conversions of geometry.transforms against SciPy's (the reference)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cgplus.geometry import transforms as tf


@pytest.fixture(scope="module")
def rotations():
    # random rotations plus the cases Shepperd's method branches on: near-identity, half turns about each axis
    R = list(Rotation.random(200, random_state=7).as_matrix())
    R += [np.eye(3)] + [Rotation.from_rotvec(np.pi * a).as_matrix() for a in np.eye(3)]
    R += [Rotation.from_rotvec((np.pi - 1e-9) * np.array([1.0, 1.0, 0.0]) / np.sqrt(2)).as_matrix()]
    return R


def test_quat_matches_scipy(rotations):
    for R in rotations:
        q = tf.matrix_to_quat(R)
        ref = Rotation.from_matrix(R).as_quat()
        ref = -ref if ref[3] < 0 else ref
        assert q[3] >= 0
        assert np.allclose(tf.quat_to_matrix(q), R, atol=1e-9)
        # q and -q are the same rotation; with qw >= 0 they differ only when qw == 0
        assert np.allclose(q, ref, atol=1e-9) or np.allclose(q, -ref, atol=1e-9)


def test_quat_to_matrix_normalises():
    q = np.array([0.1, -0.4, 0.3, 0.8])
    assert np.allclose(tf.quat_to_matrix(3.0 * q), Rotation.from_quat(q).as_matrix())


def test_rpy_matches_scipy():
    r = np.random.default_rng(3)
    for rpy in r.uniform(-np.pi, np.pi, (100, 3)):
        assert np.allclose(tf.rpy_to_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)
    T = tf.from_rpy([1, 2, 3], [0.1, 0.2, 0.3])
    assert np.allclose(T[:3, 3], [1, 2, 3])


def test_axis_angle_matches_scipy():
    r = np.random.default_rng(4)
    for _ in range(50):
        a = r.normal(size=3)
        t = r.uniform(-4, 4)
        ref = Rotation.from_rotvec(t * a / np.linalg.norm(a)).as_matrix()
        assert np.allclose(tf.axis_angle_to_matrix(a, t), ref, atol=1e-12)


def test_rotation_between_opposite():
    for a in (np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.array([0.3, -0.2, 0.9])):
        R = tf.rotation_between(a, -a)
        assert np.allclose(R @ (a / np.linalg.norm(a)), -a / np.linalg.norm(a))
        assert np.allclose(R @ R.T, np.eye(3))
