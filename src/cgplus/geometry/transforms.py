"""Rigid transforms as ``(4, 4) float`` matrices, and the pose format of formats.md.

Quaternions are scalar-last ``[qx, qy, qz, qw]`` (SciPy, PyBullet); rpy are
fixed-axis X, Y, Z angles as in URDF.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

IDENTITY = np.eye(4)


def make(rotation: np.ndarray | None = None, translation=None) -> np.ndarray:
    """Build a ``(4, 4)`` transform from a ``(3, 3)`` rotation and a ``(3,)`` translation."""
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    if translation is not None:
        T[:3, 3] = translation
    return T


def translation(xyz) -> np.ndarray:
    """Pure translation by ``xyz`` (3,)."""
    return make(None, xyz)


def from_quat(xyz, quat) -> np.ndarray:
    """Transform from a position and a scalar-last quaternion (normalised here)."""
    return make(Rotation.from_quat(np.asarray(quat, float)).as_matrix(), xyz)


def from_rpy(xyz, rpy) -> np.ndarray:
    """Transform from a position and URDF roll-pitch-yaw (fixed axes X, Y, Z)."""
    return make(Rotation.from_euler("xyz", np.asarray(rpy, float)).as_matrix(), xyz)


def to_quat(T: np.ndarray) -> np.ndarray:
    """Scalar-last unit quaternion ``(4,)`` of the rotation of ``T``, with qw >= 0."""
    q = Rotation.from_matrix(T[:3, :3]).as_quat()
    return -q if q[3] < 0 else q


def planar(x: float, y: float, yaw: float) -> np.ndarray:
    """In-plane placement: rotation ``yaw`` about z, then translation (x, y, 0)."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[0, 0], T[0, 1], T[1, 0], T[1, 1] = c, -s, s, c
    T[0, 3], T[1, 3] = x, y
    return T


def planar_of(T: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`planar` for a transform that is a planar placement."""
    return float(T[0, 3]), float(T[1, 3]), float(np.arctan2(T[1, 0], T[0, 0]))


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform."""
    R = T[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply ``T`` to points ``(n, 3)``; returns ``(n, 3)``."""
    return points @ T[:3, :3].T + T[:3, 3]


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A ``(3, 3)`` rotation taking unit vector ``a`` onto unit vector ``b``."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if c < -1 + 1e-12:
        # opposite: rotate by pi about any axis perpendicular to a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return Rotation.from_rotvec(np.pi * axis).as_matrix()
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Angle in radians between two vectors."""
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def pose_distance(A: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    """Translation (m) and rotation (rad) distance between two transforms."""
    dt = float(np.linalg.norm(A[:3, 3] - B[:3, 3]))
    R = A[:3, :3].T @ B[:3, :3]
    ang = float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
    return dt, ang
