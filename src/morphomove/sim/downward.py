"""The downward rangefinder and optical-flow sensor as measurement models of the true state.

An indoor multirotor without external positioning measures its height with a downward
rangefinder and its horizontal velocity with a downward optical-flow sensor scaled by that
range (ArduPilot's EKF3 and the Crazyflie's Flow deck fuse the pair). Both look along the
body's -z axis from :attr:`~morphomove.sim.sensor_specs.RangefinderSpec.mount_depth_m` below
the body centre. What is below comes from the plant's :data:`GroundProbe`: the twin casts a
ray through its MuJoCo scene (:mod:`morphomove.sim.twin.ground_ray`), so over an obstacle the
sensors see its top, not the floor.

* :class:`RangefinderModel`: the distance from the sensor to the surface, on its rate's grid,
  with white noise; nothing outside the valid span.
* :class:`OpticalFlowModel`: the image rate of the surface point on the optical axis
  (:class:`~morphomove.control.measurements.FlowMeasurement`: the body's velocity over the
  range plus its rotation) from the true velocity and rate, with white noise; nothing closer
  than the focus limit, farther than the rangefinder's span, or faster than the chip tracks.

Not modelled: the ranger's cone (a single ray, where the VL53L1X averages a 27 deg cone), a
surface's reflectance, the flow's texture-dependent quality (the twin's floor and obstacles
are taken to be textured), the readings' latency (each is the state at its tick).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from morphomove.control.measurements import FlowMeasurement, RangeMeasurement
from morphomove.sim.sensor_specs import OpticalFlowSpec, RangefinderSpec
from morphomove.sim.truth import TrueState

GroundProbe = Callable[[TrueState], float]
"""``probe(truth) -> distance`` [m]: from the body centre along the body's -z axis to the first
surface of the world below (the robot's own parts excluded; ``inf``: nothing). A simulator
computes it from its scene; it is read only inside the sensor models."""


def flat_floor_probe(truth: TrueState) -> float:
    """The distance down the body's -z axis to a flat floor at z = 0 [m] (``inf`` when the
    axis does not point down): ``z / cos(tilt)``."""
    cos_tilt = float(truth.rotation[2, 2])  # the body's z axis against the vertical
    z = float(truth.position_m[2])
    if cos_tilt <= 1e-6 or z <= 0.0:
        return math.inf
    return z / cos_tilt


def _due(t_s: float, rate_hz: float, last: int) -> int | None:
    """The index of the reading due at ``t_s`` on the ``k / rate`` grid, or ``None``."""
    k = math.floor(t_s * rate_hz + 1e-9)
    return k if k > last else None


class RangefinderModel:
    """The downward rangefinder's readings (module docstring)."""

    def __init__(self, spec: RangefinderSpec | None = None) -> None:
        self.spec = spec if spec is not None else RangefinderSpec()
        self._rng = np.random.default_rng(0)
        self._last = -1

    def start(self, t_s: float, rng: np.random.Generator) -> None:
        """Begin a run at ``t_s`` [s], drawing from ``rng``."""
        self._rng = rng
        self._last = math.floor(t_s * self.spec.rate_hz + 1e-9) - 1

    def distance_m(self, below_centre_m: float) -> float:
        """The true distance from the sensor [m] for ``below_centre_m`` from the centre."""
        return below_centre_m - self.spec.mount_depth_m

    def read(self, truth: TrueState, below_centre_m: float) -> RangeMeasurement | None:
        """The reading due at ``truth.t_s`` for a surface ``below_centre_m`` [m] down the body's
        -z axis from its centre (``None``: none due, or out of the valid span)."""
        k = _due(truth.t_s, self.spec.rate_hz, self._last)
        if k is None:
            return None
        self._last = k
        spec = self.spec
        d = self.distance_m(below_centre_m)
        if not (spec.min_range_m <= d <= spec.max_range_m):
            return None
        return RangeMeasurement(truth.t_s, d + spec.sigma_m * float(self._rng.normal()))


class OpticalFlowModel:
    """The downward optical-flow sensor's readings (module docstring)."""

    def __init__(
        self, spec: OpticalFlowSpec | None = None, ranger: RangefinderSpec | None = None
    ) -> None:
        self.spec = spec if spec is not None else OpticalFlowSpec()
        self.ranger = ranger if ranger is not None else RangefinderSpec()
        self._rng = np.random.default_rng(0)
        self._last = -1

    def start(self, t_s: float, rng: np.random.Generator) -> None:
        """Begin a run at ``t_s`` [s], drawing from ``rng``."""
        self._rng = rng
        self._last = math.floor(t_s * self.spec.rate_hz + 1e-9) - 1

    def read(self, truth: TrueState, below_centre_m: float) -> FlowMeasurement | None:
        """The reading due at ``truth.t_s`` for a surface ``below_centre_m`` [m] down the body's
        -z axis (``None``: none due, too close to focus, beyond the ranger's span, or an image
        faster than the chip tracks)."""
        k = _due(truth.t_s, self.spec.rate_hz, self._last)
        if k is None:
            return None
        self._last = k
        spec, m = self.spec, self.ranger.mount_depth_m
        d = below_centre_m - m
        if not (spec.min_range_m <= d <= self.ranger.max_range_m):
            return None
        w = np.asarray(truth.omega_rad_s, dtype=float)
        v_b = np.asarray(truth.rotation, dtype=float).T @ np.asarray(truth.velocity_m_s)
        v_s = v_b[:2] + np.array([-m * w[1], m * w[0]])  # + w x (0, 0, -m)
        flow = -v_s / d + np.array([w[1], -w[0]])
        if float(np.max(np.abs(flow))) > spec.max_rate_rad_s:
            return None
        return FlowMeasurement(truth.t_s, flow + spec.sigma_rad_s * self._rng.normal(0.0, 1.0, 2))
