"""Rigid transforms as ``(4, 4) float`` matrices, and the pose format of formats.md.

Quaternions are scalar-last ``[qx, qy, qz, qw]`` (SciPy, PyBullet); rpy are
fixed-axis X, Y, Z angles as in URDF. The conversions are a few lines of
numpy here rather than ``scipy.spatial.transform``, whose import alone costs
more than planning a ten-plate stack.
"""

from __future__ import annotations

import numpy as np

IDENTITY = np.eye(4)
IDENTITY.flags.writeable = False


def make(rotation: np.ndarray | None = None, translation=None) -> np.ndarray:
    """Build a ``(4, 4)`` transform from a ``(3, 3)`` rotation and a ``(3,)`` translation."""
    T = IDENTITY.copy()  # a copy of a constant: a quarter of what np.eye costs, and loading makes tens of thousands
    if rotation is not None:
        T[:3, :3] = rotation
    if translation is not None:
        T[:3, 3] = translation
    return T


def translation(xyz) -> np.ndarray:
    """Pure translation by ``xyz`` (3,)."""
    return make(None, xyz)


def quat_to_matrix(quat) -> np.ndarray:
    """Rotation ``(3, 3)`` of a scalar-last quaternion ``(4,)`` (normalised here; not zero)."""
    q = np.asarray(quat, float)
    x, y, z, w = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Scalar-last unit quaternion ``(4,)`` of a rotation ``(3, 3)``, with qw >= 0.

    Shepperd's method: take the square root of the largest of the four
    diagonal combinations, so the division is never by a small number.
    """
    R = np.asarray(R, float)
    t = np.trace(R)
    diag = np.array([R[0, 0], R[1, 1], R[2, 2], t])
    k = int(np.argmax(diag))
    if k == 3:
        w = np.sqrt(1.0 + t) / 2.0
        q = np.array([(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w])
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        s = np.sqrt(max(1.0 + R[i, i] - R[j, j] - R[m, m], 0.0)) * 2.0  # s = 4 |q_i|
        q = np.zeros(4)
        q[i] = s / 4.0
        q[j] = (R[j, i] + R[i, j]) / s
        q[m] = (R[m, i] + R[i, m]) / s
        q[3] = (R[m, j] - R[j, m]) / s
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def rpy_to_matrix(rpy) -> np.ndarray:
    """Rotation ``(3, 3)`` of URDF roll-pitch-yaw: about fixed X, then Y, then Z (``Rz @ Ry @ Rx``)."""
    r, p, y = np.asarray(rpy, float)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle_to_matrix(axis, angle: float) -> np.ndarray:
    """Rotation ``(3, 3)`` by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def from_quat(xyz, quat) -> np.ndarray:
    """Transform from a position and a scalar-last quaternion (normalised here)."""
    return make(quat_to_matrix(quat), xyz)


def from_rpy(xyz, rpy) -> np.ndarray:
    """Transform from a position and URDF roll-pitch-yaw (fixed axes X, Y, Z)."""
    return make(rpy_to_matrix(rpy), xyz)


def to_quat(T: np.ndarray) -> np.ndarray:
    """Scalar-last unit quaternion ``(4,)`` of the rotation of ``T``, with qw >= 0."""
    return matrix_to_quat(T[:3, :3])


def to_wxyz_position(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scalar-first quaternion ``(w, x, y, z)`` and translation of ``T`` (the convention of viser and three.js)."""
    q = to_quat(T)
    return np.array([q[3], q[0], q[1], q[2]]), np.asarray(T[:3, 3], float)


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
        return axis_angle_to_matrix(axis, np.pi)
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
