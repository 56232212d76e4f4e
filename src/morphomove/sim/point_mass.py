"""The kinematic plant's flight: a point mass played exactly along a polyline.

:func:`point_mass_legs` moves a point from the current pose along a flight path (collinear
points merged), stopping at every corner, each straight piece on a trapezoidal speed profile
(:func:`morphomove.control.profiles.trapezoid`) within :class:`FlightLimits`, sampled every
``dt_s``. It returns the legs with their samples and velocities; the plant senses them and
tests each leg against its obstacles (:mod:`morphomove.sim.kinematic`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.control.profiles import trapezoid
from morphomove.world.polyline import simplify_polyline


@dataclass(frozen=True)
class FlightLimits:
    """Limits of the point-mass flight model [m/s, m/s^2] and its sampling period [s]."""

    v_max_m_s: float = 1.0
    a_max_m_s2: float = 1.0
    dt_s: float = 0.05


@dataclass(frozen=True, eq=False)
class Leg:
    """One straight piece of a point-mass flight.

    Attributes
    ----------
    start_m, end_m : (3,) its ends [m]
    t0_s, t1_s : when it starts and ends [s]
    poses : its samples (the last at its end)
    velocities_m_s : (3,) the velocity from the previous sample to each sample [m/s]
    arc : (K + 1,) the fraction of the leg flown at its start and at each sample
    times_s : (K + 1,) the time of its start and of each sample [s]
    """

    start_m: NDArray[np.float64]
    end_m: NDArray[np.float64]
    t0_s: float
    t1_s: float
    poses: list[BodyPose]
    velocities_m_s: list[NDArray[np.float64]]
    arc: NDArray[np.float64]
    times_s: NDArray[np.float64]

    @property
    def length_m(self) -> float:
        """Its length [m]."""
        return float(np.linalg.norm(self.end_m - self.start_m))

    def time_at(self, fraction: float) -> float:
        """When the point passes ``fraction`` of the leg [s] (the profile is not linear in
        time: interpolated by arc length between the samples)."""
        return float(np.interp(fraction, self.arc, self.times_s))


def point_mass_legs(
    pose: BodyPose, path_m: NDArray[np.float64], land: bool, limits: FlightLimits
) -> list[Leg]:
    """The legs of a flight from ``pose`` along ``path_m`` (N, 3) [m], holding the yaw; with
    ``land``, a last leg down to z = 0 below the last point."""
    pts = np.vstack([pose.xyz, path_m])
    if land and pts[-1, 2] > 0.0:
        pts = np.vstack([pts, [pts[-1, 0], pts[-1, 1], 0.0]])
    pts = simplify_polyline(pts)
    legs: list[Leg] = []
    before, t, yaw = pose, pose.t_s, pose.yaw_rad
    for p, q in itertools.pairwise(pts):
        seg = q - p
        length = float(np.linalg.norm(seg))
        profile = trapezoid(length, limits.v_max_m_s, limits.a_max_m_s2)
        s = profile.samples(limits.dt_s)
        poses, velocities = [], []
        for k, sk in enumerate(s):
            pos = p + seg * (sk / length)
            tk = t + min((k + 1) * limits.dt_s, profile.duration_s)
            now = BodyPose(tk, float(pos[0]), float(pos[1]), float(pos[2]), yaw)
            dt = tk - before.t_s
            velocities.append((now.xyz - before.xyz) / dt if dt > 1e-12 else np.zeros(3))
            poses.append(now)
            before = now
        t_end = before.t_s  # the last sample so far (the start while there is none)
        arc = np.concatenate([[0.0], s]) / length if length > 0.0 else np.zeros(1)
        times = np.concatenate([[t], [b.t_s for b in poses]])
        legs.append(Leg(p, q, t, t_end, poses, velocities, arc, times))
        t = t_end
    return legs
