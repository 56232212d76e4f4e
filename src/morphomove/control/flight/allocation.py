"""Six-rotor allocation: rotor thrusts for a desired wrench.

The mixer ``B`` (4, n) maps rotor thrusts to the wrench ``(F_z, tau_x, tau_y, tau_z)`` about the
body centre; thrusts come from its pseudo-inverse. When the pseudo-inverse solution leaves
``[0, thrust_max]``, priorities apply: collective thrust first, then roll/pitch torque (scaled
down as little as needed), then yaw torque (scaled down first).

Frames: body x forward, y left, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.flight.allocation_kernels import allocate_into


@dataclass(frozen=True, eq=False)
class RotorLayout:
    """Rotor geometry for allocation.

    Attributes
    ----------
    xy_m : (n, 2) rotor positions in the body frame [m]
    spin : (n,) +1 for a counter-clockwise rotor (seen from above; its reaction torque on the
        body is clockwise, ``-k_Q T`` about z), -1 for a clockwise one
    torque_per_thrust_m : k_Q, yaw reaction torque per thrust [m]
    thrust_max_n : per-rotor thrust limit [N]
    time_constant_s : the motors' first-order thrust lag a model-based controller assumes [s]
        (the hardware's nominal value, not a drawn one; 0: none)
    """

    xy_m: NDArray[np.float64]
    spin: NDArray[np.float64]
    torque_per_thrust_m: float
    thrust_max_n: float
    time_constant_s: float = 0.0

    @property
    def count(self) -> int:
        """Number of rotors."""
        return len(self.spin)


def mixer_matrix(rotors: RotorLayout) -> NDArray[np.float64]:
    """``(4, n)`` mixer: wrench ``(F_z, tau_x, tau_y, tau_z)`` = ``B @ thrusts``.

    Rotor i at ``(x_i, y_i)`` pushing ``T_i`` along body z gives ``tau = r x F =
    (y_i T_i, -x_i T_i, 0)`` and a reaction ``-spin_i k_Q T_i`` about z.
    """
    xy = np.asarray(rotors.xy_m, dtype=float)
    spin = np.asarray(rotors.spin, dtype=float)
    return np.vstack([np.ones(len(spin)), xy[:, 1], -xy[:, 0], -spin * rotors.torque_per_thrust_m])


@dataclass(frozen=True, eq=False)
class Allocation:
    """Result of :func:`allocate`.

    Attributes
    ----------
    thrusts_n : (n,) rotor thrusts in ``[0, thrust_max]`` [N]
    wrench : (4,) the wrench these thrusts produce ``(F_z [N], tau [N m] x3)``
    rp_scale, yaw_scale : fraction of the requested roll/pitch and yaw torque kept (1 = all)
    saturated : True when the requested wrench could not be produced exactly
    """

    thrusts_n: NDArray[np.float64]
    wrench: NDArray[np.float64]
    rp_scale: float
    yaw_scale: float
    saturated: bool


def allocate(
    wrench: ArrayLike,
    mixer: NDArray[np.float64],
    thrust_max_n: float,
    pinv: NDArray[np.float64] | None = None,
) -> Allocation:
    """Rotor thrusts for a desired wrench, by pseudo-inverse with prioritised saturation.

    Parameters
    ----------
    wrench : (4,) desired ``(F_z, tau_x, tau_y, tau_z)`` [N, N m]
    mixer : (4, n) from :func:`mixer_matrix`
    thrust_max_n : per-rotor limit [N]
    pinv : (n, 4) ``pinv(mixer)`` if already computed (controllers cache it)

    When the pseudo-inverse solution lies in ``[0, thrust_max]`` it is returned as is, so the
    wrench is reproduced exactly (``B @ thrusts = wrench``). Otherwise the collective
    thrust is clipped to ``[0, n thrust_max]``, the roll/pitch torque is scaled by the largest
    factor that keeps every rotor in range, then the yaw torque likewise; a final clip guards
    against round-off. The arithmetic is the compiled
    :func:`~morphomove.control.flight.allocation_kernels.allocate_into`.
    """
    w = np.ascontiguousarray(wrench, dtype=np.float64).reshape(4)
    b = np.ascontiguousarray(mixer, dtype=np.float64)
    p = np.ascontiguousarray(np.linalg.pinv(b) if pinv is None else pinv, dtype=np.float64)
    thrusts, achieved = np.empty(b.shape[1]), np.empty(4)
    rp, yaw, saturated = allocate_into(w, b, p, float(thrust_max_n), thrusts, achieved)
    return Allocation(
        thrusts_n=thrusts, wrench=achieved, rp_scale=rp, yaw_scale=yaw, saturated=saturated
    )
