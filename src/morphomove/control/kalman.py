"""The Kalman estimator: a linear filter on position and velocity, an error-state filter on the
attitude (the ``kalman`` estimator of :mod:`morphomove.control.estimation`).

Equations of :class:`KalmanEstimator`
-------------------------------------
Translation, state ``x = (p, v)`` (world position [m], velocity [m/s]), covariance ``P``
(6 x 6); per tick of length ``dt``:

* prediction, IMU present and no leg odometry (flight): the accelerometer's specific force
  ``f`` rotated into the world is the input, ``a = R f + g`` with ``g = (0, 0, -9.81)``:
  ``p += v dt + a dt^2 / 2``, ``v += a dt``, ``P = F P F^T + Q`` with
  ``F = [[I, dt I], [0, I]]`` and the white-acceleration ``Q = q [[dt^3/3, dt^2/2],
  [dt^2/2, dt]] (x) I`` of spectral density ``q = sigma_f^2 dt + b_f^2 tau`` (the reading's
  white noise and its bias ``b_f`` [m/s^2] held for :attr:`KalmanConfig.bias_time_s`);
* prediction without an IMU: the same constant-velocity model with ``a = 0`` and
  ``q = (`` :attr:`KalmanConfig.walk_accel_psd` ``)^2``;
* leg odometry ``d = (dx, dy, dz)`` over the tick (standing, walking): dead reckoning
  replaces the position's motion model, ``p += R_z(psi) d``, ``P_pp += R_z Sigma R_z^T``;
  the velocity is predicted with the accelerometer (when there is an IMU) and corrected by
  the odometry's ``R_z d / dt`` as a measurement of covariance ``R_z Sigma R_z^T / dt^2``
  (without an IMU it is that velocity). The legs cannot tell that a stance foot slipped, so
  the position error grows with the distance walked. The legs' height over the floor
  (``height_m``, the floor at z = 0) is a measurement of ``p_z`` of variance
  :attr:`KalmanConfig.height_sigma_m` squared;
* a pose measurement ``z`` captured ``tau`` before now (the link's latency): under constant
  velocity the pose then was ``p - tau v``, so ``H = [I, -tau I]``,
  ``K = P H^T (H P H^T + R_z)^-1``, ``x += K (z - H x)``, ``P = (I - K H) P`` (kept
  symmetric).

Attitude ``R`` (body to world) with a per-axis error variance ``P_a`` (3,) [rad^2]:

* gyro ``w`` over ``dt``: ``R = R exp([w dt]x)``, ``P_a += (sigma_w^2 + b_w^2) dt^2``
  (reading noise and bias); without an IMU the heading is a random walk,
  ``P_a += (`` :attr:`KalmanConfig.yaw_rate_psd` ``)^2 dt``, turned only by the odometry's
  ``dpsi``;
* a pose measurement's rotation ``R_m``, brought to now with the latest gyro
  (``R_m exp([w tau]x)``): error ``e = log(R^T R_m)``, gain ``k = P_a / (P_a + sigma_m^2)``
  per axis, ``R = R exp([k e]x)``, ``P_a = (1 - k) P_a``.

The flight state's body rate is the latest gyro reading (zero without an IMU).

Noise model: a guess, not the simulation's figures
--------------------------------------------------
The filter does not read the noise the simulated sensors draw (the covariances and sigmas a
measurement carries are ignored): like a filter tuned for a real robot, it assumes round
figures of the sensors' class (:class:`KalmanConfig`: the motion capture's sub-millimetre
class, a BMI088-class IMU's data sheet, the encoders' quantisation over the leg), each one
scaled by :attr:`KalmanConfig.noise_scale`. ``tools/estimator_robustness.py`` measures the MPC
with the guess mis-set 3x either way (``docs/results/estimator-robustness.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose
from morphomove.control.kalman_kernels import gyro_predict, pose_correct, propagate
from morphomove.control.measurements import (
    STANDARD_GRAVITY_M_S2,
    ImuMeasurement,
    Measurement,
    OdometryMeasurement,
    PoseMeasurement,
    pose_of,
)
from morphomove.rotations import rot_z, yaw_of

_ZERO3 = np.zeros(3)
"""No acceleration (:meth:`KalmanEstimator._propagate` at constant velocity)."""


def inv3(s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inverse of a (3, 3) matrix by its adjugate and determinant (scalar arithmetic: at every
    control tick, where ``np.linalg.solve``'s overhead dwarfs the nine products).

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``s`` is singular (determinant zero or not finite).
    """
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(s, dtype=float).tolist()
    c00, c01, c02 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * c00 + b * c01 + c * c02
    if det == 0.0 or not math.isfinite(det):
        raise np.linalg.LinAlgError("singular 3 x 3 matrix")
    r = 1.0 / det
    return np.array(
        [
            [c00 * r, (c * h - b * i) * r, (b * f - c * e) * r],
            [c01 * r, (a * i - c * g) * r, (c * d - a * f) * r],
            [c02 * r, (b * g - a * h) * r, (a * e - b * d) * r],
        ]
    )


@dataclass(frozen=True)
class KalmanConfig:
    """Tuning of :class:`KalmanEstimator` (module docstring).

    Attributes
    ----------
    gravity_m_s2 : gravity removed from the accelerometer's specific force [m/s^2]
    walk_accel_psd : spectral density of the unmodelled acceleration without an IMU
        [m/s^2/sqrt(Hz)]: the canter gait's velocity turns by 90 deg between sub-steps
        (0.085 m/s along each diagonal at 0.12 m per 1 s sub-step), ~0.2 m/s^2 averaged over a
        sub-step; 0.5 leaves margin, the pose measurements correct it
    yaw_rate_psd : heading random walk without a gyro [rad/s/sqrt(Hz)] (the kinematic plant's
        heading drift, 2.4 mrad per 1 s sub-step, with margin)
    gyro_bias_rad_s, accel_bias_m_s2 : unmodelled sensor biases the filter allows for
        [rad/s, m/s^2]
    bias_time_s : how long a bias error is taken to persist in ``q`` [s]
    start_sigma_m, start_sigma_rad : uncertainty of the start pose [m, rad]
    height_sigma_m : std of the legs' height over the floor [m]: 5 mm, the feet's sinking and
        rolling and the encoders' error over the 0.31 m leg
    pose_sigma_m : assumed std of each motion-capture position component [m]: 1 mm, the
        "sub-millimetre" of the systems' data sheets rounded up (module docstring: a guess)
    pose_sigma_rad : assumed std of each motion-capture attitude component [rad]: 0.2 deg
        (1 mm over a marker base of a few decimetres, rounded up)
    gyro_density_rad_s_sqrt_hz : assumed gyro noise density: 0.02 deg/s/sqrt(Hz), a round
        figure of the BMI088 class's data sheets (0.014 typical)
    accel_density_m_s2_sqrt_hz : assumed accelerometer noise density: 200 ug/sqrt(Hz) (175
        typical)
    odometry_sigma_m, odometry_sigma_rad : assumed std of one tick's leg odometry [m, rad]:
        0.3 mm and 1 mrad, one encoder count's rounding over the 0.33 m hip-to-foot lever,
        rounded
    noise_scale : every assumed standard deviation above (not the start, height and bias
        figures) times this (1: the guess as stated; the robustness table sets 1/3 and 3)
    """

    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    walk_accel_psd: float = 0.5
    yaw_rate_psd: float = 0.01
    gyro_bias_rad_s: float = 1e-4
    accel_bias_m_s2: float = 0.01
    bias_time_s: float = 1.0
    start_sigma_m: float = 1e-3
    start_sigma_rad: float = 1e-3
    height_sigma_m: float = 0.005
    pose_sigma_m: float = 1e-3
    pose_sigma_rad: float = 0.2 * math.pi / 180.0
    gyro_density_rad_s_sqrt_hz: float = 0.02 * math.pi / 180.0
    accel_density_m_s2_sqrt_hz: float = 200e-6 * 9.81
    odometry_sigma_m: float = 0.3e-3
    odometry_sigma_rad: float = 1e-3
    noise_scale: float = 1.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.noise_scale) and self.noise_scale > 0.0):
            raise ValueError(f"noise_scale must be positive, got {self.noise_scale}")


class KalmanEstimator:
    """Kalman filter on position / velocity and an error-state filter on the attitude (module
    docstring)."""

    def __init__(self, config: KalmanConfig | None = None) -> None:
        self.config = config if config is not None else KalmanConfig()
        self.t_s = 0.0
        self.x = np.zeros(6)
        self.P = np.eye(6)
        self.R = np.eye(3)
        self.P_att = np.ones(3)
        self.omega = np.zeros(3)
        self._gravity = np.array([0.0, 0.0, -self.config.gravity_m_s2])
        cfg, k = self.config, self.config.noise_scale
        self._pose_var = np.array([(k * cfg.pose_sigma_m) ** 2] * 3)
        self._angle_var = np.full(3, (k * cfg.pose_sigma_rad) ** 2)
        self._gyro_density = k * cfg.gyro_density_rad_s_sqrt_hz
        self._gyro_psd2 = self._gyro_density**2
        self._gyro_bias2 = cfg.gyro_bias_rad_s**2
        self._accel_bias_q = cfg.accel_bias_m_s2**2 * cfg.bias_time_s
        self._accel_density = k * cfg.accel_density_m_s2_sqrt_hz
        self._odometry_cov = np.diag(
            [(k * cfg.odometry_sigma_m) ** 2] * 2 + [(k * cfg.odometry_sigma_rad) ** 2]
        )

    def reset(self, start: PoseMeasurement) -> None:
        """Start at ``start``, standing still (velocity zero, known to within 1 mm/s)."""
        cfg = self.config
        self.t_s = float(start.t_s)
        self.x = np.concatenate([np.asarray(start.position_m, dtype=float), np.zeros(3)])
        self.P = np.diag([cfg.start_sigma_m**2] * 3 + [1e-6] * 3)
        self.R = np.array(start.rotation, dtype=float)
        self.P_att = np.full(3, cfg.start_sigma_rad**2)
        self.omega = np.zeros(3)

    # ------------------------------------------------------------------ prediction
    def _propagate(self, dt: float, accel_world: NDArray[np.float64] | None, q: float) -> None:
        """Predict ``(p, v)`` and ``P`` over ``dt`` under the world acceleration
        ``accel_world`` (``None``: constant velocity) with the spectral density ``q`` (the
        kernel :func:`~morphomove.control.kalman_kernels.propagate`)."""
        with_accel = accel_world is not None
        a = _ZERO3 if accel_world is None else np.asarray(accel_world, dtype=np.float64)
        propagate(self.x, self.P, dt, a, with_accel, q)

    def _dead_reckon(
        self,
        odo: OdometryMeasurement,
        yaw_rad: float,
        accel_world: NDArray[np.float64] | None,
        accel_var: float = 0.0,
    ) -> None:
        rz = rot_z(yaw_rad)
        d = rz @ np.array([odo.delta_xy_m[0], odo.delta_xy_m[1], odo.delta_z_m])
        c = self._odometry_cov  # the assumed figure, not the measurement's own
        cov = rz @ np.diag([c[0, 0], c[1, 1], c[0, 0]]) @ rz.T
        cov[:2, :2] = rz[:2, :2] @ c[:2, :2] @ rz[:2, :2].T
        dt = max(odo.dt_s, 1e-9)
        self.x[:3] += d
        self.P[:3, :3] += cov
        self.P[:3, 3:] = 0.0
        self.P[3:, :3] = 0.0
        r_v = cov / dt**2 + 1e-12 * np.eye(3)
        if accel_world is None:
            self.x[3:] = d / dt
            self.P[3:, 3:] = r_v
        else:  # the accelerometer predicts the velocity, the legs' velocity corrects it
            self.x[3:] += dt * accel_world
            p_v = self.P[3:, 3:] + accel_var * np.eye(3)
            k = p_v @ np.linalg.inv(p_v + r_v)
            self.x[3:] += k @ (d / dt - self.x[3:])
            self.P[3:, 3:] = (np.eye(3) - k) @ p_v
        if odo.height_m is not None:  # the legs' height over the floor measures z
            var = self.P[2, 2] + self.config.height_sigma_m**2
            gain = self.P[2, :] / var
            self.x = self.x + gain * (odo.height_m - self.x[2])
            self.P = self.P - np.outer(gain, self.P[2, :])

    def step(self, t_s: float, measurements: Sequence[Measurement]) -> None:
        """Predict to ``t_s`` with the tick's IMU reading and leg odometry, then correct with
        its pose measurements (module docstring)."""
        cfg = self.config
        dt = max(0.0, float(t_s) - self.t_s)
        imu: list[ImuMeasurement] = []
        odo: list[OdometryMeasurement] = []
        poses: list[PoseMeasurement] = []
        for meas in measurements:  # one pass, in delivery order
            if isinstance(meas, ImuMeasurement):
                imu.append(meas)
            elif isinstance(meas, OdometryMeasurement):
                odo.append(meas)
            elif isinstance(meas, PoseMeasurement):
                poses.append(meas)
        yaw0 = yaw_of(self.R)
        for m in imu:  # attitude from the gyro
            gyro = np.array(m.gyro_rad_s, dtype=np.float64)
            gyro_predict(self.R, self.P_att, gyro, m.dt_s, self._gyro_psd2, self._gyro_bias2)
            self.omega = gyro
        if not imu:
            for o in odo:
                self.R = rot_z(o.delta_yaw_rad) @ self.R
                self.P_att[2] += float(self._odometry_cov[2, 2])
            self.P_att += cfg.yaw_rate_psd**2 * dt
        gravity = self._gravity
        if odo:
            accel, accel_var = None, 0.0
            if imu:
                accel = np.mean([self.R @ np.asarray(m.accel_m_s2) for m in imu], axis=0) + gravity
                accel_var = sum(
                    (self._accel_var(m) + cfg.accel_bias_m_s2**2) * m.dt_s**2 for m in imu
                )
            for o in odo:
                self._dead_reckon(o, yaw0, accel, accel_var)
        elif imu:
            for m in imu:
                a = self.R @ np.asarray(m.accel_m_s2) + gravity
                q = self._accel_var(m) * m.dt_s + self._accel_bias_q
                self._propagate(m.dt_s, a, q)
        elif dt > 0.0:
            self._propagate(dt, None, cfg.walk_accel_psd**2)
        self.t_s = float(t_s)
        for p in poses:
            self._correct(p)

    def _accel_var(self, m: ImuMeasurement) -> float:
        """The assumed variance of one accelerometer reading over ``m.dt_s``."""
        return self._accel_density**2 / max(m.dt_s, 1e-12)

    # ------------------------------------------------------------------ correction
    def _correct(self, m: PoseMeasurement) -> None:
        """Correct with the pose ``m`` captured before now (module docstring; the kernel
        :func:`~morphomove.control.kalman_kernels.pose_correct`)."""
        tau = max(0.0, self.t_s - m.t_s)
        position = np.ascontiguousarray(m.position_m, dtype=np.float64)
        rotation = np.ascontiguousarray(m.rotation, dtype=np.float64)
        ok = pose_correct(
            self.x,
            self.P,
            self.R,
            self.P_att,
            self.omega,
            position,
            rotation,
            tau,
            self._pose_var,
            self._angle_var,
        )
        if not ok:
            raise np.linalg.LinAlgError("singular 3 x 3 matrix")

    # ------------------------------------------------------------------ outputs
    def pose(self) -> BodyPose:
        """The estimated pose at the last step."""
        return pose_of(self.t_s, self.x[:3], self.R)

    def flight_state(self) -> FlightState:
        """Estimated position, velocity, attitude and the latest gyro rate."""
        return FlightState(
            position_m=self.x[:3].copy(),
            velocity_m_s=self.x[3:].copy(),
            rotation=self.R.copy(),
            omega_rad_s=self.omega.copy(),
        )


def kalman_estimator(gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> KalmanEstimator:
    """A :class:`KalmanEstimator` with the default tuning under ``gravity_m_s2`` [m/s^2] (the
    ``kalman`` estimator's factory)."""
    return KalmanEstimator(KalmanConfig(gravity_m_s2=gravity_m_s2))
