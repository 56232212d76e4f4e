"""The sensors' parameters: a motion-capture system, the flight computer's IMU, the joint
encoders leg odometry reads and the downward rangefinder and optical-flow sensor, each from its
data sheet (sources beside every default; the page
``docs/models/sensing.md`` collects them). The sensor models of :mod:`morphomove.sim.sensors`
draw their noise from these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DEG = math.pi / 180.0
"""One degree [rad]."""


@dataclass(frozen=True)
class MocapSpec:
    """A motion-capture system streaming the body's rigid-body pose to the robot.

    Defaults: an OptiTrack Prime 13 / Vicon Vantage class system (data sheets: 240 Hz / up to
    330 Hz at full resolution, sub-millimetre marker accuracy, a few milliseconds from exposure
    to the solved pose). Assumptions, since the robot's papers name no system:

    Attributes
    ----------
    rate_hz : poses per second [Hz]: 120, a common streaming rate in aerial-robot labs (half
        the Prime 13's 240 Hz; the ROS link, not the cameras, limits it)
    position_sigma_m : std of each position component [m]: 0.3 mm, the rigid-body jitter of a
        marker set seen by several cameras (the data sheets quote +-0.2 mm per marker)
    angle_sigma_rad : std of each orientation-error component [rad]: 0.1 deg (0.3 mm of
        marker jitter over a ~0.2 m marker base is 0.09 deg)
    latency_s : capture to arrival at the robot [s]: 5 ms for the cameras and the solver plus
        10 ms for the ROS bridge and the Wi-Fi link, 15 ms in all
    bias_m : (x, y, z) calibration error [m]: every measured position is the true one offset
        by this in the world frame (``simulator.mocap_bias_m``; default none)
    bias_yaw_rad : a mis-registered marker set [rad]: every measured attitude is the true one
        turned by this about the world's vertical (``simulator.mocap_bias_yaw_deg``)
    """

    rate_hz: float = 120.0
    position_sigma_m: float = 0.3e-3
    angle_sigma_rad: float = 0.1 * DEG
    latency_s: float = 0.015
    bias_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bias_yaw_rad: float = 0.0

    @property
    def biased(self) -> bool:
        """Whether the system measures with a calibration error."""
        return any(b != 0.0 for b in self.bias_m) or self.bias_yaw_rad != 0.0

    @property
    def period_s(self) -> float:
        """Time between two captures [s]."""
        return 1.0 / self.rate_hz


@dataclass(frozen=True)
class ImuSpec:
    """A MEMS IMU on the flight computer. Defaults: Bosch BMI088 (data sheet
    BST-BMI088-DS001, typical values), the IMU of the Pixhawk-class flight controllers.

    Attributes
    ----------
    gyro_density_rad_s_sqrt_hz : gyro noise density, 0.014 deg/s/sqrt(Hz)
    gyro_bias_rad_s : residual gyro bias per axis (std) [rad/s]: the data sheet's bias
        stability, 2 deg/h, the offset itself calibrated standing before the run
    accel_density_m_s2_sqrt_hz : accelerometer noise density, 175 ug/sqrt(Hz)
    accel_bias_m_s2 : residual accelerometer bias per axis (std) [m/s^2]: 0.2 mg, the offset's
        temperature drift (0.2 mg/K, data sheet TCO) over ~1 K after the calibration
    """

    gyro_density_rad_s_sqrt_hz: float = 0.014 * DEG
    gyro_bias_rad_s: float = 2.0 * DEG / 3600.0
    accel_density_m_s2_sqrt_hz: float = 175e-6 * 9.80665
    accel_bias_m_s2: float = 0.2e-3 * 9.80665


@dataclass(frozen=True)
class EncoderSpec:
    """The joint encoders leg odometry reads. Default: Dynamixel servos' contactless absolute
    encoders, 4096 pulses per revolution.

    Attributes
    ----------
    counts_per_rev : encoder resolution; one count is 2 pi / 4096 = 1.53 mrad, a uniform
        quantisation error of std 1.53 / sqrt(12) = 0.44 mrad
    lever_m : distance from a joint to the foot the error acts over [m]: 0.33 m, the hip to
        foot lever (0.31 m below, 0.06-0.18 m out)
    stance_width_m : distance between a stance pair's feet [m] (2 x (0.12 + 0.13) m), which
        turns foot errors into a heading error
    """

    counts_per_rev: int = 4096
    lever_m: float = 0.33
    stance_width_m: float = 0.5

    @property
    def resolution_rad(self) -> float:
        """One encoder count [rad]."""
        return 2.0 * math.pi / self.counts_per_rev

    def substep_sigma(self) -> tuple[float, float]:
        """(std of each horizontal component [m], of the heading [rad]) of one sub-step's leg
        odometry: per foot three joints of ``lever_m * resolution / sqrt(12)``
        (x sqrt(3)); a stroke is the difference of two readings (x sqrt(2)); the body is the
        mean of the two stance feet (/ sqrt(2)); the heading is the difference of the two
        feet's lateral errors over ``stance_width_m`` (x sqrt(2) / width). 0.25 mm and
        1.0 mrad for the defaults."""
        foot = self.lever_m * self.resolution_rad / math.sqrt(12.0) * math.sqrt(3.0)
        xy = foot * math.sqrt(2.0) / math.sqrt(2.0)
        yaw = foot * math.sqrt(2.0) * math.sqrt(2.0) / self.stance_width_m
        return xy, yaw


@dataclass(frozen=True)
class RangefinderSpec:
    """A downward time-of-flight rangefinder under the body, the height sensor of an indoor
    multirotor. Defaults: an ST VL53L1X (data sheet DS12385) in its long distance mode, the
    ranger of the Bitcraze Flow deck v2 and of many PMW3901 flow boards.

    Attributes
    ----------
    rate_hz : readings per second [Hz]: 30, the long mode's shortest timing budget (33 ms)
    min_range_m, max_range_m : the valid span [m]: 0.04 to 4.0 m (data sheet, long mode, dark;
        under strong ambient light the span shortens: assumed indoors). Outside it the sensor
        reports nothing
    sigma_m : std of a reading [m]: 10 mm, the data sheet's +-20 mm ranging error taken as two
        standard deviations (an assumption: the data sheet quotes the bound, not a spread)
    mount_depth_m : how far below the body centre the sensor looks out [m]: 0.04 m, the under
        side of the 8 cm core (``MorphoGearParams.body_thickness_m / 2``; an assumption, the
        papers do not show a rangefinder)
    """

    rate_hz: float = 30.0
    min_range_m: float = 0.04
    max_range_m: float = 4.0
    sigma_m: float = 0.010
    mount_depth_m: float = 0.04

    @property
    def period_s(self) -> float:
        """Time between two readings [s]."""
        return 1.0 / self.rate_hz


@dataclass(frozen=True)
class OpticalFlowSpec:
    """A downward optical-flow sensor beside the rangefinder: the angular rate at which the
    surface below moves through its image. Defaults: a PixArt PMW3901 (data sheet
    PMW3901MB-TXQT: 42 deg field of view, 80 mm to infinity, up to 7.4 rad/s), the chip of the
    Bitcraze Flow deck v2 and of the CubePilot HereFlow.

    Attributes
    ----------
    rate_hz : readings per second [Hz]: 100 (the chip's motion registers read every 10 ms,
        as the Flow deck's driver does)
    min_range_m : the image is out of focus closer than this [m]: 0.08 (data sheet); then
        the sensor reports no flow
    max_rate_rad_s : the largest image rate the chip tracks [rad/s]: 7.4 (data sheet); a
        faster image is lost
    sigma_rad_s : std of each component of a reading [rad/s]: 0.05 rad/s, ArduPilot's SITL
        default (``SIM_FLOW_RND``) for such sensors (an assumption: the data sheet gives no
        noise figure)
    """

    rate_hz: float = 100.0
    min_range_m: float = 0.08
    max_rate_rad_s: float = 7.4
    sigma_rad_s: float = 0.05

    @property
    def period_s(self) -> float:
        """Time between two readings [s]."""
        return 1.0 / self.rate_hz
