"""Cascaded position/attitude flight control of the hexacopter (the ``cascaded`` controller).

NumPy and numba (no simulator import), so the same code can drive hardware later.
:class:`CascadedFlightController` is in the style of the geometric SE(3) controller (Lee, Leok
and McClamroch 2010). The outer position loop (PID on position, feed-forward of the reference
acceleration, acceleration and tilt limits) gives the desired force vector; its direction and
the held yaw give the desired attitude; the inner attitude loop (PD on the SO(3) error plus the
gyroscopic term) gives body torques. The collective thrust is the force vector projected on
the current body z axis; :func:`~morphomove.control.flight.allocation.allocate` turns the
wrench into rotor thrusts.

Each step is one call of the compiled kernel
:func:`~morphomove.control.flight.cascaded_kernels.cascaded_step` (the same arithmetic in
scalars, the allocation included), so the control tick of a flight makes no NumPy temporaries.

Frames: world z up; body x forward, y left, z up. Rotation matrices map body to world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightState
from morphomove.control.flight.allocation import Allocation, RotorLayout, mixer_matrix
from morphomove.control.flight.cascaded_kernels import cascaded_step, out_size, pack_law
from morphomove.control.flight.reference import RefPoint
from morphomove.vehicle import MassModel


def _f64(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """``a`` as a C-contiguous float64 array (itself when it is one: the kernel's input)."""
    if a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


@dataclass(frozen=True)
class FlightGains:
    """Gains and limits of :class:`CascadedFlightController`.

    Position loop (as accelerations: ``a = kp e + kd de + ki int e``) and attitude loop (as
    natural frequency ``omega_n`` [rad/s] and damping ratio of the rotational dynamics per
    axis, turned into torque gains with the inertia).

    The defaults of the position loop, z included, and of the roll/pitch bandwidth are the
    choice of the flight controllers' tuning procedure, ``tools/tune_flight.py``: a seeded
    random search with a local refinement over ``kp_xy``, ``kp_z`` 2-40, ``ki_xy``, ``ki_z``
    0.2-8, the damping ratios ``kd / (2 sqrt(kp))`` 0.5-1.5 and ``att_omega_rp`` 12-32 rad/s,
    minimising the mean 3D RMS tracking error of the flight experiments (take-off, cruise,
    landing) on the twin at the ``default`` level over tuning seeds 1000-1019; the flight MPC's
    weights are tuned by the same procedure with the same budget. The stored choice is
    ``docs/results/flight-tuning.json``; the flight table reports other seeds.
    """

    kp_xy: float = 40.0
    kd_xy: float = 18.0
    ki_xy: float = 1.05
    kp_z: float = 29.6
    kd_z: float = 12.4
    ki_z: float = 2.33
    integral_limit_m_s2: float = 2.0
    accel_xy_max_m_s2: float = 3.0
    accel_up_max_m_s2: float = 5.0
    accel_down_max_m_s2: float = 5.0
    tilt_max_rad: float = np.radians(25.0)
    att_omega_rp: float = 23.3
    att_omega_yaw: float = 4.0
    att_zeta: float = 0.9


@dataclass(frozen=True, eq=False)
class VehicleParams:
    """Rigid-body data of the flying robot.

    Attributes
    ----------
    mass_kg : total mass [kg]
    inertia_kg_m2 : (3,) principal moments about the centre of mass, body axes [kg m^2]
    gravity_m_s2 : gravity [m/s^2]
    mass_model : the base's and the limbs' mass properties, for a controller that follows the
        limbs (:class:`~morphomove.control.flight.dynamics.MassModel`; ``None``: not known, the
        ``mpc`` controller then takes the ideal twin's); the cascaded controller ignores it
    """

    mass_kg: float
    inertia_kg_m2: NDArray[np.float64]
    gravity_m_s2: float = 9.81
    mass_model: MassModel | None = None


@dataclass(frozen=True, eq=False)
class FlightOutput:
    """One control step: the desired wrench, the allocated thrusts and the desired tilt."""

    wrench: NDArray[np.float64]
    allocation: Allocation
    desired_rotation: NDArray[np.float64]


class CascadedFlightController:
    """Cascaded position/attitude controller with six-rotor allocation (state: the integral).

    Implements :class:`~morphomove.control.base.FlightController`: :meth:`step` gives the rotor
    thrusts, :meth:`step_output` the same step with the wrench and the desired attitude.

    Parameters
    ----------
    vehicle : mass, inertia, gravity
    rotors : rotor layout (mixer and limits)
    gains : :class:`FlightGains`
    """

    def __init__(
        self, vehicle: VehicleParams, rotors: RotorLayout, gains: FlightGains = FlightGains()
    ) -> None:
        self.vehicle = vehicle
        self.rotors = rotors
        self.gains = gains
        self.mixer = np.ascontiguousarray(mixer_matrix(rotors), dtype=np.float64)
        self.mixer_pinv: NDArray[np.float64] = np.ascontiguousarray(
            np.linalg.pinv(self.mixer), dtype=np.float64
        )
        j = np.asarray(vehicle.inertia_kg_m2, dtype=float)
        w = np.array([gains.att_omega_rp, gains.att_omega_rp, gains.att_omega_yaw])
        self._kr = j * w**2
        self._kw = j * 2.0 * gains.att_zeta * w
        self._inertia = j
        self._law = pack_law(
            (gains.kp_xy, gains.kp_xy, gains.kp_z),
            (gains.kd_xy, gains.kd_xy, gains.kd_z),
            (gains.ki_xy, gains.ki_xy, gains.ki_z),
            (
                gains.integral_limit_m_s2,
                gains.accel_xy_max_m_s2,
                gains.accel_up_max_m_s2,
                gains.accel_down_max_m_s2,
                float(np.tan(gains.tilt_max_rad)),
            ),
            float(vehicle.mass_kg),
            float(vehicle.gravity_m_s2),
            self._kr,
            self._kw,
            j,
        )
        self._thrust_max = float(rotors.thrust_max_n)
        self._out_size = out_size(self.mixer.shape[1])
        self._scales: tuple[float, float, bool] = (1.0, 1.0, False)
        self.integral = np.zeros(3)

    def reset(self) -> None:
        """Clear the integral (on take-off)."""
        self.integral = np.zeros(3)

    def step(
        self,
        state: FlightState,
        ref: RefPoint,
        yaw_rad: float,
        dt_s: float,
        *,
        thrust_scale: float = 1.0,
        integrate: bool = True,
    ) -> NDArray[np.float64]:
        """One control step: the ``(R,)`` rotor thrusts [N] (:meth:`step_output`)."""
        out = self._run(state, ref, yaw_rad, dt_s, thrust_scale, integrate)
        return out[: self.mixer.shape[1]]

    def step_output(
        self,
        state: FlightState,
        ref: RefPoint,
        yaw_rad: float,
        dt_s: float,
        *,
        thrust_scale: float = 1.0,
        integrate: bool = True,
    ) -> FlightOutput:
        """One control step with everything it computed.

        Parameters
        ----------
        state : measured state
        ref : reference position / velocity / acceleration
        yaw_rad : heading to hold [rad]
        dt_s : time since the last step [s] (for the integral)
        thrust_scale : multiplies the collective thrust (landing ramp-down: 1 -> 0)
        integrate : whether to update the integral (frozen while on the ground)
        """
        out = self._run(state, ref, yaw_rad, dt_s, thrust_scale, integrate)
        n = self.mixer.shape[1]
        alloc = Allocation(
            thrusts_n=out[:n].copy(),
            wrench=out[n + 4 : n + 8].copy(),
            rp_scale=self._scales[0],
            yaw_scale=self._scales[1],
            saturated=self._scales[2],
        )
        return FlightOutput(
            wrench=out[n : n + 4].copy(),
            allocation=alloc,
            desired_rotation=out[n + 8 :].reshape(3, 3),
        )

    def _run(
        self,
        state: FlightState,
        ref: RefPoint,
        yaw_rad: float,
        dt_s: float,
        thrust_scale: float,
        integrate: bool,
    ) -> NDArray[np.float64]:
        """One step of :func:`~.cascaded_kernels.cascaded_step` into a fresh output array
        (:func:`~.cascaded_kernels.out_size`); the allocation's scales into ``_scales``."""
        out = np.empty(self._out_size)
        integral = np.array(self.integral, dtype=np.float64)  # a new array, as each step made
        self._scales = cascaded_step(
            _f64(state.position_m),
            _f64(state.velocity_m_s),
            _f64(state.rotation),
            _f64(state.omega_rad_s),
            _f64(ref.position_m),
            _f64(ref.velocity_m_s),
            _f64(ref.accel_m_s2),
            float(yaw_rad),
            float(dt_s),
            float(thrust_scale),
            bool(integrate),
            integral,
            self._law,
            self.mixer,
            self.mixer_pinv,
            self._thrust_max,
            out,
        )
        self.integral = integral
        return out
