"""Forward and inverse kinematics of a MorphoGear limb (paper Section V-A, eqs. (IK1)-(IK3)).

Each limb has three joints: the shoulder yaw ``theta0`` about the body z axis, then the hip
pitch ``theta1`` and the knee pitch ``theta2`` in the limb's vertical *leg plane*.

Sign convention (the one that makes the paper's eqs. (IK1)-(IK3) an exact inverse)
-----------------------------------------------------------------------------------
Leg plane: ``x`` horizontal, outward from the hip along the limb; ``z`` up; hip at the origin.

* ``theta1`` is the femur's angle **from the horizontal outward axis**, positive upwards
  (counter-clockwise from +x towards +z). A femur pointing down-and-out has ``theta1 < 0``;
  ``theta1 = -90 deg`` points it straight down.
* ``theta2`` is the tibia's angle **relative to the femur**, with the same positive sense;
  ``theta2 < 0`` folds the tibia downwards (the knee sits up-and-out, as on a spider).

Forward kinematics::

    x = l_F cos(theta1) + l_T cos(theta1 + theta2)
    z = l_F sin(theta1) + l_T sin(theta1 + theta2)

and its inverse with the knee-up branch is exactly the paper's::

    cos theta2 = (x^2 + z^2 - l_F^2 - l_T^2) / (2 l_F l_T)               (IK1)
    theta2     = -arccos(cos theta2)                                      (IK2)
    theta1     = atan2(z, x) - atan2(l_T sin theta2, l_F + l_T cos theta2) (IK3)

Why this convention: with it, everything the gait needs lies inside Table I's ranges
``theta1, theta2 in [-90, 0] deg`` without any offset. The authors' standing pose
``theta1 = -30 deg, theta2 = -60 deg`` is the femur 30 deg below the horizontal with the tibia
vertical (``theta1 + theta2 = -90 deg``), foot at ``(0.133, -0.283) m`` for Table I's lengths;
at the walking height ``z = -H = -0.31 m`` the same tibia-vertical posture is
``theta1 = -42.5 deg, theta2 = -47.5 deg`` at ``x = 0.114 m``. For feet on the ground
(``z = -H``) the paper's formula gives ``theta1`` between -120.5 and -42.5 deg; it is inside
``[-90, 0]`` for ``-0.1345 <= x <= 0.1830 m`` (the inner bound is the femur pointing straight
down, the outer one the stretched limb), which is where the gait keeps its feet. So no offset
or sign flip of ``theta1`` is needed to meet Table I: the ranges are the femur from horizontal
to straight down and the knee from straight to a right angle. Other readings of Table I
(``theta1`` from the vertical, ``theta2`` as an absolute tibia angle) are ruled out by the
equations themselves: (IK3) subtracts the femur's offset from ``atan2(z, x)``, an angle from
the horizontal, and (IK1) is the law of cosines for the angle *between* the links.

Shoulder / body frame
---------------------
Body frame: x forward, y left, z up, origin at the body centre in the hip plane. Limb ``i``'s
hip sits at ``hip_radius_m * (cos az_i, sin az_i, 0)``; its leg plane's outward axis points along
azimuth ``az_i + theta0`` (``theta0 = 0``: along the body diagonal).

Failures are never silent NaNs: :func:`leg_ik` returns a :class:`LegIK` with ``reachable``,
``within_limits`` and ``valid`` masks (angles at unreachable samples are those of the fully
stretched or fully folded limb pointing at the target, finite but meaningless), and
:func:`leg_ik_strict` / :meth:`LegIK.require_valid` raise :class:`KinematicsError` naming the
first bad sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.errors import KinematicsError
from morphomove.registry import unknown_name_message
from morphomove.robot import LIMB_NAMES, MorphoGearParams
from morphomove.vehicle import hip_positions_m

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

ANGLE_TOL_RAD = 1e-9
"""Slack on the joint limits, so targets exactly on a limit (e.g. the standing pose) pass."""

REACH_TOL = 1e-12
"""Slack on ``|cos theta2| <= 1`` (rounding at the fully stretched limb)."""


# --------------------------------------------------------------------------- leg plane
def leg_fk(theta1_rad: ArrayLike, theta2_rad: ArrayLike, params: MorphoGearParams) -> FloatArray:
    """Foot position in the leg plane from hip and knee angles (convention: module docstring).

    The forward kinematics that paper eqs. (IK1)-(IK3) invert (:func:`leg_ik`).

    Parameters
    ----------
    theta1_rad, theta2_rad : (...) float arrays [rad], broadcast together
    params : limb lengths ``femur_m`` and ``tibia_m``

    Returns
    -------
    (..., 2) float array [m]: ``(x, z)`` with x outward from the hip and z up.
    """
    t1 = np.asarray(theta1_rad, dtype=float)
    t12 = t1 + np.asarray(theta2_rad, dtype=float)
    x = params.femur_m * np.cos(t1) + params.tibia_m * np.cos(t12)
    z = params.femur_m * np.sin(t1) + params.tibia_m * np.sin(t12)
    return np.stack([x, z], axis=-1)


@dataclass(frozen=True)
class LegIK:
    """Result of :func:`leg_ik` for ``N`` leg-plane points (shape ``(...)`` in general).

    Attributes
    ----------
    theta1_rad, theta2_rad : (...) float arrays [rad], eqs. (IK3) and (IK2)
    cos_theta2 : (...) float array, eq. (IK1) before clipping (``|.| > 1``: out of reach)
    reachable : (...) bool array: the point is within the annulus the two links can reach
    within_limits : (...) bool array: reachable and both angles inside the joint ranges
    """

    theta1_rad: FloatArray
    theta2_rad: FloatArray
    cos_theta2: FloatArray
    reachable: BoolArray
    within_limits: BoolArray

    @property
    def valid(self) -> BoolArray:
        """(...) bool: reachable and within the joint limits. Callers must check this."""
        return self.within_limits

    @property
    def all_valid(self) -> bool:
        """True when every sample is valid."""
        return bool(np.all(self.within_limits))

    def angles_rad(self) -> FloatArray:
        """(..., 2) float array ``(theta1, theta2)`` [rad]."""
        return np.stack([self.theta1_rad, self.theta2_rad], axis=-1)

    def first_invalid(self) -> int | None:
        """Flat index of the first invalid sample, or ``None`` when all are valid."""
        bad = np.flatnonzero(~self.within_limits.reshape(-1))
        return int(bad[0]) if bad.size else None

    def require_valid(self, params: MorphoGearParams, what: str = "foot target") -> LegIK:
        """Return ``self``, or raise :class:`KinematicsError` naming the first bad sample."""
        i = self.first_invalid()
        if i is None:
            return self
        n_bad = int(np.count_nonzero(~self.within_limits))
        c = float(self.cos_theta2.reshape(-1)[i])
        t1 = float(self.theta1_rad.reshape(-1)[i])
        t2 = float(self.theta2_rad.reshape(-1)[i])
        if not bool(self.reachable.reshape(-1)[i]):
            reach = params.femur_m + params.tibia_m
            inner = abs(params.femur_m - params.tibia_m)
            why = (
                f"is out of reach (cos theta2 = {c:.4f}; the limb reaches distances "
                f"{inner:.3f}..{reach:.3f} m from the hip)"
            )
        else:
            lo1, hi1 = params.theta1_range_rad
            lo2, hi2 = params.theta2_range_rad
            why = (
                f"needs theta1 = {np.degrees(t1):.2f} deg, theta2 = {np.degrees(t2):.2f} deg, "
                f"outside the joint ranges theta1 {np.degrees(lo1):.0f}..{np.degrees(hi1):.0f} "
                f"deg, theta2 {np.degrees(lo2):.0f}..{np.degrees(hi2):.0f} deg"
            )
        raise KinematicsError(f"{what} sample {i} {why} ({n_bad} bad sample(s) in total)")


def leg_ik(points_m: ArrayLike, params: MorphoGearParams) -> LegIK:
    """Inverse kinematics in the leg plane: paper eqs. (IK1)-(IK3), vectorised.

    Parameters
    ----------
    points_m : (..., 2) float array [m], leg-plane ``(x, z)`` foot targets
    params : limb lengths and joint ranges

    Returns
    -------
    :class:`LegIK` with arrays of shape ``(...)``. Check ``valid`` (or call
    :meth:`LegIK.require_valid`): out-of-reach targets get clipped, finite but meaningless
    angles, never NaN.
    """
    p = np.asarray(points_m, dtype=float)
    if p.shape[-1:] != (2,):
        raise KinematicsError(f"leg-plane points must have shape (..., 2), got {p.shape}")
    x = p[..., 0]
    z = p[..., 1]
    lf, lt = params.femur_m, params.tibia_m
    c = (x * x + z * z - lf * lf - lt * lt) / (2.0 * lf * lt)  # (IK1)
    finite = np.isfinite(c)
    reachable = finite & (np.abs(c) <= 1.0 + REACH_TOL)
    cc = np.clip(np.where(finite, c, 1.0), -1.0, 1.0)
    t2 = -np.arccos(cc)  # (IK2)
    s2 = -np.sqrt(1.0 - cc * cc)  # sin(theta2) on the branch theta2 in [-pi, 0]
    t1 = np.arctan2(np.where(finite, z, 0.0), np.where(finite, x, 1.0)) - np.arctan2(
        lt * s2, lf + lt * cc
    )  # (IK3)
    # atan2 differences live in (-2 pi, 2 pi); bring theta1 into (-pi, pi]
    t1 = np.where(t1 <= -np.pi, t1 + 2.0 * np.pi, np.where(t1 > np.pi, t1 - 2.0 * np.pi, t1))
    lo1, hi1 = params.theta1_range_rad
    lo2, hi2 = params.theta2_range_rad
    within = (
        reachable
        & (t1 >= lo1 - ANGLE_TOL_RAD)
        & (t1 <= hi1 + ANGLE_TOL_RAD)
        & (t2 >= lo2 - ANGLE_TOL_RAD)
        & (t2 <= hi2 + ANGLE_TOL_RAD)
    )
    return LegIK(t1, t2, c, reachable, within)


def leg_ik_strict(
    points_m: ArrayLike, params: MorphoGearParams, what: str = "foot target"
) -> LegIK:
    """:func:`leg_ik` that raises :class:`KinematicsError` naming the first invalid sample."""
    return leg_ik(points_m, params).require_valid(params, what)


# --------------------------------------------------------------------------- body frame
def _limb_index(limb: int | str) -> int:
    if isinstance(limb, str):
        if limb not in LIMB_NAMES:
            raise KinematicsError(unknown_name_message("limb", limb, LIMB_NAMES))
        return LIMB_NAMES.index(limb)
    if not 0 <= int(limb) < 4:
        raise KinematicsError(f"limb index must be 0..3, got {limb}")
    return int(limb)


def limb_fk_body(
    limb: int | str,
    theta0_rad: ArrayLike,
    theta1_rad: ArrayLike,
    theta2_rad: ArrayLike,
    params: MorphoGearParams,
) -> FloatArray:
    """Foot position of one limb in the body frame.

    Parameters
    ----------
    limb : index into :data:`LIMB_NAMES` or the name
    theta0_rad, theta1_rad, theta2_rad : (...) float arrays [rad], broadcast together

    Returns
    -------
    (..., 3) float array [m] in the body frame.
    """
    i = _limb_index(limb)
    leg = leg_fk(theta1_rad, theta2_rad, params)
    heading = params.limb_azimuth_rad[i] + np.asarray(theta0_rad, dtype=float)
    hip = hip_positions_m(params)[i]
    heading = np.broadcast_to(heading, leg.shape[:-1])
    return np.stack(
        [
            hip[0] + leg[..., 0] * np.cos(heading),
            hip[1] + leg[..., 0] * np.sin(heading),
            hip[2] + leg[..., 1],
        ],
        axis=-1,
    )


def body_fk(angles_rad: ArrayLike, params: MorphoGearParams) -> FloatArray:
    """Feet of all four limbs in the body frame.

    Parameters
    ----------
    angles_rad : (..., 4, 3) float array [rad]: ``(theta0, theta1, theta2)`` per limb in
        :data:`LIMB_NAMES` order (the :class:`~morphomove.gait.schedule.JointSchedule` layout)

    Returns
    -------
    (..., 4, 3) float array [m].
    """
    q = np.asarray(angles_rad, dtype=float)
    if q.shape[-2:] != (4, 3):
        raise KinematicsError(f"joint angles must have shape (..., 4, 3), got {q.shape}")
    leg = leg_fk(q[..., 1], q[..., 2], params)
    heading = np.asarray(params.limb_azimuth_rad, dtype=float) + q[..., 0]
    hip = hip_positions_m(params)
    return np.stack(
        [
            hip[:, 0] + leg[..., 0] * np.cos(heading),
            hip[:, 1] + leg[..., 0] * np.sin(heading),
            hip[:, 2] + leg[..., 1],
        ],
        axis=-1,
    )


def leg_plane_to_body_m(
    leg_x_m: ArrayLike, leg_z_m: ArrayLike, params: MorphoGearParams
) -> FloatArray:
    """Feet in the body frame (..., 4, 3) [m] from their leg-plane coordinates ``x`` (outward)
    and ``z`` (..., 4) [m] with the shoulders at ``theta0 = 0``: the hip plus ``x`` along the
    limb's azimuth, ``z`` up."""
    x, z = np.asarray(leg_x_m, dtype=float), np.asarray(leg_z_m, dtype=float)
    hips = hip_positions_m(params)
    az = np.asarray(params.limb_azimuth_rad, dtype=float)
    return np.stack(
        [hips[:, 0] + x * np.cos(az), hips[:, 1] + x * np.sin(az), hips[:, 2] + z], axis=-1
    )


@dataclass(frozen=True)
class LimbIK:
    """Result of :func:`limb_ik_body`: body-frame IK of one limb for ``N`` points.

    Attributes
    ----------
    theta0_rad : (...) shoulder yaw [rad]
    leg : the leg-plane solution (:class:`LegIK`) for the same samples
    theta0_ok : (...) bool: ``theta0`` within its range
    """

    theta0_rad: FloatArray
    leg: LegIK
    theta0_ok: BoolArray

    @property
    def valid(self) -> BoolArray:
        """(...) bool: shoulder, hip and knee all feasible. Callers must check this."""
        return self.theta0_ok & self.leg.valid

    def angles_rad(self) -> FloatArray:
        """(..., 3) float array ``(theta0, theta1, theta2)`` [rad]."""
        return np.stack([self.theta0_rad, self.leg.theta1_rad, self.leg.theta2_rad], axis=-1)

    def require_valid(self, params: MorphoGearParams, what: str = "foot target") -> LimbIK:
        """Return ``self``, or raise :class:`KinematicsError` naming the first bad sample."""
        bad = np.flatnonzero(~self.theta0_ok.reshape(-1))
        if bad.size and (self.leg.first_invalid() is None or bad[0] < self.leg.first_invalid()):
            i = int(bad[0])
            lo, hi = params.theta0_range_rad
            t0 = float(self.theta0_rad.reshape(-1)[i])
            raise KinematicsError(
                f"{what} sample {i} needs theta0 = {np.degrees(t0):.2f} deg, outside "
                f"{np.degrees(lo):.0f}..{np.degrees(hi):.0f} deg"
            )
        self.leg.require_valid(params, what)
        return self


def limb_ik_body(limb: int | str, points_m: ArrayLike, params: MorphoGearParams) -> LimbIK:
    """Inverse kinematics of one limb for body-frame foot targets, vectorised.

    In the leg plane through the foot this is paper eqs. (IK1)-(IK3) (:func:`leg_ik`).

    ``theta0`` turns the leg plane through the foot; when the foot lies inward of the hip
    (behind the shoulder axis) the leg plane is the same line and ``x`` becomes negative, so
    ``theta0`` stays near zero instead of flipping by 180 deg.

    Parameters
    ----------
    limb : index into :data:`LIMB_NAMES` or the name
    points_m : (..., 3) float array [m] in the body frame
    """
    i = _limb_index(limb)
    p = np.asarray(points_m, dtype=float)
    if p.shape[-1:] != (3,):
        raise KinematicsError(f"body-frame points must have shape (..., 3), got {p.shape}")
    hip = hip_positions_m(params)[i]
    dx = p[..., 0] - hip[0]
    dy = p[..., 1] - hip[1]
    az = params.limb_azimuth_rad[i]
    rho = np.hypot(dx, dy)
    t0 = np.angle(np.exp(1j * (np.arctan2(dy, dx) - az)))
    inward = np.abs(t0) > np.pi / 2
    t0 = np.where(inward, np.angle(np.exp(1j * (t0 - np.pi))), t0)
    x = np.where(inward, -rho, rho)
    leg = leg_ik(np.stack([x, p[..., 2] - hip[2]], axis=-1), params)
    lo, hi = params.theta0_range_rad
    ok = (t0 >= lo - ANGLE_TOL_RAD) & (t0 <= hi + ANGLE_TOL_RAD)
    return LimbIK(np.asarray(t0, dtype=float), leg, ok)
