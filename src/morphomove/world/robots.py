"""Robot profiles: which MorphoGear a scenario describes (``simulator.robot``, ``roles.ROBOTS``).

A :class:`RobotProfile` is a frozen set of :class:`~morphomove.robot.MorphoGearParams`
overrides and the robot's standing pose; :meth:`RobotProfile.params` is the base the
scenario's ``robot:`` section overrides single parameters on
(:func:`morphomove.world.scenario.parse_scenario`), so the body height, the joint (IK) limits
and the step bound a_max of paper eq. (amax) all follow the profile.

* ``paper`` (:data:`PAPER_ROBOT`, the default): the paper's Table I, the defaults of
  :class:`~morphomove.robot.MorphoGearParams` (l_F 0.154 m, l_T 0.206 m, H 0.31 m).
* ``lab`` (:data:`LAB_ROBOT`): the authors' hardware as their public code describes it: the
  MPC node's l_F = 0.155 m, l_T = 0.275 m, and the gait executor's standing pose, femur
  -25 deg, tibia -65 deg (hip yaw 0), and its joint clamps, from which H and a_max follow by
  the forward kinematics (:func:`leg_plane_fk`) and eq. (amax).

World layer: imports the base layer only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams


def leg_plane_fk(
    femur_m: float, tibia_m: float, theta1_rad: float, theta2_rad: float
) -> tuple[float, float]:
    """Foot ``(x, z)`` in the leg plane [m] (x outward from the hip, z up) for the hip pitch
    ``theta1_rad`` (from the horizontal, negative down) and the knee pitch ``theta2_rad``
    (relative to the femur): the forward kinematics that paper eqs. (IK1)-(IK3) invert, the
    convention of :func:`morphomove.gait.kinematics.leg_fk`."""
    t12 = theta1_rad + theta2_rad
    x = femur_m * math.cos(theta1_rad) + tibia_m * math.cos(t12)
    z = femur_m * math.sin(theta1_rad) + tibia_m * math.sin(t12)
    return x, z


@dataclass(frozen=True)
class RobotProfile:
    """One robot: its parameter overrides and its standing pose (``roles.ROBOTS``).

    Attributes
    ----------
    name : the profile's registry name
    description : where its figures come from
    overrides : :class:`~morphomove.robot.MorphoGearParams` fields that differ from the
        paper's (name, value) pairs, applied by :meth:`params`
    standing_pose_rad : ``(theta1, theta2)`` of every limb standing, hip yaw 0 [rad], in the
        convention of :func:`leg_plane_fk`; ``None``: the profile gives H, and the gait
        derives the pose from it (:func:`morphomove.gait.stance.standing_pose_rad`)
    """

    name: str
    description: str
    overrides: tuple[tuple[str, Any], ...] = field(default=())
    standing_pose_rad: tuple[float, float] | None = None

    def params(self, base: MorphoGearParams = DEFAULT_PARAMS) -> MorphoGearParams:
        """``base`` with this profile's overrides (validated like any
        :class:`~morphomove.robot.MorphoGearParams`; ``base`` itself without overrides)."""
        if not self.overrides:
            return base
        return base.with_overrides(dict(self.overrides), prefix="simulator.robot")


PAPER_ROBOT = RobotProfile(
    "paper",
    "the paper's Table I: l_F 0.154 m, l_T 0.206 m, H 0.31 m, hip and knee -90..0 deg",
)
"""The paper's robot: :data:`~morphomove.robot.DEFAULT_PARAMS` unchanged (the default)."""

LAB_FEMUR_M = 0.155
"""l_F of the authors' hardware [m]: the MPC node's femur length (15.5 cm)."""
LAB_TIBIA_M = 0.275
"""l_T of the authors' hardware [m]: the MPC node's tibia length (27.5 cm)."""
LAB_STANDING_POSE_RAD = (math.radians(-25.0), math.radians(-65.0))
"""The gait executor's standing pose: femur -25 deg, tibia -65 deg, read in the convention of
:func:`leg_plane_fk` (hip pitch from the horizontal, knee relative to the femur), so the tibia
stands vertical, as in the authors' MPC node's own pose (-30 / -60 deg)."""
LAB_JOINT_RANGES_RAD = (
    (math.radians(-30.0), math.radians(30.0)),
    (math.radians(-90.0), math.radians(30.0)),
    (math.radians(-90.0), math.radians(90.0)),
)
"""The gait executor's clamps of every joint command: hip yaw -30..30, femur -90..30, tibia
-90..90 deg (the IK limits of the ``lab`` robot)."""
LAB_BODY_HEIGHT_M = -leg_plane_fk(LAB_FEMUR_M, LAB_TIBIA_M, *LAB_STANDING_POSE_RAD)[1]
"""H of the authors' hardware [m]: hip to foot at the standing pose, ``l_F sin 25 deg + l_T``
(the tibia vertical), 0.3405 m."""

LAB_ROBOT = RobotProfile(
    "lab",
    "the authors' hardware: l_F 0.155 m, l_T 0.275 m, H from the gait executor's standing "
    "pose (femur -25 deg, tibia -65 deg), its joint clamps as the IK limits",
    overrides=(
        ("femur_m", LAB_FEMUR_M),
        ("tibia_m", LAB_TIBIA_M),
        ("body_height_m", LAB_BODY_HEIGHT_M),
        ("theta0_range_rad", LAB_JOINT_RANGES_RAD[0]),
        ("theta1_range_rad", LAB_JOINT_RANGES_RAD[1]),
        ("theta2_range_rad", LAB_JOINT_RANGES_RAD[2]),
    ),
    standing_pose_rad=LAB_STANDING_POSE_RAD,
)
"""The authors' robot (:data:`LAB_FEMUR_M`, :data:`LAB_TIBIA_M`, :data:`LAB_BODY_HEIGHT_M`,
:data:`LAB_JOINT_RANGES_RAD`); a_max = sqrt((l_F + l_T)^2 - H^2) (eq. (amax)) = 0.2626 m.
Mass, hips and rotors stay the paper's (the code gives no others)."""
