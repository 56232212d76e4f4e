"""Fusing a downward rangefinder and optical-flow sensor into the Kalman estimator (the
``kalman-flow`` estimator of :mod:`morphomove.control.estimation`, the ``onboard`` sensor's).

:class:`FlowKalmanEstimator` is the :class:`~morphomove.control.kalman.KalmanEstimator`
(its prediction by the IMU and the leg odometry, its corrections) plus two measurement updates
per tick, after the prediction, on the translation state ``x = (p, v)`` (world) with the
estimated attitude ``R`` (body to world) and the latest gyro rate ``w``:

* **range** ``r`` (:class:`~morphomove.control.measurements.RangeMeasurement`): the sensor
  looks down the body's -z axis from ``m`` below the centre, so over a floor at z = 0 the body
  is ``z = (r + m) R_zz`` high (``R_zz`` the cosine of the tilt): a measurement of ``p_z`` with
  ``H = e_z``, variance ``(sigma_r R_zz)^2``, accepted when the innovation is within
  :attr:`DownwardConfig.range_gate` standard deviations of its own spread ``S = P_zz +
  sigma^2``. Over an obstacle the range is short by the obstacle's height: a jump the gate
  rejects (ArduPilot's EKF3 gates its range innovations the same way, 5 sigma by default);
  the range still scales the flow, which sees the same surface;
* **flow** ``f`` (:class:`~morphomove.control.measurements.FlowMeasurement`), scaled by the
  latest range (no older than :attr:`DownwardConfig.range_max_age_s`; none: no update): the
  gyro's rotation removed, ``v_s = -r (f - (w_y, -w_x))`` is the sensor's horizontal velocity
  over the surface, ``v_b = v_s - (w x (0, 0, -m))_xy`` the body's, in the body frame. It
  measures ``(R^T v)_xy``: ``H = [0, R[:, :2]^T]`` (2 x 6), noise ``(r sigma_f)^2 +
  (sigma_r |f_t|)^2`` per axis (``f_t`` the translational flow), the standard update
  ``K = P H^T S^-1``, ``x += K (z - H x)``, ``P = (I - K H) P`` (kept symmetric), skipped when
  the innovation is beyond :attr:`DownwardConfig.flow_gate` standard deviations.

The flow corrects the velocity only (the position's gain rows are zero, ``P`` by the Joseph
form): the position integrates the corrected velocity, where the full gain would move it by
centimetres at every reading through the position-velocity covariance, jitter the flight
controller turns into tilt.

**In flight, a horizontal acceleration bias** ``b`` (world frame, x and y): without a gravity
reference the attitude drifts with the gyro's noise (about 1 mrad over a walk and a flight,
10 mm/s^2 of the gravity projected sideways), a constant acceleration error the filter's white
noise model cannot absorb: the flow's proportional correction would leave a steady velocity
error of ``b`` over its bandwidth (2-3 cm/s, 20 cm over a flight). ``b`` integrates the flow's
velocity innovation ``nu`` (world frame), ``b -= nu dt / T_b^2``
(:attr:`DownwardConfig.bias_time_s`), and every flying prediction takes it out,
``v -= b dt``, ``p -= b dt^2 / 2``: the integral action of a PI observer (ArduPilot's EKF3
carries accelerometer bias states for the same reason). Standing and walking it is neither
learned nor applied (the legs' odometry carries the velocity there).

In flight the flow bounds the velocity error (and so the position's drift rate) the
integrated accelerometer leaves; the range holds the height. Standing and walking, the leg
odometry carries the position as before (its dead reckoning does not correlate position and
velocity), the flow corrects the velocity and the range, like the legs, the height.

**Noise model: a guess**, not the simulated figures (the rule of
:mod:`morphomove.control.kalman`): :class:`DownwardConfig`, each deviation scaled by the
estimator's :attr:`~morphomove.control.kalman.KalmanConfig.noise_scale`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.kalman import STANDARD_GRAVITY_M_S2, KalmanConfig, KalmanEstimator
from morphomove.control.measurements import (
    FlowMeasurement,
    Measurement,
    OdometryMeasurement,
    PoseMeasurement,
    RangeMeasurement,
)

Vector = NDArray[np.float64]


@dataclass(frozen=True)
class DownwardConfig:
    """The estimator's assumptions about the downward sensors (module docstring).

    Attributes
    ----------
    range_sigma_m : assumed std of a range reading [m]: 20 mm, the VL53L1X data sheet's
        +-20 mm ranging error taken as one standard deviation (the simulation draws 10 mm)
    flow_sigma_rad_s : assumed std of each flow component [rad/s]: 0.1, twice the class's
        0.05 rad/s (ArduPilot SITL's ``SIM_FLOW_RND``), rounded as the IMU guesses are (the
        simulation draws 0.05); ArduPilot EKF3's conservative default ``EK3_FLOW_M_NSE`` 0.25
        left the velocity to the accelerometer on the default mission
    mount_depth_m : the sensors' depth below the body centre [m]: 0.04, the robot's nominal
        geometry (the core's under side), not a noise figure
    range_gate : range innovations beyond this many standard deviations are rejected (an
        obstacle below): 5, EKF3's default (``EK3_RNG_I_GATE`` 500)
    flow_gate : flow innovations beyond this many standard deviations are rejected: 3, EKF3's
        default (``EK3_FLOW_I_GATE`` 300)
    range_max_age_s : the flow is scaled by a range no older than this [s] (the ranger reads
        at 30 Hz: three readings)
    bias_time_s : time constant ``T_b`` of the flight's horizontal acceleration bias [s],
        ``b' = -nu / T_b^2`` on the flow's world-frame velocity innovation ``nu``: 1.5 s,
        chosen on seeds 0, 6, 8 and 10 of the default mission (3 s left 2-3 cm/s of velocity
        error through the flight); with the flow's own correction (a velocity bandwidth of
        0.3-0.5 rad/s at 2 m) the loop is damped at about 0.3
    max_accel_bias_m_s2 : the largest bias taken [m/s^2]: 0.1, a 10 mrad tilt error
    """

    range_sigma_m: float = 0.02
    flow_sigma_rad_s: float = 0.1
    mount_depth_m: float = 0.04
    range_gate: float = 5.0
    flow_gate: float = 3.0
    range_max_age_s: float = 0.1
    bias_time_s: float = 1.5
    max_accel_bias_m_s2: float = 0.1


def _gated_update(
    x: Vector,
    p: Vector,
    h: Vector,
    innovation: Vector,
    r: Vector,
    gate: float,
    states: slice = slice(0, 6),
) -> tuple[Vector, Vector, bool]:
    """The Kalman update of ``(x, P)`` by an innovation (k,) with ``H`` (k, 6) and noise ``R``
    (k, k), correcting only the ``states`` (the others' gain rows zero; ``P`` by the Joseph
    form, which holds for any gain); unchanged (and ``False``) when the innovation's
    normalised square ``y^T S^-1 y`` exceeds ``gate^2`` per component."""
    ph = p @ h.T
    s_inv = np.linalg.inv(h @ ph + r)
    if float(innovation @ s_inv @ innovation) > gate * gate * len(innovation):
        return x, p, False
    k = np.zeros_like(ph)
    k[states] = (ph @ s_inv)[states]
    x_new = x + k @ innovation
    a = np.eye(len(x)) - k @ h
    p_new = a @ p @ a.T + k @ r @ k.T
    return x_new, 0.5 * (p_new + p_new.T), True


def range_update(
    x: Vector,
    p: Vector,
    rotation: Vector,
    range_m: float,
    sigma_m: float,
    mount_depth_m: float,
    gate: float,
) -> tuple[Vector, Vector, bool]:
    """Correct ``(x, P)`` by a range reading (module docstring); returns the new pair and
    whether the reading was accepted (``False``: gated out, or the body's z axis not down)."""
    cos_tilt = float(rotation[2, 2])
    if cos_tilt <= 0.1:
        return x, p, False
    height = (range_m + mount_depth_m) * cos_tilt
    h = np.zeros((1, 6))
    h[0, 2] = 1.0
    r = np.array([[(sigma_m * cos_tilt) ** 2 + 1e-12]])
    return _gated_update(x, p, h, np.array([height - x[2]]), r, gate)


def flow_body_velocity(
    flow_rad_s: Vector, omega_rad_s: Vector, range_m: float, mount_depth_m: float
) -> Vector:
    """The body's horizontal velocity in its own frame (2,) [m/s] a flow reading and a range
    say, with the gyro's rotation removed (module docstring)."""
    w = omega_rad_s
    v_sensor = -range_m * (np.asarray(flow_rad_s, dtype=float) - np.array([w[1], -w[0]]))
    return v_sensor - np.array([-mount_depth_m * w[1], mount_depth_m * w[0]])


def flow_update(
    x: Vector,
    p: Vector,
    rotation: Vector,
    v_body_xy: Vector,
    sigma_m_s: float,
    gate: float,
) -> tuple[Vector, Vector, bool]:
    """Correct ``(x, P)`` by a measured body-frame horizontal velocity (2,) [m/s] of std
    ``sigma_m_s`` per axis (module docstring)."""
    h = np.zeros((2, 6))
    h[:, 3:] = np.asarray(rotation, dtype=float)[:, :2].T
    r = np.eye(2) * (sigma_m_s**2 + 1e-12)
    return _gated_update(x, p, h, np.asarray(v_body_xy) - h @ x, r, gate, slice(3, 6))


class FlowKalmanEstimator(KalmanEstimator):
    """The Kalman estimator with the rangefinder and optical-flow updates and, in flight, the
    horizontal acceleration bias (module docstring).

    Attributes
    ----------
    downward : the downward sensors' assumed noise and geometry
    accel_bias : (2,) the estimated world-frame horizontal acceleration error [m/s^2]
    range_rejected : range readings the gate rejected so far (an obstacle below)
    """

    def __init__(
        self, config: KalmanConfig | None = None, downward: DownwardConfig | None = None
    ) -> None:
        super().__init__(config)
        self.downward = downward if downward is not None else DownwardConfig()
        self._range: tuple[float, float] | None = None  # (t [s], range [m])
        self._flow_t: float | None = None
        self.accel_bias = np.zeros(2)
        self.range_rejected = 0

    def reset(self, start: PoseMeasurement) -> None:
        """Start at ``start`` (:meth:`KalmanEstimator.reset`), with no range, no bias."""
        super().reset(start)
        self._range, self._flow_t = None, None
        self.accel_bias = np.zeros(2)
        self.range_rejected = 0

    def step(self, t_s: float, measurements: Sequence[Measurement]) -> None:
        """The Kalman estimator's step, the bias removed in flight, then this tick's range and
        flow updates."""
        t0 = self.t_s
        super().step(t_s, measurements)
        flying = not any(isinstance(m, OdometryMeasurement) for m in measurements)
        if flying:  # the prediction integrated the biased acceleration: take the bias out
            dt = self.t_s - t0
            self.x[3:5] -= self.accel_bias * dt
            self.x[0:2] -= 0.5 * dt * dt * self.accel_bias
        for m in measurements:
            if isinstance(m, RangeMeasurement):
                self._range_update(m)
        for m in measurements:
            if isinstance(m, FlowMeasurement):
                self._flow_update(m, flying)

    def _range_update(self, m: RangeMeasurement) -> None:
        cfg = self.downward
        self._range = (float(m.t_s), float(m.range_m))
        self.x, self.P, ok = range_update(
            self.x, self.P, self.R, m.range_m, self.config.noise_scale * cfg.range_sigma_m,
            cfg.mount_depth_m, cfg.range_gate,
        )  # fmt: skip
        self.range_rejected += 0 if ok else 1

    def _flow_update(self, m: FlowMeasurement, flying: bool) -> None:
        cfg, k = self.downward, self.config.noise_scale
        if self._range is None or self.t_s - self._range[0] > cfg.range_max_age_s:
            return
        r = self._range[1]
        v_b = flow_body_velocity(m.flow_rad_s, self.omega, r, cfg.mount_depth_m)
        f_t = float(np.linalg.norm(v_b)) / max(r, 1e-3)
        sigma = math.hypot(r * k * cfg.flow_sigma_rad_s, k * cfg.range_sigma_m * f_t)
        innovation_w = (self.R[:, :2] @ (v_b - self.R[:, :2].T @ self.x[3:]))[:2]
        self.x, self.P, ok = flow_update(self.x, self.P, self.R, v_b, sigma, cfg.flow_gate)
        dt = 0.0 if self._flow_t is None else min(self.t_s - self._flow_t, cfg.range_max_age_s)
        self._flow_t = self.t_s
        if ok and flying:  # the integral of the innovation: b' = -nu / T_b^2
            b = self.accel_bias - innovation_w * dt / cfg.bias_time_s**2
            self.accel_bias = np.clip(b, -cfg.max_accel_bias_m_s2, cfg.max_accel_bias_m_s2)


def flow_kalman_estimator(gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> FlowKalmanEstimator:
    """A :class:`FlowKalmanEstimator` with the default tuning under ``gravity_m_s2`` [m/s^2]
    (the ``kalman-flow`` estimator's factory)."""
    return FlowKalmanEstimator(KalmanConfig(gravity_m_s2=gravity_m_s2))
