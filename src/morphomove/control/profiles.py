"""Rest-to-rest speed profiles: one trapezoid (or triangle) for every straight leg that is flown.

A leg of length ``L`` is covered from rest to rest with at most ``v_max`` and ``a_max``: it
accelerates for ``t_acc = v_max / a_max`` (covering ``d_acc = a_max t_acc^2 / 2``), cruises for
``(L - 2 d_acc) / v_max`` and decelerates for ``t_acc``; a leg too short to reach ``v_max``
(``2 d_acc >= L``) is a triangle with ``t_acc = sqrt(L / a_max)`` and no cruise. The flight
reference (:func:`morphomove.control.flight.reference.polyline_reference`) and the kinematic
plant's point-mass flight both use it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class TrapezoidProfile:
    """A rest-to-rest speed profile along one straight leg (:func:`trapezoid`).

    Attributes
    ----------
    length_m : leg length [m]
    peak_speed_m_s : cruise speed, or the triangle's peak [m/s]
    accel_m_s2 : acceleration and deceleration [m/s^2]
    accel_time_s : duration of the acceleration (and of the deceleration) [s]
    cruise_time_s : duration at the peak speed (0 for a triangle) [s]
    """

    length_m: float
    peak_speed_m_s: float
    accel_m_s2: float
    accel_time_s: float
    cruise_time_s: float

    @property
    def duration_s(self) -> float:
        """Time from rest to rest [s]."""
        return 2 * self.accel_time_s + self.cruise_time_s

    def at(self, t_s: float) -> tuple[float, float, float]:
        """Distance [m], speed [m/s] and acceleration [m/s^2] at time ``t_s`` (held after)."""
        a, t_acc = self.accel_m_s2, self.accel_time_s
        total = self.duration_s
        if t_s < t_acc:
            return 0.5 * a * t_s * t_s, a * t_s, a
        if t_s < t_acc + self.cruise_time_s:
            return (
                0.5 * a * t_acc**2 + self.peak_speed_m_s * (t_s - t_acc),
                self.peak_speed_m_s,
                0.0,
            )
        if t_s < total:
            r = total - t_s
            return self.length_m - 0.5 * a * r * r, a * r, -a
        return self.length_m, 0.0, 0.0

    def samples(self, dt_s: float) -> NDArray[np.float64]:
        """``(n,)`` distances [m] at ``dt_s, 2 dt_s, ...``; the last is exactly ``length_m``.

        The last sample comes at the profile's end, which may be less than a period after the
        one before; a leg of zero length has no samples.
        """
        if self.length_m <= 0.0:
            return np.zeros(0)
        total = self.duration_s
        n = max(1, math.ceil(total / dt_s - 1e-9))
        return self.distance_at(np.minimum(np.arange(1, n + 1) * dt_s, total), exact_end=True)

    def distance_at(self, t_s: ArrayLike, exact_end: bool = False) -> NDArray[np.float64]:
        """Distances [m] at the times ``t_s`` (within ``[0, duration_s]``), vectorised.

        ``exact_end`` sets the last entry to ``length_m`` (no round-off at the leg's end).
        """
        t = np.asarray(t_s, dtype=float)
        a, t_acc = self.accel_m_s2, self.accel_time_s
        s = np.where(
            t < t_acc,
            0.5 * a * t**2,
            np.where(
                t < t_acc + self.cruise_time_s,
                0.5 * a * t_acc**2 + self.peak_speed_m_s * (t - t_acc),
                self.length_m - 0.5 * a * np.maximum(self.duration_s - t, 0.0) ** 2,
            ),
        )
        if exact_end and s.size:
            s[-1] = self.length_m
        return np.asarray(s, dtype=float)


def trapezoid(length_m: float, v_max_m_s: float, a_max_m_s2: float) -> TrapezoidProfile:
    """The fastest rest-to-rest profile over ``length_m`` within ``v_max_m_s`` and ``a_max_m_s2``.

    A trapezoid, or a triangle when the leg is too short to reach ``v_max_m_s``.
    """
    t_acc = v_max_m_s / a_max_m_s2
    d_acc = 0.5 * a_max_m_s2 * t_acc**2
    if 2 * d_acc >= length_m:  # triangular
        t_acc = math.sqrt(max(length_m, 0.0) / a_max_m_s2)
        return TrapezoidProfile(length_m, a_max_m_s2 * t_acc, a_max_m_s2, t_acc, 0.0)
    return TrapezoidProfile(
        length_m, v_max_m_s, a_max_m_s2, t_acc, (length_m - 2 * d_acc) / v_max_m_s
    )
