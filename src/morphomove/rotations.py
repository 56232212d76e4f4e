"""Rotations in three dimensions as plain NumPy: SO(3) matrices, rotation vectors, quaternions.

One module for the rotation maths the estimator, the flight controllers, the twin's state and
model and the recording share. Conventions throughout the package:

* a rotation matrix ``R`` (3, 3) maps body to world (MuJoCo's ``xmat``);
* a rotation vector ``w`` (3,) [rad] is the axis times the angle, ``R = exp([w]x)``;
* a quaternion is ``(w, x, y, z)`` (MuJoCo's order), unit, Hamilton product;
  :func:`ros_quat` turns it into ROS's ``(x, y, z, w)``;
* Euler angles are z-y-x: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

The per-tick helpers (:func:`so3_exp`, :func:`so3_log`, :func:`rot_z`, :func:`cross3`) are
written in scalar arithmetic: they run on one small vector at every control tick, where the
general-shape machinery of ``np.cross`` or ``np.linalg`` costs more than the products.
The quaternion helpers work on stacks ``(..., 4)``.

:func:`quat_to_rotation_rows` is the quaternion-to-matrix formula once, over any scalars that
support ``+``, ``-`` and ``*``: :func:`quat_to_rotation` stacks it into a NumPy array, and the
flight dynamics (:mod:`morphomove.control.flight.dynamics`) into a CasADi matrix, so the two
forms are the same expression.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


# ----------------------------------------------------------------------------- SO(3)
def skew(w: FloatArray) -> FloatArray:
    """``[w]x``: the (3, 3) cross-product matrix of ``w`` (3,), ``[w]x v = w x v``."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def vee(m: FloatArray) -> FloatArray:
    """The vector (3,) of a skew-symmetric (3, 3) matrix, the inverse of :func:`skew`
    (the lower-triangle entries are read)."""
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a x b`` of two 3-vectors, the products written out (the numbers of ``np.cross``)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def so3_exp(w: FloatArray) -> FloatArray:
    """Rotation matrix (3, 3) of the rotation vector ``w`` (3,) [rad] by Rodrigues' formula
    ``I + (sin t / t) [w]x + ((1 - cos t) / t^2) [w]x^2``, ``t = |w|``."""
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    t2 = x * x + y * y + z * z
    if t2 < 1e-18:
        a, b = 1.0, 0.5
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    return np.array(
        [
            [1.0 - b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z],
            [a * z + b * x * y, 1.0 - b * (x * x + z * z), -a * x + b * y * z],
            [-a * y + b * x * z, a * x + b * y * z, 1.0 - b * (x * x + y * y)],
        ]
    )


def so3_log(r: ArrayLike) -> FloatArray:
    """Rotation vector (3,) [rad] of the rotation matrix ``r`` (3, 3), the inverse of
    :func:`so3_exp` for angles below pi: ``t = acos((tr r - 1) / 2)``,
    ``w = t / (2 sin t) vee(r - r^T)``."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(r, dtype=float).tolist()
    c = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.acos(c)
    f = 0.5 if angle < 1e-9 else angle / (2.0 * math.sin(angle))
    return np.array([f * (r21 - r12), f * (r02 - r20), f * (r10 - r01)])


def rot_z(angle_rad: float) -> FloatArray:
    """(3, 3) rotation by ``angle_rad`` about the z axis."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_neg_y(angle_rad: float) -> FloatArray:
    """(3, 3) rotation by ``angle_rad`` about the ``-y`` axis (a limb's hip and knee hinges)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def yaw_of(rotation: FloatArray) -> float:
    """Heading [rad] of a (3, 3) body-to-world rotation: ``atan2(R10, R00)``."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def euler_zyx(rotation: FloatArray) -> tuple[float, float, float]:
    """``(yaw, roll, pitch)`` [rad] of a body-to-world rotation ``Rz(yaw) Ry(pitch) Rx(roll)``
    (pitch within +-90 deg; the sine clipped to [-1, 1])."""
    return (
        yaw_of(rotation),
        math.atan2(rotation[2, 1], rotation[2, 2]),
        -math.asin(max(-1.0, min(1.0, float(rotation[2, 0])))),
    )


# ----------------------------------------------------------------------------- quaternions
def quat_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product of ``(..., 4)`` quaternions ``(w, x, y, z)``."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conj(q: FloatArray) -> FloatArray:
    """Conjugate (the inverse of a unit quaternion) ``(w, -x, -y, -z)``."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_rotate(q: FloatArray, v: FloatArray) -> FloatArray:
    """``v`` (..., 3) rotated by the unit quaternions ``q`` (..., 4): ``q (0, v) q*``."""
    qv = np.concatenate([np.zeros((*v.shape[:-1], 1)), v], axis=-1)
    return quat_mul(quat_mul(q, qv), quat_conj(q))[..., 1:]


def quat_axis(axis: int, angle_rad: Any) -> FloatArray:
    """``(..., 4)`` quaternions of rotations by ``angle_rad`` about coordinate axis ``axis``
    (0: x, 1: y, 2: z): ``(cos(a/2), sin(a/2) e_axis)``."""
    a = np.asarray(angle_rad, dtype=float)
    parts = [np.cos(a / 2), np.zeros_like(a), np.zeros_like(a), np.zeros_like(a)]
    parts[1 + axis] = np.sin(a / 2)
    return np.stack(parts, axis=-1)


def quat_yaw(yaw_rad: float) -> FloatArray:
    """Quaternion (4,) of a pure yaw [rad] about z."""
    return np.array([math.cos(yaw_rad / 2), 0.0, 0.0, math.sin(yaw_rad / 2)])


def quat_from_rpy(roll: Any, pitch: Any, yaw: Any) -> FloatArray:
    """``(..., 4)`` quaternions of ``Rz(yaw) Ry(pitch) Rx(roll)`` [rad]."""
    roll, pitch, yaw = (np.asarray(a, dtype=float) for a in (roll, pitch, yaw))
    return quat_mul(quat_mul(quat_axis(2, yaw), quat_axis(1, pitch)), quat_axis(0, roll))


def ros_quat(q: FloatArray) -> FloatArray:
    """Quaternions in MuJoCo order ``(w, x, y, z)`` -> ROS order ``(x, y, z, w)``."""
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def quat_to_rotation_rows(w: Any, x: Any, y: Any, z: Any) -> list[list[Any]]:
    """The rows of the (3, 3) rotation of the unit quaternion ``(w, x, y, z)``, over any
    scalars with ``+``, ``-``, ``*`` (floats, CasADi symbols)."""
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def quat_to_rotation(q: ArrayLike) -> FloatArray:
    """(3, 3) rotation of the unit quaternion ``q = (w, x, y, z)`` (4,)."""
    w, x, y, z = np.asarray(q, dtype=float)[:4]
    return np.array(quat_to_rotation_rows(w, x, y, z), dtype=float)


def rotation_to_quat(rot: ArrayLike) -> FloatArray:
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a (3, 3) rotation matrix
    (Shepperd's method: from the trace, or from the largest diagonal entry)."""
    r = np.asarray(rot, dtype=float)
    tr = float(np.trace(r))
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array(
            [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
        )
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = np.zeros(4)
        q[0] = (r[k, j] - r[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (r[j, i] + r[i, j]) / s
        q[1 + k] = (r[k, i] + r[i, k]) / s
    q = q / np.linalg.norm(q)
    return q if q[0] >= 0.0 else -q
