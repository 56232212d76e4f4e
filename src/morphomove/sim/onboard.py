"""The ``onboard`` sensor: what the robot measures of itself without external positioning.

The flight computer's IMU (:class:`~morphomove.sim.imu.ImuModel`) every tick, the plant's leg
odometry from the joint encoders while the legs stand, and a downward rangefinder and
optical-flow sensor (:mod:`morphomove.sim.downward`) reading what is below through the plant's
:data:`~morphomove.sim.downward.GroundProbe`. Its estimator is ``kalman-flow``
(:mod:`morphomove.control.downward_fusion`). Registered as ``onboard`` by
:mod:`morphomove.sim.sensors`.
"""

from __future__ import annotations

import numpy as np

from morphomove.control.measurements import Measurement, OdometryMeasurement, PoseMeasurement
from morphomove.sim.downward import GroundProbe, OpticalFlowModel, RangefinderModel
from morphomove.sim.imu import ImuModel
from morphomove.sim.sensor_specs import EncoderSpec, ImuSpec, OpticalFlowSpec, RangefinderSpec
from morphomove.sim.truth import TrueState


class OnboardSensor:
    """The flight computer's IMU every tick, the plant's leg odometry, and a downward
    rangefinder and optical-flow sensor (:mod:`morphomove.sim.downward`): no absolute
    horizontal position. What the legs cannot see (a stance foot slipping or rolling, the play
    of the servos' gears, a pair pushing off its diagonal) and the integrated velocity errors
    make the estimate drift.

    The rangefinder and flow sensor read what is below through the plant's
    :data:`~morphomove.sim.downward.GroundProbe` (:meth:`attach_probe`); a plant that attaches
    none (the kinematic plant, which does not fly) gets neither.
    """

    name = "onboard"
    estimator = "kalman-flow"

    def __init__(
        self,
        imu: ImuSpec | None = None,
        encoder: EncoderSpec | None = None,
        ranger: RangefinderSpec | None = None,
        flow: OpticalFlowSpec | None = None,
    ) -> None:
        self.encoder: EncoderSpec | None = encoder if encoder is not None else EncoderSpec()
        self._imu = ImuModel(imu if imu is not None else ImuSpec())
        self.ranger = RangefinderModel(ranger)
        self.flow = OpticalFlowModel(flow, self.ranger.spec)
        self.probe: GroundProbe | None = None
        self._prev: TrueState | None = None

    def attach_probe(self, probe: GroundProbe | None) -> None:
        """Give the downward sensors the plant's view of what is below (``None``: none)."""
        self.probe = probe

    def start(
        self, truth: TrueState, rng: np.random.Generator, gravity_m_s2: float
    ) -> PoseMeasurement:
        """Draw the IMU's biases; the true start pose (the robot starts where it was put). The
        downward sensors draw from children of ``rng``, so the IMU's draws stay as without
        them."""
        self._imu.start(rng, gravity_m_s2)
        ranger_rng, flow_rng = rng.spawn(2)
        self.ranger.start(truth.t_s, ranger_rng)
        self.flow.start(truth.t_s, flow_rng)
        self._prev = truth
        return PoseMeasurement(truth.t_s, truth.position_m, truth.rotation, np.zeros((6, 6)))

    def measure(
        self, truth: TrueState, odometry: OdometryMeasurement | None = None
    ) -> list[Measurement]:
        """The IMU's reading over the tick, the leg odometry when the legs stand, and the
        range and flow readings due."""
        prev, self._prev = self._prev, truth
        out: list[Measurement] = []
        if prev is not None:
            reading = self._imu.read(prev, truth)
            if reading is not None:
                out.append(reading)
        if odometry is not None:
            out.append(odometry)
        if self.probe is not None:
            below = self.probe(truth)
            for downward in (self.ranger.read(truth, below), self.flow.read(truth, below)):
                if downward is not None:
                    out.append(downward)
        return out
