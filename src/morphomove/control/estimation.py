"""The state estimator role: measurements in, the pose and flight state the controllers use out.

A plant runs its sensors (:mod:`morphomove.sim.sensors`) at its control or sample rate and hands
every tick's :mod:`~morphomove.control.measurements` to an :class:`Estimator`; the walk
controller, the mission's decisions and the flight controller see only the estimator's
:meth:`~Estimator.pose` and :meth:`~Estimator.flight_state`, never the simulator's state.

Three estimators, by name (:func:`make_estimator`):

* ``passthrough``: the latest :class:`~morphomove.control.measurements.PoseMeasurement` as it
  is (with its velocity and rate when the sensor sends them). For the ``ideal`` sensor, whose
  measurement is the truth: the controllers then get exactly the simulator's state.
* ``kalman``: :class:`~morphomove.control.kalman.KalmanEstimator`, a linear Kalman filter on
  position and velocity plus a multiplicative (error-state) filter on the attitude (its
  equations in :mod:`morphomove.control.kalman`), with a noise model of its own: round
  figures of the sensors' class (:class:`~morphomove.control.kalman.KalmanConfig`), not the
  noise the simulated sensors draw.
* ``kalman-flow``: :class:`~morphomove.control.downward_fusion.FlowKalmanEstimator`, the same
  filter plus a downward rangefinder's height and an optical-flow sensor's velocity (the
  ``onboard`` sensor's), with its own guess of their noise.

The rotation helpers once defined here (``skew``, ``so3_exp``, ``so3_log``, ``rot_z``) live in
:mod:`morphomove.rotations`, the Kalman filter's ``KalmanConfig``, ``KalmanEstimator`` and
``inv3`` in :mod:`morphomove.control.kalman` (not imported here: the filter's numba kernels stay
out of this protocol module).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from morphomove import roles
from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose
from morphomove.control.measurements import (
    STANDARD_GRAVITY_M_S2,
    Measurement,
    PoseMeasurement,
    pose_of,
)
from morphomove.registry import Registry
from morphomove.rotations import rot_z, skew, so3_exp, so3_log

__all__ = [
    "STANDARD_GRAVITY_M_S2",
    "Estimator",
    "EstimatorFactory",
    "PassthroughEstimator",
    "estimator_names",
    "make_estimator",
    "passthrough_estimator",
    "pose_of",
    "register_estimator",
    "rot_z",
    "skew",
    "so3_exp",
    "so3_log",
]


@runtime_checkable
class Estimator(Protocol):
    """Measurements in, the robot's belief about its state out."""

    def reset(self, start: PoseMeasurement) -> None:
        """Start from a known pose (the robot placed, standing still, where a run starts)."""
        ...

    def step(self, t_s: float, measurements: Sequence[Measurement]) -> None:
        """Advance the belief to ``t_s`` [s] with the measurements delivered by then."""
        ...

    def pose(self) -> BodyPose:
        """The estimated body pose (world position, attitude) at the last step."""
        ...

    def flight_state(self) -> FlightState:
        """The estimated state a flight controller needs."""
        ...


class PassthroughEstimator:
    """The latest pose measurement as it is (the ``ideal`` sensor's truth)."""

    def __init__(self) -> None:
        self._last: PoseMeasurement | None = None

    def reset(self, start: PoseMeasurement) -> None:
        """Hold ``start`` until a measurement replaces it."""
        self._last = start

    def step(self, t_s: float, measurements: Sequence[Measurement]) -> None:
        """Keep the newest pose measurement (by capture time)."""
        for m in measurements:
            if isinstance(m, PoseMeasurement) and (self._last is None or m.t_s >= self._last.t_s):
                self._last = m

    def _measured(self) -> PoseMeasurement:
        if self._last is None:
            raise RuntimeError("the estimator has not been reset")
        return self._last

    def pose(self) -> BodyPose:
        """The last measured pose."""
        m = self._measured()
        pose = pose_of(m.t_s, m.position_m, m.rotation)
        if m.attitude_rad is None:
            return pose
        yaw, roll, pitch = m.attitude_rad
        return BodyPose(pose.t_s, pose.x_m, pose.y_m, pose.z_m, yaw, roll, pitch)

    def flight_state(self) -> FlightState:
        """The last measured state (velocity and rate zero when not measured)."""
        m = self._measured()
        return FlightState(
            position_m=np.array(m.position_m, dtype=float),
            velocity_m_s=np.zeros(3) if m.velocity_m_s is None else np.array(m.velocity_m_s),
            rotation=np.array(m.rotation, dtype=float),
            omega_rad_s=np.zeros(3) if m.omega_rad_s is None else np.array(m.omega_rad_s),
        )


EstimatorFactory = Callable[[float], Estimator]
"""``factory(gravity_m_s2) -> Estimator``: one per plant."""

_ESTIMATORS: Registry[EstimatorFactory] = roles.ESTIMATORS


def register_estimator(
    name: str, factory: EstimatorFactory | str, *, replace: bool = False
) -> None:
    """Make estimator ``name`` available: ``factory(gravity_m_s2)``, or its
    ``"module:attribute"`` (imported on first use); a later registration replaces one."""
    _ESTIMATORS.register(name, factory, replace=replace)


def estimator_names() -> list[str]:
    """Registered estimators, sorted."""
    return _ESTIMATORS.names()


def make_estimator(name: str, gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> Estimator:
    """Build estimator ``name`` for a robot under ``gravity_m_s2`` [m/s^2].

    Raises
    ------
    ScenarioError
        On key ``estimator`` for an unknown name.
    """
    return _ESTIMATORS.get(name)(gravity_m_s2)


def passthrough_estimator(gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> PassthroughEstimator:
    """A :class:`PassthroughEstimator` (the ``passthrough`` estimator's factory; gravity does not
    enter)."""
    return PassthroughEstimator()


_ESTIMATORS.register(
    "passthrough",
    passthrough_estimator,
    "the latest pose measurement as it is (for the ideal sensor's truth)",
    replace=True,
)
_ESTIMATORS.register(
    "kalman",
    "morphomove.control.kalman:kalman_estimator",  # lazy: the filter's kernels load numba
    "Kalman filter on position and velocity, error-state filter on the attitude",
    replace=True,
)
_ESTIMATORS.register(
    "kalman-flow",
    "morphomove.control.downward_fusion:flow_kalman_estimator",
    "the Kalman filter plus downward rangefinder and optical-flow updates",
)
