"""The autopilot's guidance: a kinematic reference that moves toward a GUIDED target.

ArduPilot's GUIDED mode does not jump to a setpoint: its position controller moves a
reference point toward the target at a speed and acceleration limit (``WPNAV_SPEED``,
``WPNAV_ACCEL``), stopping on it, or at a commanded velocity, and the attitude and thrust
loops track that reference. :class:`Guidance` is that reference: every control tick it
moves by one step of a speed- and acceleration-limited profile (toward a point, with the
stopping speed ``sqrt(2 a d)`` at distance ``d`` so that it arrives at rest; or toward a
velocity), and a heading that slews at a yaw-rate limit. The flight controller
(:mod:`morphomove.control.flight.cascaded`) tracks the :class:`RefPoint` it gives.

Pure NumPy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from morphomove.control.flight import RefPoint

__all__ = ["Guidance", "wrap_angle"]

_ARRIVED_M = 1e-4
"""Closer than this [m] the reference sits on its target."""


def wrap_angle(angle_rad: float) -> float:
    """``angle_rad`` wrapped to (-pi, pi]."""
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


@dataclass
class Guidance:
    """The moving reference: position [m], velocity [m/s] (both (3,), world), heading
    [rad]; :meth:`toward` and :meth:`at_velocity` advance it by one tick."""

    position_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    velocity_m_s: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    yaw_rad: float = 0.0

    @classmethod
    def at_rest(cls, position_m: NDArray[np.float64], yaw_rad: float) -> Guidance:
        """A reference at rest at ``position_m`` with heading ``yaw_rad``."""
        return cls(np.array(position_m, dtype=float), np.zeros(3), float(yaw_rad))

    def _advance(self, wanted_m_s: NDArray[np.float64], accel_m_s2: float, dt_s: float) -> RefPoint:
        """Change the velocity toward ``wanted_m_s`` by at most ``accel_m_s2 dt``, move."""
        dv = wanted_m_s - self.velocity_m_s
        n = float(np.linalg.norm(dv))
        step = accel_m_s2 * dt_s
        if n > step:
            dv = dv * (step / n)
        accel = dv / dt_s
        self.velocity_m_s = self.velocity_m_s + dv
        self.position_m = self.position_m + self.velocity_m_s * dt_s
        return RefPoint(self.position_m.copy(), self.velocity_m_s.copy(), accel)

    def toward(
        self, target_m: NDArray[np.float64], speed_m_s: float, accel_m_s2: float, dt_s: float
    ) -> RefPoint:
        """One tick toward ``target_m`` (3,) at up to ``speed_m_s``, arriving at rest."""
        offset = np.asarray(target_m, dtype=float) - self.position_m
        d = float(np.linalg.norm(offset))
        if d < _ARRIVED_M and float(np.linalg.norm(self.velocity_m_s)) < accel_m_s2 * dt_s:
            self.position_m = np.array(target_m, dtype=float)
            self.velocity_m_s = np.zeros(3)
            return RefPoint(self.position_m.copy(), np.zeros(3), np.zeros(3))
        speed = min(speed_m_s, math.sqrt(2.0 * accel_m_s2 * d), d / dt_s)
        wanted = offset / d * speed if d > 0 else np.zeros(3)
        return self._advance(wanted, accel_m_s2, dt_s)

    def at_velocity(
        self, velocity_m_s: NDArray[np.float64], accel_m_s2: float, dt_s: float
    ) -> RefPoint:
        """One tick toward moving at ``velocity_m_s`` (3,)."""
        return self._advance(np.asarray(velocity_m_s, dtype=float), accel_m_s2, dt_s)

    def turn_to(self, yaw_rad: float, rate_rad_s: float, dt_s: float) -> float:
        """Slew the heading toward ``yaw_rad`` at up to ``rate_rad_s``; the new heading."""
        err = wrap_angle(yaw_rad - self.yaw_rad)
        step = rate_rad_s * dt_s
        self.yaw_rad = wrap_angle(self.yaw_rad + max(-step, min(step, err)))
        return self.yaw_rad

    def turn_at(self, rate_rad_s: float, dt_s: float) -> float:
        """Turn the heading at ``rate_rad_s``; the new heading."""
        self.yaw_rad = wrap_angle(self.yaw_rad + rate_rad_s * dt_s)
        return self.yaw_rad
