"""Flight dynamics of MorphoGear: a rigid body whose centre of mass and inertia follow the limbs.

Written once, as a CasADi expression graph (:func:`flight_dynamics`), and evaluated numerically
through the same :class:`casadi.Function` (:meth:`FlightModel.derivative`,
:meth:`FlightModel.accelerations`): the NMPC (:mod:`morphomove.control.flight.mpc`) builds its
prediction from the very function the tests compare with MuJoCo, so the NumPy and CasADi forms
cannot diverge. Why a CasADi function rather than a function generic over the array module: the
model needs matrix products, cross products and a quaternion rate; written over ``np``/``ca``
ops each of them needs a shim (``np.cross`` vs ``ca.cross``, ``vertcat`` vs ``concatenate``),
while a ``Function`` called with NumPy arrays is the same graph with no shim to get wrong.
The one formula the rotation helpers share, the quaternion's rotation matrix, is written once
in :func:`morphomove.rotations.quat_to_rotation_rows` and stacked here as a CasADi matrix
(:func:`quat_to_rotation`).

Model (frames: world z up; body x forward, y left, z up, origin at the hip plane, the twin's
``base`` body; rotations map body to world)
--------------------------------------------------------------------------------------------
State ``x = (p, v, q, omega, T)``: position ``p`` and velocity ``v`` of the body origin in the
world [m, m/s], unit quaternion ``q = (w, x, y, z)`` body to world, angular velocity ``omega``
in the body frame [rad/s], and the rotors' actual thrusts ``T`` (R,) [N] (present only when the
motor time constant ``tau > 0``). Input: the commanded thrusts ``u`` (R,) [N].

The limbs are held over a prediction, so the robot is one rigid body of mass ``m`` with centre
of mass ``c`` (body frame) and inertia ``J`` about it, both functions of the twelve joint angles
(:meth:`MassModel.composite`). Rotor i at ``(x_i, y_i)`` pushes ``T_i`` along body z and reacts
``-s_i k_Q T_i`` about it (:func:`~morphomove.control.flight.allocation.mixer_matrix` ``B``)::

    F   = (0, 0, sum T)                     tau_o = B[1:4] T          (about the body origin)
    tau = tau_o - c x F                                              (about the centre of mass)
    omega_dot = J^-1 (tau - omega x J omega)                        (Euler)
    a_c = R F / m + g + a_ext                                      (Newton, at the centre of mass)
    v_dot = a_c - R (omega_dot x c + omega x (omega x c))          (the origin, rigidly attached)
    q_dot = q (x) (0, omega) / 2
    T_dot = (u - T) / tau                                          (first-order motor lag)

``a_ext`` is an external acceleration (world) a controller may estimate (wind, mass error).
With ``tau = 0`` the thrusts are the input itself. The thrust limits ``[0, T_max]`` are the
rotors' (:class:`~morphomove.control.flight.allocation.RotorLayout`); the yaw reaction per
thrust ``k_Q`` is the twin's (:data:`~morphomove.sim.twin.model.ROTOR_TORQUE_PER_THRUST_M`,
from APC-style 13x4.5 static data), carried in the same ``RotorLayout``.

Mass properties: :class:`~morphomove.vehicle.MassModel` (the base and the twelve links, with
the chain's geometry from the robot parameters), read from the twin's compiled model
(:func:`morphomove.sim.twin.state.flight_mass_model`, MuJoCo's own numbers from the MJCF that
:mod:`morphomove.sim.twin.model` writes from :class:`~morphomove.robot.MorphoGearParams`);
``MassModel`` and ``limb_geometry`` are re-exported here from :mod:`morphomove.vehicle`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove import rotations
from morphomove.control.flight.allocation import RotorLayout, mixer_matrix
from morphomove.rotations import rotation_to_quat
from morphomove.vehicle import MassModel, limb_geometry

__all__ = [
    "N_PARAMS",
    "FlightModel",
    "MassModel",
    "flight_dynamics",
    "limb_geometry",
    "quat_to_rotation",
    "rk_step",
    "rotation_to_quat",
]

FloatArray = NDArray[np.float64]


# ----------------------------------------------------------------------------- the dynamics
def quat_to_rotation(q: Any) -> Any:
    """(3, 3) rotation of the unit quaternion ``q = (w, x, y, z)``: a NumPy array for a NumPy
    ``q`` (:func:`morphomove.rotations.quat_to_rotation`), else a CasADi matrix of the same
    expression (:func:`morphomove.rotations.quat_to_rotation_rows`)."""
    if isinstance(q, np.ndarray):
        return rotations.quat_to_rotation(q)
    rows = rotations.quat_to_rotation_rows(q[0], q[1], q[2], q[3])
    return ca.vertcat(*[ca.horzcat(*r) for r in rows])


N_PARAMS = 1 + 3 + 9 + 9 + 3
"""Length of the dynamics' parameter vector: mass, centre of mass (3), inertia (9), its inverse
(9), external acceleration (3) (:meth:`FlightModel.parameters`)."""


def flight_dynamics(
    rotors: RotorLayout, time_constant_s: float, gravity_m_s2: float
) -> ca.Function:
    """The continuous dynamics ``xdot = f(x, u, p)`` as a CasADi ``Function`` (module docstring).

    Parameters
    ----------
    rotors : positions, spin and yaw reaction (the mixer) of the R rotors
    time_constant_s : motor lag [s]; ``0``: no thrust states, the input acts at once
    gravity_m_s2 : gravity [m/s^2]

    Returns
    -------
    ``Function('flight_dynamics', [x (nx,), u (R,), p (N_PARAMS,)], [xdot (nx,)])`` with
    ``nx = 13 + R`` (lag) or 13, ``p`` as :meth:`FlightModel.parameters`.
    """
    n = rotors.count
    lag = time_constant_s > 0.0
    nx = 13 + (n if lag else 0)
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", n)
    p = ca.SX.sym("p", N_PARAMS)
    mass, com = p[0], p[1:4]
    inertia = ca.reshape(p[4:13], 3, 3)
    inertia_inv = ca.reshape(p[13:22], 3, 3)
    a_ext = p[22:25]
    q, omega = x[6:10], x[10:13]
    thrust = x[13:] if lag else u
    b = ca.DM(mixer_matrix(rotors))
    wrench = ca.mtimes(b, thrust)
    force_b = ca.vertcat(0, 0, wrench[0])
    tau = wrench[1:4] - ca.cross(com, force_b)
    omega_dot = ca.mtimes(inertia_inv, tau - ca.cross(omega, ca.mtimes(inertia, omega)))
    rot = quat_to_rotation(q)
    a_com = ca.mtimes(rot, force_b) / mass + ca.vertcat(0, 0, -gravity_m_s2) + a_ext
    rel = ca.cross(omega_dot, com) + ca.cross(omega, ca.cross(omega, com))
    v_dot = a_com - ca.mtimes(rot, rel)
    w, qx, qy, qz = q[0], q[1], q[2], q[3]
    ox, oy, oz = omega[0], omega[1], omega[2]
    q_dot = 0.5 * ca.vertcat(
        -qx * ox - qy * oy - qz * oz,
        w * ox + qy * oz - qz * oy,
        w * oy - qx * oz + qz * ox,
        w * oz + qx * oy - qy * ox,
    )
    parts = [x[3:6], v_dot, q_dot, omega_dot]
    if lag:
        parts.append((u - thrust) / time_constant_s)
    return ca.Function(
        "flight_dynamics", [x, u, p], [ca.vertcat(*parts)], ["x", "u", "p"], ["xdot"]
    )


def rk_step(f: ca.Function, nx: int, n_u: int, dt_s: float, stages: int = 4) -> ca.Function:
    """One explicit Runge-Kutta step of ``f`` over ``dt_s`` [s], the input held, the
    quaternion renormalised: ``Function('flight_step', [x, u, p], [x_next])``. ``stages``: 4
    (classical RK4) or 2 (explicit midpoint, half the cost and half the derivative's cost)."""
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", n_u)
    p = ca.SX.sym("p", N_PARAMS)
    k1 = f(x, u, p)
    if stages == 4:
        k2 = f(x + dt_s / 2 * k1, u, p)
        k3 = f(x + dt_s / 2 * k2, u, p)
        k4 = f(x + dt_s * k3, u, p)
        xn = x + dt_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    elif stages == 2:
        xn = x + dt_s * f(x + dt_s / 2 * k1, u, p)
    else:
        raise ValueError(f"stages must be 4 or 2, got {stages}")
    qn = xn[6:10] / ca.norm_2(xn[6:10])
    xn = ca.vertcat(xn[0:6], qn, xn[10:])
    return ca.Function("flight_step", [x, u, p], [xn], ["x", "u", "p"], ["x_next"])


@dataclass(frozen=True, eq=False)
class FlightModel:
    """The flight dynamics of one robot: mass model, rotors, motor lag (module docstring).

    Attributes
    ----------
    mass : the base and the limbs (:class:`MassModel`)
    rotors : rotor layout and thrust limit
    time_constant_s : first-order motor lag [s] (0: none)
    f : the continuous dynamics (:func:`flight_dynamics`), symbolic and numeric
    """

    mass: MassModel
    rotors: RotorLayout
    time_constant_s: float = 0.0
    f: ca.Function = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "f", flight_dynamics(self.rotors, self.time_constant_s, self.mass.gravity_m_s2)
        )

    @property
    def nx(self) -> int:
        """State size: 13, plus R thrusts with a motor lag."""
        return 13 + (self.rotors.count if self.time_constant_s > 0.0 else 0)

    def parameters(
        self, joints_rad: ArrayLike | None = None, accel_ext_m_s2: ArrayLike | None = None
    ) -> FloatArray:
        """The parameter vector ``p`` (:data:`N_PARAMS`) for the joint angles ``joints_rad``
        (``None``: standing) and the external acceleration (3,) [m/s^2] (``None``: 0)."""
        com, inertia = self.mass.composite(joints_rad)
        a = np.zeros(3) if accel_ext_m_s2 is None else np.asarray(accel_ext_m_s2, dtype=float)
        return np.concatenate(
            [
                [self.mass.mass_kg],
                com,
                inertia.reshape(-1, order="F"),
                np.linalg.inv(inertia).reshape(-1, order="F"),
                a,
            ]
        )

    def state(
        self,
        position_m: ArrayLike,
        velocity_m_s: ArrayLike,
        rotation: ArrayLike,
        omega_rad_s: ArrayLike,
        thrusts_n: ArrayLike | None = None,
    ) -> FloatArray:
        """The state vector (:attr:`nx`) from its parts (``thrusts_n`` only with a lag)."""
        parts = [
            np.asarray(position_m, dtype=float).reshape(3),
            np.asarray(velocity_m_s, dtype=float).reshape(3),
            rotation_to_quat(rotation),
            np.asarray(omega_rad_s, dtype=float).reshape(3),
        ]
        if self.nx > 13:
            t = np.zeros(self.rotors.count) if thrusts_n is None else thrusts_n
            parts.append(np.asarray(t, dtype=float).reshape(-1))
        return np.concatenate(parts)

    def derivative(self, x: ArrayLike, u: ArrayLike, p: ArrayLike) -> FloatArray:
        """``xdot`` (:attr:`nx`,) at state ``x``, commanded thrusts ``u`` [N], parameters
        ``p``: the same function the NMPC predicts with, evaluated numerically."""
        f: Any = self.f  # CasADi's stubs know DM, not NumPy arrays
        return np.asarray(f(x, u, p), dtype=np.float64).reshape(-1)

    def accelerations(
        self,
        rotation: ArrayLike,
        omega_rad_s: ArrayLike,
        thrusts_n: ArrayLike,
        joints_rad: ArrayLike | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Linear acceleration of the body origin (3,) [m/s^2], world frame, and angular
        acceleration (3,) [rad/s^2], body frame, for the actual rotor thrusts ``thrusts_n``
        (R,) [N] and held limbs (position and velocity do not enter)."""
        x = self.state(np.zeros(3), np.zeros(3), rotation, omega_rad_s, thrusts_n)
        xd = self.derivative(x, thrusts_n, self.parameters(joints_rad))
        return xd[3:6], xd[10:13]

    def hover_thrusts(self, joints_rad: ArrayLike | None = None) -> FloatArray:
        """(R,) thrusts [N] that hold the level robot still with the limbs at ``joints_rad``:
        the least-norm solution of ``B T = (m g, m g c_y, -m g c_x, 0)`` (the weight acts at the
        centre of mass ``c``)."""
        com, _ = self.mass.composite(joints_rad)
        w = self.mass.mass_kg * self.mass.gravity_m_s2
        b = mixer_matrix(self.rotors)
        return np.asarray(np.linalg.pinv(b) @ np.array([w, w * com[1], -w * com[0], 0.0]))
