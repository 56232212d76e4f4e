"""Motion capture of the twin as the lab's mocap connector publishes it (pure, no ROS import).

The published pose is the twin's **measured** one: each absolute pose its sensor delivers
(:class:`~morphomove.control.measurements.PoseMeasurement`: the scenario's sensing noise,
latency and calibration error, at the sensor's rate, 120 Hz for ``mocap``), taken from the
plant's own sensor path by :class:`MeasurementTap` (never the simulator's truth). A sensor that
measures no absolute pose (``onboard``) gives none: the node then publishes the robot's own
estimate at :data:`FALLBACK_RATE_HZ` and says so.

A motion-capture system reports the pose of a *rigid body* defined on the marker set, whose
axes are the lab's convention, not the robot's: :class:`MarkerFrame` is that convention, set
by the consumer (e.g. so that the authors' MPC node, which reads the quaternion's components in
another order and turns its target by yaw + 135 deg, works unchanged: facts file, "How the gait
executor plays a cycle"). It is a known convention, distinct from the scenario's
``simulator.mocap_bias_*`` (an unknown calibration error of the system, already in the
measurement).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.measurements import PoseMeasurement
from morphomove.ros2.marker_frame import AXIS_ORDERS, MarkerFrame

__all__ = [
    "AXIS_ORDERS",
    "FALLBACK_RATE_HZ",
    "MarkerFrame",
    "MeasurementTap",
    "MocapPose",
    "PoseSink",
    "estimated_pose",
    "measured_poses",
]

FALLBACK_RATE_HZ = 120.0
"""Rate of the estimate published in the place of a measurement [Hz] (a sensor with no
absolute pose; the ``mocap`` sensor's default rate)."""


@dataclass(frozen=True)
class MocapPose:
    """One published pose: capture time [s], body centre (3,) [m] in the world (ENU, ``map``),
    orientation fields ``(x, y, z, w)`` as the :class:`MarkerFrame` writes them, and whether it
    is a measurement (``False``: the estimate, for a sensor without one)."""

    t_s: float
    position_m: NDArray[np.float64]
    orientation: tuple[float, float, float, float]
    measured: bool = True


class MeasurementTap:
    """Wraps a :class:`~morphomove.sim.sensors.Sensing`'s estimator (its public
    ``estimator`` attribute) to keep each :class:`PoseMeasurement` the sensor hands it, in
    order, until :meth:`take`; the estimator itself sees every measurement unchanged.

    Parameters
    ----------
    sensing : the plant's sensing (``TwinPlant.sensing``)
    """

    def __init__(self, sensing: Any) -> None:
        self._sensing = sensing
        self._inner = sensing.estimator
        self._pending: list[PoseMeasurement] = []
        self.delivered = 0
        """Pose measurements seen since the tap was installed."""
        sensing.estimator = self

    def step(self, t_s: float, measurements: list[Any]) -> Any:
        """Keep the pose measurements, then the wrapped estimator's step."""
        for m in measurements:
            if isinstance(m, PoseMeasurement):
                self._pending.append(m)
                self.delivered += 1
        return self._inner.step(t_s, measurements)

    def take(self) -> list[PoseMeasurement]:
        """The pose measurements since the last call, oldest first."""
        out, self._pending = self._pending, []
        return out

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def measured_poses(measurements: list[PoseMeasurement], frame: MarkerFrame) -> list[MocapPose]:
    """The :class:`MocapPose` of each measurement in ``frame``."""
    return [
        MocapPose(m.t_s, np.asarray(m.position_m, dtype=float), frame.fields(m.rotation))
        for m in measurements
    ]


def estimated_pose(
    t_s: float, position_m: NDArray[np.float64], rotation: NDArray[np.float64], frame: MarkerFrame
) -> MocapPose:
    """The robot's estimate as a :class:`MocapPose` (not measured)."""
    return MocapPose(t_s, np.asarray(position_m, dtype=float), frame.fields(rotation), False)


PoseSink = Callable[[MocapPose], None]
"""Where the node sends each pose (its publishers)."""
