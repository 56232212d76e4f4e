"""The numba kernels of :class:`~morphomove.control.kalman.KalmanEstimator`'s prediction and
pose correction: the filter's per-tick arithmetic in scalar loops, in place on its state.

The equations are those of :mod:`morphomove.control.kalman` (its module docstring), in the
same order of operations:

* :func:`gyro_predict`: ``R = R exp([w dt]x)``, ``P_a += (sigma_w^2 + b_w^2) dt^2``;
* :func:`propagate`: ``p += v dt + a dt^2 / 2``, ``v += a dt`` with the world acceleration
  ``a = R f + g`` of the accelerometer's specific force ``f`` (without one, ``a = 0``), and
  ``P = F P F^T + Q`` by blocks, ``F = [[I, dt I], [0, I]]``, ``Q = q [[dt^3/3, dt^2/2],
  [dt^2/2, dt]] (x) I``;
* :func:`pose_correct`: the delayed pose's position update with ``H = [I, -tau I]`` and the
  attitude's per-axis error-state gain.

The rotation helpers (:func:`exp_into`, :func:`log3`) are the scalar formulas of
:func:`morphomove.rotations.so3_exp` and :func:`morphomove.rotations.so3_log`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["exp_into", "gyro_predict", "log3", "pose_correct", "propagate"]


@njit(cache=True)
def exp_into(x: float, y: float, z: float, out: NDArray[np.float64]) -> None:
    """``out`` (3, 3) = ``exp([w]x)`` of the rotation vector ``w = (x, y, z)`` [rad] by
    Rodrigues' formula (as :func:`morphomove.rotations.so3_exp`)."""
    t2 = x * x + y * y + z * z
    if t2 < 1e-18:
        a, b = 1.0, 0.5
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    out[0, 0] = 1.0 - b * (y * y + z * z)
    out[0, 1] = -a * z + b * x * y
    out[0, 2] = a * y + b * x * z
    out[1, 0] = a * z + b * x * y
    out[1, 1] = 1.0 - b * (x * x + z * z)
    out[1, 2] = -a * x + b * y * z
    out[2, 0] = -a * y + b * x * z
    out[2, 1] = a * x + b * y * z
    out[2, 2] = 1.0 - b * (x * x + y * y)


@njit(cache=True)
def log3(r: NDArray[np.float64]) -> tuple[float, float, float]:
    """Rotation vector [rad] of the rotation matrix ``r`` (3, 3), angles below pi (as
    :func:`morphomove.rotations.so3_log`)."""
    c = max(-1.0, min(1.0, 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)))
    angle = math.acos(c)
    f = 0.5 if angle < 1e-9 else angle / (2.0 * math.sin(angle))
    return f * (r[2, 1] - r[1, 2]), f * (r[0, 2] - r[2, 0]), f * (r[1, 0] - r[0, 1])


@njit(cache=True)
def _turn(r: NDArray[np.float64], x: float, y: float, z: float) -> None:
    """``r = r exp([w]x)`` in place, ``w = (x, y, z)`` [rad]."""
    e = np.empty((3, 3))
    exp_into(x, y, z, e)
    row = np.empty(3)
    for i in range(3):
        for j in range(3):
            row[j] = r[i, 0] * e[0, j] + r[i, 1] * e[1, j] + r[i, 2] * e[2, j]
        for j in range(3):
            r[i, j] = row[j]


@njit(cache=True)
def gyro_predict(
    r: NDArray[np.float64],
    p_att: NDArray[np.float64],
    gyro: NDArray[np.float64],
    dt: float,
    gyro_psd2: float,
    gyro_bias2: float,
) -> None:
    """One gyro reading ``gyro`` (3,) [rad/s] over ``dt`` [s]: ``r`` (3, 3) turned by it,
    each attitude variance in ``p_att`` (3,) grown by ``(gyro_psd2 / dt + gyro_bias2) dt^2``
    (the assumed noise density squared over the reading's interval, plus the bias squared)."""
    _turn(r, gyro[0] * dt, gyro[1] * dt, gyro[2] * dt)
    grow = (gyro_psd2 / max(dt, 1e-12) + gyro_bias2) * (dt * dt)
    for i in range(3):
        p_att[i] += grow


@njit(cache=True)
def propagate(
    x: NDArray[np.float64],
    p: NDArray[np.float64],
    dt: float,
    accel: NDArray[np.float64],
    with_accel: bool,
    q: float,
) -> None:
    """Predict ``x`` (6,) and ``p`` (6, 6) over ``dt`` [s] in place (module docstring): with
    ``with_accel``, under the world acceleration ``accel`` (3,) [m/s^2] (``R f + g``); else
    at constant velocity. ``q``: the white acceleration's spectral density."""
    for i in range(3):
        x[i] += dt * x[3 + i]
    if with_accel:
        h = 0.5 * dt * dt
        for i in range(3):
            x[i] += h * accel[i]
            x[3 + i] += dt * accel[i]
    dt2 = dt * dt
    a_new = np.empty((3, 3))
    b_new = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            c = p[3 + i, 3 + j]
            b_new[i, j] = p[i, 3 + j] + dt * c
            a_new[i, j] = p[i, j] + dt * (p[i, 3 + j] + p[j, 3 + i]) + dt2 * c
    for i in range(3):
        for j in range(3):
            p[i, j] = a_new[i, j]
            p[i, 3 + j] = b_new[i, j]
            p[3 + j, i] = b_new[i, j]
    q_pp, q_pv, q_vv = q * (dt * dt * dt) / 3.0, q * dt2 / 2.0, q * dt
    for i in range(3):
        p[i, i] += q_pp
        p[3 + i, 3 + i] += q_vv
        p[i, 3 + i] += q_pv
        p[3 + i, i] += q_pv


@njit(cache=True)
def pose_correct(
    x: NDArray[np.float64],
    p: NDArray[np.float64],
    r: NDArray[np.float64],
    p_att: NDArray[np.float64],
    omega: NDArray[np.float64],
    position: NDArray[np.float64],
    rotation: NDArray[np.float64],
    tau: float,
    pose_var: NDArray[np.float64],
    angle_var: NDArray[np.float64],
) -> bool:
    """Correct the state with a pose (``position`` (3,) [m], ``rotation`` (3, 3)) captured
    ``tau`` [s] ago, in place (module docstring); ``pose_var``, ``angle_var`` (3,): the assumed
    measurement variances [m^2, rad^2]. Returns False, changing nothing, when the innovation
    covariance is singular."""
    hp = np.empty((3, 6))  # H P, H = [I, -tau I]
    for i in range(3):
        for j in range(6):
            hp[i, j] = p[i, j] - tau * p[3 + i, j]
    s = np.empty((3, 3))  # H P H^T + R
    for i in range(3):
        for j in range(3):
            s[i, j] = hp[i, j] - tau * hp[i, 3 + j]
            s[i, j] = s[i, j] + (pose_var[i] + 1e-12 if i == j else 0.0)
    a, b, c = s[0, 0], s[0, 1], s[0, 2]
    d, e, f = s[1, 0], s[1, 1], s[1, 2]
    g, h, k = s[2, 0], s[2, 1], s[2, 2]
    c00, c01, c02 = e * k - f * h, f * g - d * k, d * h - e * g
    det = a * c00 + b * c01 + c * c02
    if det == 0.0 or not math.isfinite(det):
        return False
    rd = 1.0 / det
    s_inv = np.empty((3, 3))
    s_inv[0, 0], s_inv[0, 1], s_inv[0, 2] = c00 * rd, (c * h - b * k) * rd, (b * f - c * e) * rd
    s_inv[1, 0], s_inv[1, 1], s_inv[1, 2] = c01 * rd, (a * k - c * g) * rd, (c * d - a * f) * rd
    s_inv[2, 0], s_inv[2, 1], s_inv[2, 2] = c02 * rd, (b * g - a * h) * rd, (a * e - b * d) * rd
    gain = np.empty((6, 3))  # K = (S^-1 H P)^T
    for i in range(6):
        for j in range(3):
            gain[i, j] = s_inv[j, 0] * hp[0, i] + s_inv[j, 1] * hp[1, i] + s_inv[j, 2] * hp[2, i]
    innovation = np.empty(3)
    for i in range(3):
        innovation[i] = position[i] - (x[i] - tau * x[3 + i])
    for i in range(6):
        x[i] = x[i] + (
            gain[i, 0] * innovation[0] + gain[i, 1] * innovation[1] + gain[i, 2] * innovation[2]
        )
    upd = np.empty((6, 6))  # P - K H P
    for i in range(6):
        for j in range(6):
            upd[i, j] = p[i, j] - (
                gain[i, 0] * hp[0, j] + gain[i, 1] * hp[1, j] + gain[i, 2] * hp[2, j]
            )
    for i in range(6):
        for j in range(6):
            p[i, j] = 0.5 * (upd[i, j] + upd[j, i])
    # the attitude: the measured rotation brought to now with the latest gyro
    late = np.empty((3, 3))
    exp_into(omega[0] * tau, omega[1] * tau, omega[2] * tau, late)
    r_m = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            r_m[i, j] = rotation[i, 0] * late[0, j] + rotation[i, 1] * late[1, j]
            r_m[i, j] = r_m[i, j] + rotation[i, 2] * late[2, j]
    rel = np.empty((3, 3))  # R^T R_m
    for i in range(3):
        for j in range(3):
            rel[i, j] = r[0, i] * r_m[0, j] + r[1, i] * r_m[1, j] + r[2, i] * r_m[2, j]
    e0, e1, e2 = log3(rel)
    k_att = np.empty(3)
    for i in range(3):
        k_att[i] = p_att[i] / (p_att[i] + (angle_var[i] + 1e-12))
    _turn(r, k_att[0] * e0, k_att[1] * e1, k_att[2] * e2)
    for i in range(3):
        p_att[i] = (1.0 - k_att[i]) * p_att[i]
    return True
