"""The flight reference: a time-parametrised reference along a 3D polyline.

:func:`polyline_reference` flies each straight leg (vertical climb, over the obstacle, vertical
descent) with a rest-to-rest trapezoidal speed profile (:mod:`morphomove.control.profiles`)
that stops at its corner, so the reference never cuts a corner towards an obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.profiles import trapezoid
from morphomove.world.polyline import simplify_polyline


@dataclass(frozen=True)
class ReferenceLimits:
    """Speed and acceleration of the flight reference.

    Attributes
    ----------
    speed_xy_m_s, speed_z_m_s : cruise speed of horizontal / vertical legs [m/s]
    accel_m_s2 : acceleration and deceleration along each leg [m/s^2]
    """

    speed_xy_m_s: float = 0.8
    speed_z_m_s: float = 0.5
    accel_m_s2: float = 0.6


@dataclass(frozen=True)
class RefPoint:
    """Reference at one time: position [m], velocity [m/s], acceleration [m/s^2], all (3,)."""

    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    accel_m_s2: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PolylineReference:
    """A stop-at-every-corner trapezoidal reference along a polyline (:func:`polyline_reference`).

    Attributes
    ----------
    points_m : (K, 3) corner points [m]
    leg_start_s : (K,) time at which the reference leaves corner k (last: total duration) [s]
    leg_speed_m_s, leg_accel_m_s2 : (K-1,) cruise speed and acceleration of each leg
    """

    points_m: NDArray[np.float64]
    leg_start_s: NDArray[np.float64]
    leg_speed_m_s: NDArray[np.float64]
    leg_accel_m_s2: NDArray[np.float64]

    @property
    def duration_s(self) -> float:
        """Total time to the last point [s]."""
        return float(self.leg_start_s[-1])

    def at(self, t_s: float) -> RefPoint:
        """Reference at time ``t_s`` (held at the last point afterwards)."""
        zero = np.zeros(3)
        if len(self.points_m) < 2 or t_s >= self.duration_s:
            return RefPoint(self.points_m[-1].copy(), zero, zero.copy())
        t_s = max(t_s, 0.0)
        k = int(np.searchsorted(self.leg_start_s, t_s, side="right") - 1)
        k = min(max(k, 0), len(self.points_m) - 2)
        p0, p1 = self.points_m[k], self.points_m[k + 1]
        length = float(np.linalg.norm(p1 - p0))
        u = (p1 - p0) / length
        profile = trapezoid(length, self.leg_speed_m_s[k], self.leg_accel_m_s2[k])
        s, v, a = profile.at(t_s - self.leg_start_s[k])
        return RefPoint(p0 + s * u, v * u, a * u)


def polyline_reference(
    path_m: ArrayLike, limits: ReferenceLimits = ReferenceLimits()
) -> PolylineReference:
    """Reference along ``path_m`` (K, 3) [m]: straight legs, rest to rest at each corner.

    A leg's cruise speed blends the horizontal and vertical limits by its direction
    (``1 / v = |cos| / v_xy + |sin| / v_z`` of its elevation angle), so vertical climbs and
    descents go at ``speed_z_m_s``.
    """
    pts = simplify_polyline(np.asarray(path_m, dtype=float).reshape(-1, 3), tol=1e-6)
    if len(pts) < 2:
        return PolylineReference(pts, np.zeros(1), np.zeros(0), np.zeros(0))
    seg = np.diff(pts, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    horiz = np.linalg.norm(seg[:, :2], axis=1) / lengths
    vert = np.abs(seg[:, 2]) / lengths
    speeds = 1.0 / (horiz / limits.speed_xy_m_s + vert / limits.speed_z_m_s)
    accels = np.full(len(lengths), limits.accel_m_s2)
    durations = [
        trapezoid(L, v, a).duration_s for L, v, a in zip(lengths, speeds, accels, strict=True)
    ]
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    return PolylineReference(pts, starts, speeds, accels)
