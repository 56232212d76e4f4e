"""The numba kernel of one :class:`~morphomove.control.flight.cascaded.CascadedFlightController`
step: position loop, desired attitude, attitude loop and allocation in one compiled call.

:func:`cascaded_step` is the controller's per-tick arithmetic written out in scalars (the module
docstring of :mod:`~morphomove.control.flight.cascaded` states the law): the integral, the
acceleration command with its limits, the force vector with the tilt limit, the desired
rotation ``R_d = [b1 b2 b3]`` from the force direction and the held yaw, the collective thrust
on the current body z axis, the SO(3) attitude error ``e_R = vee(R_d^T R - R^T R_d) / 2``
(Lee, Leok and McClamroch 2010) with its PD and gyroscopic terms, then
:func:`~morphomove.control.flight.allocation_kernels.allocate_into`. The constant data travel
in two flat arrays built once per controller (:func:`pack_law`), the results in one output
array (:data:`OUT_WRENCH` and the following offsets), so a tick makes no Python object but
the thrusts it returns.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from morphomove.control.flight.allocation_kernels import allocate_into

__all__ = ["LAW_SIZE", "cascaded_step", "out_size", "pack_law"]

LAW_SIZE = 25
"""Length of the packed law (:func:`pack_law`)."""


def pack_law(
    kp: tuple[float, float, float],
    kd: tuple[float, float, float],
    ki: tuple[float, float, float],
    limits: tuple[float, float, float, float, float],
    mass_kg: float,
    gravity_m_s2: float,
    kr: NDArray[np.float64],
    kw: NDArray[np.float64],
    inertia: NDArray[np.float64],
) -> NDArray[np.float64]:
    """The controller's constants as one (:data:`LAW_SIZE`,) array: ``kp``, ``kd``, ``ki``
    (x, y, z) [1/s^2, 1/s, 1/s^3]; ``limits`` = (integral term [m/s^2], horizontal, up and down
    acceleration [m/s^2], tangent of the tilt limit); mass [kg]; gravity [m/s^2]; the attitude
    gains ``kr``, ``kw`` (3,) [N m/rad, N m s/rad] and the inertia (3,) [kg m^2]."""
    return np.array(
        [*kp, *kd, *ki, *limits, mass_kg, gravity_m_s2, *kr, *kw, *inertia], dtype=np.float64
    )


def out_size(rotors: int) -> int:
    """Length of :func:`cascaded_step`'s output for ``rotors`` rotors: the thrusts, the
    requested and the achieved wrench (4 each), the desired rotation (9, row-major)."""
    return rotors + 17


@njit(cache=True)
def _clip(v: float, lo: float, hi: float) -> float:
    """``v`` clipped to ``[lo, hi]`` (as ``np.clip``: ``min(max(v, lo), hi)``)."""
    return min(max(v, lo), hi)


@njit(cache=True)
def cascaded_step(
    pos: NDArray[np.float64],
    vel: NDArray[np.float64],
    rot: NDArray[np.float64],
    omega: NDArray[np.float64],
    ref_p: NDArray[np.float64],
    ref_v: NDArray[np.float64],
    ref_a: NDArray[np.float64],
    yaw: float,
    dt: float,
    thrust_scale: float,
    integrate: bool,
    integral: NDArray[np.float64],
    law: NDArray[np.float64],
    mixer: NDArray[np.float64],
    pinv: NDArray[np.float64],
    thrust_max_n: float,
    out: NDArray[np.float64],
) -> tuple[float, float, bool]:
    """One control step (module docstring). ``integral`` (3,) is updated in place when
    ``integrate``; ``out`` (:func:`out_size`) receives the thrusts (n,), the requested wrench
    ``(F_z, tau)`` (4,), the achieved one (4,) and ``R_d`` (9,); returns the allocation's
    ``(rp_scale, yaw_scale, saturated)``."""
    n = mixer.shape[1]
    i_lim, a_xy, a_up, a_dn, tan_tilt = law[9], law[10], law[11], law[12], law[13]
    mass, grav = law[14], law[15]
    acc = np.empty(3)
    for i in range(3):
        e = ref_p[i] - pos[i]
        de = ref_v[i] - vel[i]
        if integrate:
            integral[i] = _clip(integral[i] + e * dt, -1e3, 1e3)
        i_term = _clip(law[6 + i] * integral[i], -i_lim, i_lim)
        acc[i] = ref_a[i] + law[i] * e + law[3 + i] * de + i_term
    axy = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1])
    if axy > a_xy:
        s = a_xy / axy
        acc[0] *= s
        acc[1] *= s
    acc[2] = _clip(acc[2], -a_dn, a_up)
    fx, fy = mass * acc[0], mass * acc[1]
    fz = mass * (acc[2] + grav)
    # tilt limit: keep the vertical component, shrink the horizontal one
    fz_min = 0.1 * mass * grav
    if fz_min > fz:
        fz = fz_min
    max_xy = fz * tan_tilt
    nxy = math.sqrt(fx * fx + fy * fy)
    if nxy > max_xy:
        s = max_xy / nxy
        fx, fy = fx * s, fy * s
    nf = math.sqrt(fx * fx + fy * fy + fz * fz)
    b3x, b3y, b3z = fx / nf, fy / nf, fz / nf
    cx, cy = math.cos(yaw), math.sin(yaw)
    # b2 = b3 x (cos yaw, sin yaw, 0), normalised; b1 = b2 x b3
    b2x, b2y, b2z = b3y * 0.0 - b3z * cy, b3z * cx - b3x * 0.0, b3x * cy - b3y * cx
    n2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
    b2x, b2y, b2z = b2x / n2, b2y / n2, b2z / n2
    b1x, b1y, b1z = b2y * b3z - b2z * b3y, b2z * b3x - b2x * b3z, b2x * b3y - b2y * b3x
    rd = out[n + 8 : n + 17]
    rd[0], rd[1], rd[2] = b1x, b2x, b3x
    rd[3], rd[4], rd[5] = b1y, b2y, b3y
    rd[6], rd[7], rd[8] = b1z, b2z, b3z
    thrust = (fx * rot[0, 2] + fy * rot[1, 2] + fz * rot[2, 2]) * thrust_scale
    # M = R_d^T R; R^T R_d = M^T, so vee(M - M^T) / 2
    m = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            m[i, j] = rd[i] * rot[0, j] + rd[3 + i] * rot[1, j] + rd[6 + i] * rot[2, j]
    e_r = np.empty(3)
    e_r[0] = 0.5 * (m[2, 1] - m[1, 2])
    e_r[1] = 0.5 * (m[0, 2] - m[2, 0])
    e_r[2] = 0.5 * (m[1, 0] - m[0, 1])
    jw = np.empty(3)
    for i in range(3):
        jw[i] = law[22 + i] * omega[i]
    gyro = np.empty(3)
    gyro[0] = omega[1] * jw[2] - omega[2] * jw[1]
    gyro[1] = omega[2] * jw[0] - omega[0] * jw[2]
    gyro[2] = omega[0] * jw[1] - omega[1] * jw[0]
    wrench = out[n : n + 4]
    wrench[0] = thrust
    for i in range(3):
        wrench[1 + i] = -law[16 + i] * e_r[i] - law[19 + i] * omega[i] + gyro[i]
    return allocate_into(wrench, mixer, pinv, thrust_max_n, out[:n], out[n + 4 : n + 8])
