"""The messages a plant's sensors send to the robot's state estimator (pure numpy).

A controller never reads the simulator's state: the plant turns its true state into these
measurements (:mod:`morphomove.sim.sensors`), the estimator of
:mod:`morphomove.control.estimation` turns them into the pose and flight state the controllers
get, as a real robot's flight computer turns a motion-capture stream, its IMU and its leg
encoders into a state estimate.

Frames: world z up; body frame x forward, z up; rotations map body to world. Times are the
simulator's clock [s].

* :class:`PoseMeasurement`: an absolute pose (motion capture; the ``ideal`` sensor's truth),
  captured at ``t_s`` and delivered later by the link's latency.
* :class:`ImuMeasurement`: the IMU's mean angular rate and specific force over the interval
  ``dt_s`` ending at ``t_s`` (what a strapdown integration of delta-angles and delta-velocities
  gives).
* :class:`OdometryMeasurement`: the body's displacement over ``dt_s`` ending at ``t_s``, in the
  body frame at the interval's start, from the legs' joint encoders and the stance feet.
* :class:`RangeMeasurement`: a downward rangefinder's distance to the surface below.
* :class:`FlowMeasurement`: a downward optical-flow sensor's image rate of the surface below.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.rotations import euler_zyx

STANDARD_GRAVITY_M_S2 = 9.81
"""Gravity the accelerometer's specific force is corrected by [m/s^2] (the plant passes the
robot's ``gravity_m_s2``)."""


@dataclass(frozen=True, eq=False)
class PoseMeasurement:
    """An absolute body pose.

    Attributes
    ----------
    t_s : capture time [s] (the pose is the body's at ``t_s``; it arrives later)
    position_m : (3,) body centre in the world [m]
    rotation : (3, 3) body-to-world rotation
    covariance : (6, 6) covariance of (position [m], rotation vector of the error, body frame
        [rad]) [m^2, m rad, rad^2] the sensor draws its noise with; zero for the ideal sensor
        (a record of the simulation: the Kalman filter assumes its own figures,
        :class:`~morphomove.control.kalman.KalmanConfig`)
    velocity_m_s : (3,) world velocity [m/s], sent only by the ``ideal`` sensor (``None``:
        not measured)
    omega_rad_s : (3,) body angular rate [rad/s], sent only by the ``ideal`` sensor
    attitude_rad : (yaw, roll, pitch) of ``rotation`` [rad] as the plant itself reads them,
        sent only by the ``ideal`` sensor, so that its pose is the plant's to the last bit
    """

    t_s: float
    position_m: NDArray[np.float64]
    rotation: NDArray[np.float64]
    covariance: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64] | None = None
    omega_rad_s: NDArray[np.float64] | None = None
    attitude_rad: tuple[float, float, float] | None = None


@dataclass(frozen=True, eq=False)
class ImuMeasurement:
    """The IMU's mean readings over the interval ``(t_s - dt_s, t_s]``.

    Attributes
    ----------
    t_s : end of the interval [s]
    dt_s : length of the interval [s]
    gyro_rad_s : (3,) mean angular rate, body frame [rad/s]
    accel_m_s2 : (3,) mean specific force (acceleration minus gravity), body frame [m/s^2]
        (standing still level: ``(0, 0, +g)``)
    gyro_sigma_rad_s : std of each gyro component of this reading (white noise) [rad/s]
    accel_sigma_m_s2 : std of each accelerometer component of this reading [m/s^2]
    """

    t_s: float
    dt_s: float
    gyro_rad_s: NDArray[np.float64]
    accel_m_s2: NDArray[np.float64]
    gyro_sigma_rad_s: float
    accel_sigma_m_s2: float


@dataclass(frozen=True, eq=False)
class OdometryMeasurement:
    """Leg odometry: how far the legs say the body moved over ``(t_s - dt_s, t_s]``.

    Attributes
    ----------
    t_s : end of the interval [s]
    dt_s : length of the interval [s]
    delta_xy_m : (2,) horizontal displacement in the body's heading frame at the interval's
        start [m]
    delta_yaw_rad : heading change [rad]
    covariance : (3, 3) covariance of (dx, dy, dyaw) [m^2, m rad, rad^2] (dz: as dx)
    delta_z_m : height change [m] (the body rising over its stance feet)
    height_m : height of the body centre above the floor the stance feet stand on, in the
        world frame the plant reports [m] (the floor at z = 0; ``None``: not measured)
    """

    t_s: float
    dt_s: float
    delta_xy_m: NDArray[np.float64]
    delta_yaw_rad: float
    covariance: NDArray[np.float64]
    delta_z_m: float = 0.0
    height_m: float | None = None


@dataclass(frozen=True, eq=False)
class RangeMeasurement:
    """A downward rangefinder's reading: the distance from the sensor, along the body's -z
    axis, to the first surface below (the floor, or the top of what the robot flies over).

    Attributes
    ----------
    t_s : time of the reading [s]
    range_m : distance from the sensor [m] (the sensor sits ``mount_depth_m`` below the body
        centre on the body's z axis; it sends nothing outside its valid span)
    """

    t_s: float
    range_m: float


@dataclass(frozen=True, eq=False)
class FlowMeasurement:
    """A downward optical-flow sensor's reading: the angular rate at which the surface point on
    the optical axis (the body's -z) moves through the image, body x and y [rad/s].

    For a body moving at ``v_b`` (body frame) turning at ``w`` with the sensor ``m`` below the
    centre and the surface ``d`` below the sensor, ``flow = -(v_b + w x (0, 0, -m))_xy / d +
    (w_y, -w_x)``: the translation scaled by the range plus the rotation the gyro compensates
    (the sign: the surface moves back through the image as the body flies forward).

    Attributes
    ----------
    t_s : time of the reading [s]
    flow_rad_s : (2,) image rate about body x, y [rad/s]
    """

    t_s: float
    flow_rad_s: NDArray[np.float64]


Measurement = (
    PoseMeasurement | ImuMeasurement | OdometryMeasurement | RangeMeasurement | FlowMeasurement
)
"""Any message a sensor sends."""


def pose_of(t_s: float, position_m: NDArray[np.float64], rotation: NDArray[np.float64]) -> BodyPose:
    """The :class:`~morphomove.control.commands.BodyPose` of a position (3,) [m] and a
    body-to-world rotation (3, 3): yaw, roll and pitch [rad] as the twin reads them (z-y-x
    Euler angles, :func:`morphomove.rotations.euler_zyx`)."""
    yaw, roll, pitch = euler_zyx(rotation)
    return BodyPose(
        t_s=float(t_s),
        x_m=float(position_m[0]),
        y_m=float(position_m[1]),
        z_m=float(position_m[2]),
        yaw_rad=yaw,
        roll_rad=roll,
        pitch_rad=pitch,
    )
