"""Small rigid-transform helpers (SE(3) as 4x4 homogeneous matrices)."""

from __future__ import annotations

import numpy as np


def rpy_to_matrix(rpy: object) -> np.ndarray:
    """URDF roll-pitch-yaw [rad] to a rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll), (3, 3)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(rot: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) to URDF roll-pitch-yaw [rad], shape (3,)."""
    sp = -rot[2, 0]
    if abs(sp) < 1.0 - 1e-12:
        pitch = np.arcsin(sp)
        roll = np.arctan2(rot[2, 1], rot[2, 2])
        yaw = np.arctan2(rot[1, 0], rot[0, 0])
    else:  # gimbal lock: put everything in yaw
        pitch = np.pi / 2 * np.sign(sp)
        roll = 0.0
        yaw = np.arctan2(-rot[0, 1], rot[1, 1])
    return np.array([roll, pitch, yaw])


def transform(xyz: object = (0.0, 0.0, 0.0), rpy: object = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Homogeneous transform from a translation [m] and URDF rpy [rad], (4, 4)."""
    out = np.eye(4)
    out[:3, :3] = rpy_to_matrix(rpy)
    out[:3, 3] = np.asarray(xyz, dtype=float)
    return out


def rot_z(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` [rad] as a (4, 4) transform."""
    return transform(rpy=(0.0, 0.0, angle))


def rot_x(angle: float) -> np.ndarray:
    """Rotation about x by ``angle`` [rad] as a (4, 4) transform."""
    return transform(rpy=(angle, 0.0, 0.0))


def inverse(t: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous transform, (4, 4)."""
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def clean(x: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """Round values within ``tol`` of an integer multiple of 0.5 or of zero, for tidy URDF."""
    x = np.array(x, dtype=float)
    x[np.abs(x) < tol] = 0.0
    return x


def fmt(values: object) -> str:
    """Space-separated floats with full precision for URDF attributes."""
    return " ".join(repr(float(v)) for v in clean(np.asarray(values, dtype=float)))
