"""The robot's mass and inertia model: a base and four three-link limbs (NumPy only).

The limbs move the flying robot's centre of mass and inertia, so a model-based flight
controller, the flight dynamics (:mod:`morphomove.control.flight.dynamics`) and the twin
(:func:`morphomove.sim.twin.state.flight_mass_model`, which fills a :class:`MassModel` with
MuJoCo's compiled numbers) share one description of the vehicle.

Frames: body x forward, y left, z up, origin at the hip plane (the twin's ``base`` body).
The chain of limb i (the forward kinematics of :mod:`morphomove.gait.kinematics`): the hip at
:func:`hip_positions_m` ``= r_hip (cos az_i, sin az_i, 0)``; the shoulder yaw ``theta0`` about
body z after the limb's azimuth ``az_i``, ``R0 = Rz(az_i + theta0)``; the hip hinge about the leg
plane's ``-y`` axis, ``R1 = R0 R_{-y}(theta1)``; the knee ``l_F`` out along the femur's x axis,
``R2 = R1 R_{-y}(theta2)``.

The composite (:meth:`MassModel.composite`) is the parallel-axis sum over the thirteen bodies::

    m = sum m_k,   c = sum m_k c_k / m,
    J = sum R_k J_k R_k^T + m_k (|d_k|^2 I - d_k d_k^T),   d_k = c_k - c
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.robot import MorphoGearParams
from morphomove.rotations import rot_neg_y, rot_z

FloatArray = NDArray[np.float64]


def hip_positions_m(params: MorphoGearParams) -> FloatArray:
    """(4, 3) float array [m]: each hip in the body frame, in
    :data:`~morphomove.robot.LIMB_NAMES` order."""
    az = np.asarray(params.limb_azimuth_rad, dtype=float)
    r = params.hip_radius_m
    return np.stack([r * np.cos(az), r * np.sin(az), np.zeros(4)], axis=-1)


@dataclass(frozen=True, eq=False)
class MassModel:
    """Mass properties of the flying robot: the base and four three-link limbs.

    Attributes
    ----------
    base_mass_kg : mass of the base body [kg]
    base_com_m : (3,) its centre of mass, body frame [m]
    base_inertia_kg_m2 : (3, 3) its inertia about that centre, body axes [kg m^2]
    hip_m : (4, 3) shoulder joints in the body frame [m]
    azimuth_rad : (4,) each limb's azimuth (its leg plane at ``theta0 = 0``) [rad]
    femur_m : (4,) hip-to-knee distance along the femur [m]
    link_mass_kg : (4, 3) shoulder, femur, tibia (with its foot) masses [kg]
    link_com_m : (4, 3, 3) each link's centre of mass in its own frame [m]
    link_inertia_kg_m2 : (4, 3, 3, 3) each link's inertia about its centre, own axes [kg m^2]
    standing_rad : (4, 3) the joint angles assumed when a state carries none [rad]
    gravity_m_s2 : gravity [m/s^2]
    """

    base_mass_kg: float
    base_com_m: FloatArray
    base_inertia_kg_m2: FloatArray
    hip_m: FloatArray
    azimuth_rad: FloatArray
    femur_m: FloatArray
    link_mass_kg: FloatArray
    link_com_m: FloatArray
    link_inertia_kg_m2: FloatArray
    standing_rad: FloatArray
    gravity_m_s2: float = 9.81

    @property
    def mass_kg(self) -> float:
        """Total mass [kg]."""
        return float(self.base_mass_kg + self.link_mass_kg.sum())

    def link_frames(self, joints_rad: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Origins (4, 3, 3) [m] and rotations (4, 3, 3, 3) of every link frame in the body
        frame for the joint angles ``joints_rad`` (4, 3) or (12,) [rad]."""
        q = np.asarray(joints_rad, dtype=float).reshape(4, 3)
        pos = np.zeros((4, 3, 3))
        rot = np.zeros((4, 3, 3, 3))
        for i in range(4):
            r0 = rot_z(float(self.azimuth_rad[i]) + q[i, 0])
            r1 = r0 @ rot_neg_y(q[i, 1])
            r2 = r1 @ rot_neg_y(q[i, 2])
            hip = self.hip_m[i]
            pos[i] = [hip, hip, hip + r1[:, 0] * self.femur_m[i]]
            rot[i] = [r0, r1, r2]
        return pos, rot

    def composite(self, joints_rad: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
        """Centre of mass (3,) [m] and inertia about it (3, 3) [kg m^2], body frame, for the
        joint angles ``joints_rad`` (``None``: :attr:`standing_rad`)."""
        q = self.standing_rad if joints_rad is None else joints_rad
        pos, rot = self.link_frames(q)
        masses = [self.base_mass_kg]
        coms = [np.asarray(self.base_com_m, dtype=float)]
        inertias = [np.asarray(self.base_inertia_kg_m2, dtype=float)]
        for i in range(4):
            for j in range(3):
                r = rot[i, j]
                masses.append(float(self.link_mass_kg[i, j]))
                coms.append(pos[i, j] + r @ self.link_com_m[i, j])
                inertias.append(r @ self.link_inertia_kg_m2[i, j] @ r.T)
        m = np.array(masses)
        com = (m[:, None] * np.array(coms)).sum(0) / m.sum()
        total = np.zeros((3, 3))
        for mk, ck, ik in zip(m, coms, inertias, strict=True):
            d = ck - com
            total += ik + mk * (float(d @ d) * np.eye(3) - np.outer(d, d))
        return com, total

    def matched(self, mass_kg: float, inertia_kg_m2: ArrayLike) -> MassModel:
        """This model made to agree with a vehicle estimate: every mass and inertia scaled by
        ``mass_kg / self.mass_kg``, then the base's principal moments shifted so that the
        standing composite's diagonal is ``inertia_kg_m2`` (3,) [kg m^2] (the flight
        controller's belief about the robot, e.g. a drawn estimate error,
        :class:`~morphomove.control.flight.cascaded.VehicleParams`); the limbs still move the
        centre of mass and the inertia around it.

        Raises
        ------
        ValueError
            When the shift would leave the base's inertia not positive definite.
        """
        k = float(mass_kg) / self.mass_kg
        scaled = replace(
            self,
            base_mass_kg=self.base_mass_kg * k,
            base_inertia_kg_m2=self.base_inertia_kg_m2 * k,
            link_mass_kg=self.link_mass_kg * k,
            link_inertia_kg_m2=self.link_inertia_kg_m2 * k,
        )
        _, j_stand = scaled.composite()
        shift = np.asarray(inertia_kg_m2, dtype=float).reshape(3) - np.diag(j_stand)
        base = scaled.base_inertia_kg_m2 + np.diag(shift)
        if np.any(np.linalg.eigvalsh(base) <= 0.0):
            raise ValueError(
                f"inertia estimate {inertia_kg_m2!r} leaves the base's inertia negative"
            )
        return replace(scaled, base_inertia_kg_m2=base)


def limb_geometry(params: MorphoGearParams) -> dict[str, FloatArray]:
    """The chain's geometry of :class:`MassModel` from the robot parameters: ``hip_m``
    (:func:`hip_positions_m`), ``azimuth_rad``, ``femur_m`` (Table I)."""
    return {
        "hip_m": hip_positions_m(params),
        "azimuth_rad": np.asarray(params.limb_azimuth_rad, dtype=float),
        "femur_m": np.full(4, params.femur_m),
    }
