# ruff: noqa: E501  (the MJCF template lines are XML, kept one element per line)
"""The bodies of the twin's MJCF: the base (core, battery, rotor arms, motors, propeller discs,
rotor sites), the four limbs (shoulder, femur, tibia, foot) and the obstacle boxes, as XML
fragments that :func:`morphomove.sim.twin.model.build_mjcf` places in the world (module
docstring there: layout, sign convention, collision filtering, imperfections).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from morphomove.robot import LIMB_NAMES, MorphoGearParams
from morphomove.rotations import quat_axis, quat_mul
from morphomove.sim.twin.imperfections import ImperfectionDraw
from morphomove.sim.twin.parts import (
    ARM_MASS_KG,
    ARM_RADIUS_M,
    BATTERY_GEOM_RADIUS_M,
    FEMUR_MASS_KG,
    FEMUR_RADIUS_M,
    FOOT_MASS_KG,
    MOTOR_HEIGHT_M,
    MOTOR_MASS_KG,
    MOTOR_RADIUS_M,
    PROP_DISC_MASS_KG,
    PROP_DISC_THICKNESS_M,
    SHOULDER_HALF_SIZE_M,
    SHOULDER_MASS_KG,
    TIBIA_MASS_KG,
    TIBIA_RADIUS_M,
    FootModel,
    base_mass_kg,
    rotor_azimuths_rad,
)
from morphomove.world.grid import Box


def fmt(v: float) -> str:
    """A number as the MJCF writes it (12 significant digits)."""
    return f"{v:.12g}"


def fmt_vec(values: Sequence[float]) -> str:
    """Numbers separated by spaces, as :func:`fmt` writes each."""
    return " ".join(fmt(v) for v in values)


def obstacle_geoms(boxes: Sequence[Box]) -> list[str]:
    """One static box geom per obstacle ``((min xyz), (max xyz))`` [m]."""
    out = []
    for i, (lo, hi) in enumerate(boxes):
        centre = [(a + b) / 2.0 for a, b in zip(lo, hi, strict=True)]
        half = [max((b - a) / 2.0, 1e-4) for a, b in zip(lo, hi, strict=True)]
        out.append(
            f'<geom name="obstacle_{i}" type="box" pos="{fmt_vec(centre)}" size="{fmt_vec(half)}" '
            'contype="1" conaffinity="2" rgba="0.55 0.45 0.4 1"/>'
        )
    return out


def shoulder_quat(azimuth_rad: float, tilt_x_rad: float, tilt_y_rad: float) -> tuple[float, ...]:
    """MuJoCo quaternion of a shoulder frame: the limb's ``azimuth_rad`` about body z, then the
    mounting tilts about the leg frame's x and y axes [rad] (``qz qx qy``)."""
    q = quat_mul(
        quat_mul(quat_axis(2, azimuth_rad), quat_axis(0, tilt_x_rad)), quat_axis(1, tilt_y_rad)
    )
    return tuple(float(v) for v in q)


def _foot_geom(name: str, centre_m: float, foot: FootModel, friction: Sequence[float]) -> str:
    """The foot geom at the tibia tip: a capsule across the leg plane, or a sphere when the
    foot has no width."""
    common = (
        f'size="{fmt(foot.radius_m)}" mass="{fmt(FOOT_MASS_KG)}" condim="4" priority="1" '
        f'friction="{fmt_vec(friction)}" contype="2" conaffinity="1" rgba="0.9 0.5 0.1 1"'
    )
    w = foot.half_width_m
    if w == 0:
        return f'<geom name="robot_{name}_foot" type="sphere" pos="{fmt(centre_m)} 0 0" {common}/>'
    return (
        f'<geom name="robot_{name}_foot" type="capsule" '
        f'fromto="{fmt(centre_m)} {fmt(-w)} 0 {fmt(centre_m)} {fmt(w)} 0" {common}/>'
    )


def limb_xml(
    params: MorphoGearParams, index: int, draw: ImperfectionDraw | None, foot: FootModel
) -> str:
    name = LIMB_NAMES[index]
    az = params.limb_azimuth_rad[index]
    r = params.hip_radius_m
    lf, lt = params.femur_m, params.tibia_m
    friction = foot.friction()
    orient = f'euler="0 0 {fmt(az)}"'  # leg frame: x outward along the diagonal
    if draw is not None:
        lf += float(draw.femur_error_m[index])
        lt += float(draw.tibia_error_m[index])
        friction = foot.friction(float(draw.foot_friction[index]))
        tilt = draw.mounting_rad[index]
        if np.any(tilt):
            orient = f'quat="{fmt_vec(shoulder_quat(az, float(tilt[0]), float(tilt[1])))}"'
    t0, t1, t2 = params.theta0_range_rad, params.theta1_range_rad, params.theta2_range_rad
    hip = (r * math.cos(az), r * math.sin(az), 0.0)
    foot_centre = lt  # the fingertips' centre is the tibia tip, the point the gait's IK places
    g = 'contype="2" conaffinity="1"'
    return f"""
      <body name="{name}_shoulder" pos="{fmt_vec(hip)}" {orient}>
        <joint name="{name}_theta0" type="hinge" axis="0 0 1" range="{fmt_vec(t0)}"/>
        <geom name="robot_{name}_shoulder" type="box" size="{fmt_vec(SHOULDER_HALF_SIZE_M)}" mass="{fmt(SHOULDER_MASS_KG)}" {g} rgba="0.2 0.2 0.25 1"/>
        <body name="{name}_femur">
          <joint name="{name}_theta1" type="hinge" axis="0 -1 0" range="{fmt_vec(t1)}"/>
          <geom name="robot_{name}_femur" type="capsule" fromto="0 0 0 {fmt(lf)} 0 0" size="{fmt(FEMUR_RADIUS_M)}" mass="{fmt(FEMUR_MASS_KG)}" {g} rgba="0.15 0.15 0.15 1"/>
          <body name="{name}_tibia" pos="{fmt(lf)} 0 0">
            <joint name="{name}_theta2" type="hinge" axis="0 -1 0" range="{fmt_vec(t2)}"/>
            <geom name="robot_{name}_tibia" type="capsule" fromto="0 0 0 {fmt(foot_centre)} 0 0" size="{fmt(TIBIA_RADIUS_M)}" mass="{fmt(TIBIA_MASS_KG)}" {g} rgba="0.3 0.3 0.3 1"/>
            {_foot_geom(name, foot_centre, foot, friction)}
          </body>
        </body>
      </body>"""


def base_geoms(params: MorphoGearParams, draw: ImperfectionDraw | None) -> list[str]:
    g = 'contype="2" conaffinity="1"'
    n = params.rotor_count
    az = rotor_azimuths_rad(params)
    core_mass = base_mass_kg(params) - n * (MOTOR_MASS_KG + ARM_MASS_KG + PROP_DISC_MASS_KG)
    battery = []
    if draw is not None and np.any(draw.battery_offset_m):
        m_bat = draw.imperfections.battery_mass_kg
        core_mass -= m_bat
        pos = (float(draw.battery_offset_m[0]), float(draw.battery_offset_m[1]), 0.0)
        battery.append(
            f'<geom name="battery" type="sphere" pos="{fmt_vec(pos)}" size="{fmt(BATTERY_GEOM_RADIUS_M)}" '
            f'mass="{fmt(m_bat)}" contype="0" conaffinity="0" group="3" rgba="0 0 0 0"/>'
        )
    if core_mass <= 0:
        raise ValueError(f"mass_kg = {params.mass_kg} is too small for the twin's mass budget")
    out = [
        f'<geom name="robot_core" type="cylinder" size="{fmt(params.body_radius_m)} '
        f'{fmt(params.body_thickness_m / 2)}" mass="{fmt(core_mass)}" {g} rgba="0.25 0.3 0.4 1"/>',
        *battery,
    ]
    prop_r = params.propeller_diameter_m / 2.0
    for k, a in enumerate(az):
        c, s = math.cos(a), math.sin(a)
        end = (params.rotor_arm_m * c, params.rotor_arm_m * s)
        start = (params.body_radius_m * c, params.body_radius_m * s)
        out.append(
            f'<geom name="robot_arm_{k}" type="capsule" fromto="{fmt_vec(start)} 0 {fmt_vec(end)} 0" '
            f'size="{fmt(ARM_RADIUS_M)}" mass="{fmt(ARM_MASS_KG)}" {g} rgba="0.1 0.1 0.1 1"/>'
        )
        out.append(
            f'<geom name="robot_motor_{k}" type="cylinder" pos="{fmt_vec(end)} {fmt(MOTOR_HEIGHT_M / 2)}" '
            f'size="{fmt(MOTOR_RADIUS_M)} {fmt(MOTOR_HEIGHT_M / 2)}" mass="{fmt(MOTOR_MASS_KG)}" {g} '
            'rgba="0.6 0.6 0.65 1"/>'
        )
        spin_rgba = "0.2 0.6 1 0.35" if k % 2 == 0 else "1 0.3 0.2 0.35"
        out.append(
            f'<geom name="robot_prop_{k}" type="cylinder" '
            f'pos="{fmt_vec(end)} {fmt(MOTOR_HEIGHT_M + PROP_DISC_THICKNESS_M / 2)}" '
            f'size="{fmt(prop_r)} {fmt(PROP_DISC_THICKNESS_M / 2)}" mass="{fmt(PROP_DISC_MASS_KG)}" '
            f'{g} rgba="{spin_rgba}"/>'
        )
        out.append(
            f'<site name="rotor_{k}" pos="{fmt_vec(end)} {fmt(MOTOR_HEIGHT_M)}" size="0.01"/>'
        )
    return out
