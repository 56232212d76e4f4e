"""The sensor role: what the robot measures of the simulator's true state, and how badly.

A plant runs a :class:`PoseSensor` at its control or sample rate
(:meth:`PoseSensor.measure`, one call per tick with the :class:`TrueState`), hands the
:mod:`~morphomove.control.measurements` it returns to the estimator the sensor names
(:mod:`morphomove.control.estimation`), and gives the controllers only the estimate. The
sensor draws its noise from a child of the plant's generator
(:meth:`numpy.random.Generator.spawn`), so a sensor never changes the plant's disturbance
draws and the same seed gives the same run.

Built-in sensors (:func:`make_sensor`):

* ``ideal``: the truth, no noise, no latency, every tick, with the true velocity and body
  rate (estimator ``passthrough``): the controllers get exactly the simulator's state.
* ``mocap``: a motion-capture pose (:class:`MocapSpec`) plus the flight computer's IMU
  (:class:`ImuSpec`), estimator ``kalman``. A calibration error of the system
  (:attr:`MocapSpec.bias_m`, :attr:`MocapSpec.bias_yaw_rad`; the scenario's
  ``simulator.mocap_bias_m`` and ``simulator.mocap_bias_yaw_deg``, :func:`scenario_sensor`)
  offsets every measured pose, the start pose included: the robot trusts it.
* ``onboard``: the IMU plus leg odometry from the joint encoders (:class:`EncoderSpec`) and a
  downward rangefinder and optical-flow sensor (:class:`RangefinderSpec`,
  :class:`OpticalFlowSpec`, :mod:`morphomove.sim.downward`), no absolute horizontal position
  (estimator ``kalman-flow``): the position drifts with every slip the legs cannot see, and in
  flight with the integrated error of the flow's velocity.

The MorphoGear papers do not say how the real robot's pose was measured (motion capture,
odometry or none; /work/shared/docs/morphogear-facts.md), so ``mocap``, the default, is an
assumption: a laboratory with motion capture, as most legged and aerial robot labs test in.
The sensors' parameters (:class:`MocapSpec`, :class:`ImuSpec`, :class:`EncoderSpec`,
:class:`RangefinderSpec`, :class:`OpticalFlowSpec`) are in
:mod:`morphomove.sim.sensor_specs`, the true state (:class:`TrueState`, :class:`TruthBuffer`) in
:mod:`morphomove.sim.truth`, the ``onboard`` sensor in :mod:`morphomove.sim.onboard`; all are
importable from here. Sources and derivations are beside
each constant; the page ``docs/models/sensing.md`` collects them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose
from morphomove.control.estimation import Estimator, make_estimator
from morphomove.control.measurements import (
    Measurement,
    OdometryMeasurement,
    PoseMeasurement,
)
from morphomove.registry import Registry
from morphomove.rotations import rot_z, so3_exp
from morphomove.sim.imu import ImuModel
from morphomove.sim.onboard import OnboardSensor
from morphomove.sim.sensor_specs import (
    DEG,
    EncoderSpec,
    ImuSpec,
    MocapSpec,
    OpticalFlowSpec,
    RangefinderSpec,
)
from morphomove.sim.truth import TrueState, TruthBuffer

__all__ = [
    "DEFAULT_SENSOR",
    "DEG",
    "EncoderSpec",
    "IdealSensor",
    "ImuSpec",
    "MocapSensor",
    "MocapSpec",
    "OnboardSensor",
    "OpticalFlowSpec",
    "PoseSensor",
    "RangefinderSpec",
    "Sensing",
    "SensorFactory",
    "TrueState",
    "TruthBuffer",
    "make_sensor",
    "register_sensor",
    "scenario_sensor",
    "sensor_names",
]


@runtime_checkable
class PoseSensor(Protocol):
    """What a plant runs to produce measurements from its true state.

    Attributes
    ----------
    name : the registered name (``ideal``, ``mocap``, ``onboard``)
    estimator : the registered estimator that turns these measurements into a state
        (:func:`morphomove.control.estimation.make_estimator`)
    encoder : the joint encoders the plant's leg odometry reads (``None``: the sensor uses no
        leg odometry and the plant computes none)
    """

    name: str
    estimator: str
    encoder: EncoderSpec | None

    def start(
        self, truth: TrueState, rng: np.random.Generator, gravity_m_s2: float
    ) -> PoseMeasurement:
        """Begin a run at ``truth`` (biases drawn from ``rng``); return the start pose the
        estimator is reset with (the robot is placed at a known start)."""
        ...

    def measure(
        self, truth: TrueState, odometry: OdometryMeasurement | None = None
    ) -> list[Measurement]:
        """The measurements that arrive at ``truth.t_s`` (one call per plant tick; the
        plant's ``odometry`` over the tick is passed on when the sensor uses it)."""
        ...


def _exact(truth: TrueState) -> PoseMeasurement:
    return PoseMeasurement(
        truth.t_s,
        truth.position_m,
        truth.rotation,
        np.zeros((6, 6)),
        velocity_m_s=truth.velocity_m_s,
        omega_rad_s=truth.omega_rad_s,
        attitude_rad=truth.attitude_rad,
    )


class IdealSensor:
    """The truth at every tick (velocity and rate included), no noise, no latency."""

    name = "ideal"
    estimator = "passthrough"
    encoder: EncoderSpec | None = None

    def start(
        self, truth: TrueState, rng: np.random.Generator, gravity_m_s2: float
    ) -> PoseMeasurement:
        """The true start pose."""
        return _exact(truth)

    def measure(
        self, truth: TrueState, odometry: OdometryMeasurement | None = None
    ) -> list[Measurement]:
        """The true state now."""
        return [_exact(truth)]


class MocapSensor:
    """Motion-capture poses at :attr:`MocapSpec.rate_hz`, delayed by the latency, plus the
    flight computer's IMU every tick.

    Captures fall on the grid ``k / rate`` of the simulator clock; a tick delivers the newest
    capture that has arrived (``k / rate + latency <= t``) and not been delivered yet, read
    from the true states of the last ticks (:class:`TruthBuffer`), as a controller reading
    the latest message of a ROS topic.
    """

    name = "mocap"
    estimator = "kalman"
    encoder: EncoderSpec | None = None

    def __init__(self, spec: MocapSpec | None = None, imu: ImuSpec | None = None) -> None:
        self.spec = spec if spec is not None else MocapSpec()
        self.imu_spec = imu if imu is not None else ImuSpec()
        self._imu = ImuModel(self.imu_spec)
        self._buffer = TruthBuffer()
        self._rng = np.random.default_rng(0)
        self._last_capture = -1
        spec = self.spec
        cov = np.diag([spec.position_sigma_m**2] * 3 + [spec.angle_sigma_rad**2] * 3)
        cov.setflags(write=False)  # shared by every capture
        self._covariance = cov

    def start(
        self, truth: TrueState, rng: np.random.Generator, gravity_m_s2: float
    ) -> PoseMeasurement:
        """Clear the buffer, draw the IMU's biases; the start pose as the system measures it
        (the true one offset by the calibration error, without noise)."""
        self._rng = rng
        self._imu.start(rng, gravity_m_s2)
        self._buffer.clear()
        self._buffer.push(truth)
        self._last_capture = math.floor((truth.t_s - self.spec.latency_s) * self.spec.rate_hz)
        if not self.spec.biased:
            return _exact(truth)
        position, rotation = self._biased(truth.position_m, truth.rotation)
        return PoseMeasurement(truth.t_s, position, rotation, np.zeros((6, 6)))

    def _biased(
        self, position_m: NDArray[np.float64], rotation: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A pose as the system measures it: offset by :attr:`MocapSpec.bias_m` (world frame),
        turned by :attr:`MocapSpec.bias_yaw_rad` about the vertical."""
        spec = self.spec
        if not spec.biased:
            return position_m, rotation
        return position_m + np.asarray(spec.bias_m), rot_z(spec.bias_yaw_rad) @ rotation

    def _capture(self, truth: TrueState) -> PoseMeasurement:
        spec = self.spec
        noise = self._rng.normal(0.0, 1.0, 6)
        position, rotation = self._biased(truth.position_m, truth.rotation)
        return PoseMeasurement(
            truth.t_s,
            position + spec.position_sigma_m * noise[:3],
            rotation @ so3_exp(spec.angle_sigma_rad * noise[3:]),
            self._covariance,
        )

    def measure(
        self, truth: TrueState, odometry: OdometryMeasurement | None = None
    ) -> list[Measurement]:
        """The IMU's reading over the tick and the newest pose that arrived in it."""
        prev = self._buffer.latest
        self._buffer.push(truth)
        out: list[Measurement] = []
        reading = self._imu.read(prev, truth)
        if reading is not None:
            out.append(reading)
        k = math.floor((truth.t_s - self.spec.latency_s) * self.spec.rate_hz + 1e-9)
        if k > self._last_capture:
            self._last_capture = k
            captured = self._buffer.at(k * self.spec.period_s)
            if captured is not None:
                out.append(self._capture(captured))
        return out


SensorFactory = Callable[[], PoseSensor]
"""``factory() -> PoseSensor``: a fresh sensor for one plant."""

_SENSORS: Registry[SensorFactory] = roles.SENSORS

DEFAULT_SENSOR = "mocap"
"""The sensor of a plant built by name (``simulator.sensor``'s default)."""


def register_sensor(name: str, factory: SensorFactory | str, *, replace: bool = False) -> None:
    """Make sensor ``name`` available: ``factory()``, or its ``"module:attribute"`` (imported
    on first use); a later registration replaces one."""
    _SENSORS.register(name, factory, replace=replace)


def sensor_names() -> list[str]:
    """Registered sensors, sorted."""
    return _SENSORS.names()


def make_sensor(sensor: str | PoseSensor | None = None, key: str = "sensor") -> PoseSensor:
    """``sensor`` itself, or a new sensor of that registered name (``None``:
    :data:`DEFAULT_SENSOR`).

    Raises
    ------
    ScenarioError
        On ``key`` for an unknown name (CLI exit 2).
    """
    if sensor is None:
        sensor = DEFAULT_SENSOR
    if not isinstance(sensor, str):
        return sensor
    return _SENSORS.get(sensor, key)()


def scenario_sensor(sensor: str | PoseSensor | None, scenario: object = None) -> str | PoseSensor:
    """``sensor`` as the scenario's ``simulator:`` section configures it: a ``mocap`` sensor
    with the calibration error of ``simulator.mocap_bias_m`` and
    ``simulator.mocap_bias_yaw_deg`` (:class:`MocapSpec`); anything else, or no scenario, or
    no bias, as given (the plant factories pass theirs through this).

    Raises
    ------
    ScenarioError
        On key ``sensor`` for an unknown name.
    """
    spec = getattr(getattr(scenario, "spec", None), "simulator", None)
    if spec is None:
        return sensor if sensor is not None else DEFAULT_SENSOR
    bias = tuple(float(b) for b in getattr(spec, "mocap_bias_m", (0.0, 0.0, 0.0)))
    yaw = math.radians(float(getattr(spec, "mocap_bias_yaw_deg", 0.0)))
    if not any(bias) and yaw == 0.0:
        return sensor if sensor is not None else DEFAULT_SENSOR
    built = make_sensor(sensor)
    if not isinstance(built, MocapSensor):
        return built
    biased = replace(built.spec, bias_m=(bias[0], bias[1], bias[2]), bias_yaw_rad=yaw)
    return MocapSensor(biased, built.imu_spec)


class Sensing:
    """A plant's sensor and the estimator it feeds, run once per plant tick.

    Parameters
    ----------
    sensor : a :class:`PoseSensor` or a registered name (``None``: :data:`DEFAULT_SENSOR`)
    rng : the plant's generator; the sensor draws from a child of it
        (:meth:`numpy.random.Generator.spawn`), so the plant's own draws stay as without it
    gravity_m_s2 : the robot's gravity [m/s^2] (the IMU's specific force, the estimator)
    key : the option or scenario key a bad ``sensor`` name is reported on
    """

    def __init__(
        self,
        sensor: str | PoseSensor | None,
        rng: np.random.Generator,
        gravity_m_s2: float,
        key: str = "sensor",
    ) -> None:
        self.sensor = make_sensor(sensor, key)
        self.rng = rng.spawn(1)[0]
        self.gravity_m_s2 = float(gravity_m_s2)
        self.estimator: Estimator = make_estimator(self.sensor.estimator, self.gravity_m_s2)

    @property
    def name(self) -> str:
        """The sensor's registered name."""
        return self.sensor.name

    def start(self, truth: TrueState) -> None:
        """Begin a run at ``truth``: the estimator starts from the sensor's start pose."""
        self.estimator.reset(self.sensor.start(truth, self.rng, self.gravity_m_s2))

    def tick(self, truth: TrueState, odometry: OdometryMeasurement | None = None) -> None:
        """Measure ``truth`` and update the estimate."""
        self.estimator.step(truth.t_s, self.sensor.measure(truth, odometry))

    def pose(self) -> BodyPose:
        """The estimated pose (world z)."""
        return self.estimator.pose()

    def flight_state(self) -> FlightState:
        """The estimated flight state."""
        return self.estimator.flight_state()


_SENSORS.register(
    "ideal", IdealSensor, "the true state every tick, no noise, no latency", replace=True
)
_SENSORS.register(
    "mocap",
    MocapSensor,
    "motion-capture poses with latency plus the flight computer's IMU",
    replace=True,
)
_SENSORS.register(
    "onboard",
    OnboardSensor,
    "the IMU, leg odometry, a downward rangefinder and optical flow; no absolute position",
    replace=True,
)
