"""Unit quaternions as numpy arrays: the products, rotations and conversions the recording's
transforms need (MuJoCo order ``(w, x, y, z)``; ROS order ``(x, y, z, w)`` by :func:`ros_quat`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def quat_mul(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hamilton product of ``(..., 4)`` quaternions ``(w, x, y, z)``."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conj(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Conjugate (inverse of a unit quaternion) ``(w, -x, -y, -z)``."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_rotate(q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``v`` (..., 3) rotated by the unit quaternions ``q`` (..., 4)."""
    qv = np.concatenate([np.zeros((*v.shape[:-1], 1)), v], axis=-1)
    return quat_mul(quat_mul(q, qv), quat_conj(q))[..., 1:]


def quat_from_rpy(roll: Any, pitch: Any, yaw: Any) -> NDArray[np.float64]:
    """``(..., 4)`` quaternions ``(w, x, y, z)`` of ``Rz(yaw) Ry(pitch) Rx(roll)`` [rad]."""
    roll, pitch, yaw = (np.asarray(a, dtype=float) for a in (roll, pitch, yaw))
    z = np.zeros_like(roll)
    qx = np.stack([np.cos(roll / 2), np.sin(roll / 2), z, z], axis=-1)
    qy = np.stack([np.cos(pitch / 2), z, np.sin(pitch / 2), z], axis=-1)
    qz = np.stack([np.cos(yaw / 2), z, z, np.sin(yaw / 2)], axis=-1)
    return quat_mul(quat_mul(qz, qy), qx)


def ros_quat(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """MuJoCo order ``(w, x, y, z)`` -> ROS order ``(x, y, z, w)``."""
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)
