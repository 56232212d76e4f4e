# ruff: noqa: E501  (the MJCF template lines are XML, kept one element per line)
"""MJCF builder of the MorphoGear digital twin, generated from :class:`MorphoGearParams`.

The XML is never kept by hand: :func:`build_mjcf` writes it from the robot parameters (Table I
geometry and joint ranges, 10.4 kg, six 13-inch rotors) and the scenario's obstacle boxes, and
:func:`build_model` compiles it once per scenario into an ``MjModel`` (the state lives apart, in
an ``MjData``: model apart from state).

Layout (world frame z up; body frame x forward, y left, z up, origin at the hip plane)
--------------------------------------------------------------------------------------
* ``base``: free joint; central cylinder, six rotor arms, motors and propeller discs. Every
  propeller disc collides (a prop strike on a wall is a crash, so the robot's footprint radius
  is the rotor tip radius ``rotor_arm_m + D/2`` = 0.565 m).
* four limbs on the body diagonals (:data:`~morphomove.robot.LIMB_NAMES` order), each a chain
  ``shoulder`` (hinge about body z, theta0) -> ``femur`` (hip hinge, theta1) -> ``tibia`` (knee
  hinge, theta2) with the foot at the tibia tip (:class:`FootModel`, below).
* Feet. MorphoGear stands on the two-finger gripper at the end of each limb (paper
  Section III-A); its dimensions are not published. **Assumption**: the robot stands on the
  two fingertips of the spread gripper, side by side across the leg plane, sized from a
  Dynamixel-driven two-finger gripper of the same class (:data:`GRIPPER_STROKE_M`, the
  OpenMANIPULATOR-X gripper, 20-75 mm): fingertips 6 cm apart (``half_width_m`` 3 cm, the
  jaws spread to 60 mm, inside that stroke) with rounded rubber tips of radius 2 cm
  (``radius_m``; the tip's radius is the least-known number, so ``tools/foot_sensitivity.py``
  runs 1-3 cm beside it). Each foot is a capsule across the leg plane, which on flat ground
  touches at its two end spheres: two fingertip contacts.
  Why not a ball (``half_width_m = 0``): in the canter gait only one diagonal pair stands at
  a time, and two point contacts on one line give no stiffness about that line; the swing
  pair moves its two feet the same way along its own diagonal, which shifts the centre of
  mass ~5 mm off the stance line, and a ball-footed twin rolls over it within two sub-steps
  (measured: 38-40 deg tilt). Two fingertips 6 cm apart give the stance pair a support strip
  6 cm wide and the twin walks within ~1 deg of level.
  Rolling: the gait's IK places the tips' *centre*; in stance the tibia turns by ~40 deg
  (its absolute angle from about -104 to -64 deg), and a round tip rolls on the floor as it
  turns, so its centre, and the body with it, travels ``radius_m`` per radian farther than
  the stroke the IK planned (at most 0.02 m x 0.7 rad = 1.4 cm per 12 cm sub-step; measured
  9.6 mm, an effective 0.48 rad), and the twin's sub-steps come out 8 % longer than commanded
  (the MPC corrects it; leg odometry models it, :mod:`morphomove.sim.twin.odometry`).
* Joint sign convention = the paper's leg plane (x outward from the hip, z up): the hip and knee
  hinges turn about the leg plane's **-y** axis, so a negative angle pitches the link *down*;
  at theta1 = theta2 = 0 the limb is stretched horizontally outward. Forward kinematics of the
  foot in the leg plane: ``x = l_F cos t1 + l_T cos(t1 + t2)``,
  ``z = l_F sin t1 + l_T sin(t1 + t2)``
  — the one the paper's eqs. (IK1)-(IK3) invert. The joint ``range`` of every hinge is the
  parameter's range (Table I).
* Actuators (in this order, so ``ctrl[:12]`` are the joints in ``(limb, theta0..2)`` order and
  ``ctrl[12:18]`` the rotor thrusts):
  twelve ``position`` servos (kp/kv, ``forcerange`` = the stall torque of a Dynamixel
  XM540-W270, the large hobby/robotics servo class that fits a 10 kg legged drone; kp and the
  stall torque from :mod:`morphomove.sim.hardware`, where the datasheet numbers live: the ideal
  twin's servos are stiff, 400 N m/rad, a drawn robot's have the drawn gain, by default the
  tuned 237.6 N m/rad of Position P Gain 3200), then six
  ``motor`` actuators on rotor sites, thrust along body z in [0, :data:`ROTOR_THRUST_MAX_N`]
  with a yaw reaction torque ``gear = (0, 0, 1, 0, 0, +-k_Q)``, spin directions alternating.
* Collision filtering: robot geoms ``contype=2, conaffinity=1``; the ground and obstacles
  ``contype=1, conaffinity=2``. So the robot touches the world but never itself, and the static
  world never self-collides.
* Hardware imperfections (:class:`~morphomove.sim.twin.imperfections.ImperfectionDraw`,
  optional): each femur and tibia is built with its drawn length error (the gait's IK keeps
  the nominal lengths), each shoulder axis tilted by its drawn mounting error (a rotation about
  the leg frame's x then y axis after the limb's azimuth), the servos given the drawn gain and
  torque limit, the battery's mass moved off the
  body axis by its drawn displacement (a collision-free point mass, the core lighter by it),
  and each foot given its drawn friction. Every foot has ``priority="1"``, so a foot-ground
  contact takes the foot's friction, not the larger of the two (MuJoCo's rule for equal
  priorities). Without a draw (or with an ideal one) the XML is the ideal twin's.
* Integrator ``implicitfast`` (stable with stiff servo damping), time step
  :data:`TIMESTEP_S`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from morphomove.robot import LIMB_NAMES, MorphoGearParams
from morphomove.rotations import quat_axis, quat_mul
from morphomove.sim.hardware import SERVO_STALL_TORQUE_NM, SERVO_STIFF_KP_NM_RAD
from morphomove.sim.twin.imperfections import ImperfectionDraw
from morphomove.world.grid import Box

# ----------------------------------------------------------------------------------------------
# Physical constants (every one named, with its source or reasoning)
# ----------------------------------------------------------------------------------------------
TIMESTEP_S = 0.002
"""Physics step [s]: 2 ms resolves the servo loop (natural period ~40 ms) with margin."""

AIR_DENSITY_KG_M3 = 1.225
"""ISA sea level."""

ROTOR_ELECTRIC_POWER_MAX_W = 600.0
"""Peak electrical power of one motor [W]: a 13-inch class multirotor motor on 6S (e.g. a
T-Motor MN4014-400KV is rated ~600 W peak)."""

ROTOR_FIGURE_OF_MERIT = 0.6
"""Propeller figure of merit (ideal / actual power) times motor efficiency folded in; 0.6 is
typical of small fixed-pitch props."""


def rotor_thrust_max_n(propeller_diameter_m: float) -> float:
    """Static thrust limit of one rotor from momentum theory with a power limit [N].

    Ideal hover power ``P = T^(3/2) / sqrt(2 rho A)``; with a figure of merit ``FM`` the
    shaft power available is ``FM * P_max``, so ``T_max = (FM P_max sqrt(2 rho A))^(2/3)``.
    For D = 13 in (A = 0.0856 m^2) this gives about 30 N (3.1 kg) per rotor, consistent with
    13x4.4 prop / 400 KV motor thrust tables (2.5-3.2 kg at full throttle on 6S), and a total
    thrust-to-weight ratio of about 1.8 for the 10.4 kg robot.
    """
    area = math.pi * (propeller_diameter_m / 2.0) ** 2
    p_shaft = ROTOR_FIGURE_OF_MERIT * ROTOR_ELECTRIC_POWER_MAX_W
    return float((p_shaft * math.sqrt(2.0 * AIR_DENSITY_KG_M3 * area)) ** (2.0 / 3.0))


ROTOR_TORQUE_PER_THRUST_M = 0.02
"""Yaw reaction torque per newton of thrust [m]: ``Q/T = (C_P / (2 pi)) D / C_T``; with
``C_T ~ 0.09``, ``C_P ~ 0.04`` (APC-style 13x4.5 static data) and D = 0.33 m, ~0.023 m."""

SERVO_KV_NMS_RAD = 8.0
"""Velocity damping [N m s / rad] (damping ratio ~0.3 on the armature alone, more with the
link inertia; implicit in ``implicitfast``)."""
SERVO_ARMATURE_KG_M2 = 0.02
"""Reflected rotor inertia of the geared servo [kg m^2] (rotor ~3e-7 kg m^2 x 272.5^2)."""
JOINT_DAMPING_NMS_RAD = 0.1
"""Gearbox friction as viscous damping [N m s / rad]."""

# Mass budget, summing to ``params.mass_kg`` (checked by the tests).
SHOULDER_MASS_KG = 0.22
"""Shoulder-yaw servo and bracket, on the shoulder body [kg]."""
FEMUR_MASS_KG = 0.30
"""Hip servo, femur tube and knee servo [kg] (two XM540s are 0.33 kg; the servos sit at the
joints, so the femur carries most of them)."""
TIBIA_MASS_KG = 0.16
"""Carbon tibia tube and the gripper at the tip [kg]."""
FOOT_MASS_KG = 0.04
"""Foot ball [kg]."""
LIMB_MASS_KG = SHOULDER_MASS_KG + FEMUR_MASS_KG + TIBIA_MASS_KG + FOOT_MASS_KG
MOTOR_MASS_KG = 0.16
"""One 13-inch class motor with its propeller [kg] (MN4014: 0.15 kg + prop)."""
ARM_MASS_KG = 0.08
"""One carbon rotor arm [kg]."""
PROP_DISC_MASS_KG = 0.001
"""The propeller disc geom only marks the swept area (its mass is in the motor)."""
PROP_DISC_THICKNESS_M = 0.01
SHOULDER_HALF_SIZE_M = (0.03, 0.025, 0.025)
"""Shoulder servo bracket box, half sizes [m] (an XM540 is 33.5 x 58.5 x 44 mm)."""
FEMUR_RADIUS_M = 0.018
"""Femur tube with the servos' width, for collision and inertia [m]."""
TIBIA_RADIUS_M = 0.012
"""Carbon tibia tube radius [m]."""
ARM_RADIUS_M = 0.012
"""Rotor arm tube radius [m] (25 mm carbon tube)."""
MOTOR_RADIUS_M = 0.025
"""Motor can radius [m] (a 40 mm class stator, 50 mm can)."""
GROUND_FRICTION = (1.0, 0.01, 0.0005)
"""Floor friction: used by contacts of every robot geom but the feet (the feet have a higher
``priority``, so their own friction is the one a foot contact uses)."""
BATTERY_GEOM_RADIUS_M = 0.01
"""Radius of the battery's point-mass geom [m] (it never collides and is not drawn)."""
MOTOR_HEIGHT_M = 0.04
"""Motor can height; the rotor plane (thrust sites) lies this far above the hip plane."""

FOOT_TORSIONAL_FRICTION_M = 0.01
"""Torsional friction of a foot contact [m] (MuJoCo's second friction coefficient): small, a
rubber tip resists spinning about the normal only over its small contact patch."""
FOOT_ROLLING_FRICTION_M = 0.0005
"""Rolling friction of a foot contact [m] (MuJoCo's third coefficient; a ``condim="4"``
contact does not use it)."""
NOMINAL_FOOT_FRICTION = 1.0
"""Sliding friction of a foot without a draw: rubber on concrete, mu ~1.0, the middle of
:data:`~morphomove.sim.hardware.FOOT_FRICTION_RANGE`."""

GRIPPER_STROKE_M = (0.020, 0.075)
"""Jaw spacing range of a Dynamixel-driven two-finger servo gripper of the robot's size class
[m]: the ROBOTIS OpenMANIPULATOR-X gripper (XM430-W350 driven, rubber pads), stroke 20-75 mm
(its specification table). MorphoGear's own gripper dimensions are not published (paper
Section III-A says only "a two-finger gripper attached at the end of each limb"), so the foot
is sized from this class (module docstring)."""


@dataclass(frozen=True)
class FootModel:
    """Geometry and friction of the twin's feet: the two fingertips of the limb's gripper.

    Assumption (module docstring, "Feet"): the robot stands on the two fingertips of its
    spread gripper, side by side across the leg plane. In MuJoCo each foot is one capsule
    geom lying across the leg plane: its axis ``2 half_width_m`` long, its radius the tip's.
    On flat ground a capsule touches at its two end spheres (MuJoCo's capsule-plane collider
    makes one contact per end), so the capsule *is* two spherical fingertips ``2 half_width_m``
    apart on the floor; it differs from two separate spheres only on an edge narrower than
    the spacing. ``half_width_m = 0`` builds a single sphere (a ball or point-like foot).

    Attributes
    ----------
    radius_m : fingertip radius [m], at least the tibia tube's :data:`TIBIA_RADIUS_M` (or the
        tube's end would touch the ground first); the kinematics (and the gait's IK) place the tip's
        centre, so the hip plane stands ``H + radius_m`` above the ground, and in stance the
        tip rolls ``radius_m`` per radian the tibia turns (module docstring, "Rolling")
    half_width_m : half the fingertip spacing across the leg plane [m] (>= 0)
    sliding_friction : mu of a foot built without an imperfection draw; a draw's per-foot
        value (:attr:`~morphomove.sim.twin.imperfections.ImperfectionDraw.foot_friction`,
        from :attr:`~morphomove.sim.twin.imperfections.Imperfections.foot_friction_range`)
        replaces it
    torsional_friction_m, rolling_friction_m : MuJoCo's other two coefficients [m]
    """

    radius_m: float = 0.02
    half_width_m: float = 0.03
    sliding_friction: float = NOMINAL_FOOT_FRICTION
    torsional_friction_m: float = FOOT_TORSIONAL_FRICTION_M
    rolling_friction_m: float = FOOT_ROLLING_FRICTION_M

    def __post_init__(self) -> None:
        if not self.radius_m >= TIBIA_RADIUS_M:
            raise ValueError(
                f"foot radius_m = {self.radius_m} must be >= the tibia tube's radius "
                f"{TIBIA_RADIUS_M} m (a smaller tip leaves the tube's end to touch the ground)"
            )
        if not self.half_width_m >= 0:
            raise ValueError(f"foot half_width_m = {self.half_width_m} must be >= 0")
        if min(self.sliding_friction, self.torsional_friction_m, self.rolling_friction_m) < 0:
            raise ValueError("foot friction coefficients must be >= 0")

    def friction(self, sliding: float | None = None) -> tuple[float, float, float]:
        """MuJoCo's ``friction`` triple, with ``sliding`` (a drawn mu) if given."""
        mu = self.sliding_friction if sliding is None else float(sliding)
        return (mu, self.torsional_friction_m, self.rolling_friction_m)


DEFAULT_FOOT = FootModel()
"""The twin's feet: fingertips of radius 2 cm, 6 cm apart (the gripper spread to 60 mm, inside
:data:`GRIPPER_STROKE_M`), mu 1.0 without a draw."""


@dataclass(frozen=True)
class TwinLayout:
    """Names and indices the plant needs to read the compiled model (no MuJoCo types here).

    Attributes
    ----------
    joint_names : (12,) names in ``(limb, theta0, theta1, theta2)`` order
    rotor_names : (6,) rotor site names
    rotor_xy_m : (6, 2) rotor positions in the body frame [m]
    rotor_spin : (6,) +1 (counter-clockwise seen from above, reacts clockwise) or -1
    thrust_max_n : per-rotor thrust limit [N]
    torque_per_thrust_m : yaw reaction torque per thrust [m]
    robot_geom_prefix : every robot geom name starts with it
    obstacle_geom_prefix : every obstacle geom name starts with it
    """

    joint_names: tuple[str, ...]
    rotor_names: tuple[str, ...]
    rotor_xy_m: tuple[tuple[float, float], ...]
    rotor_spin: tuple[float, ...]
    thrust_max_n: float
    torque_per_thrust_m: float
    robot_geom_prefix: str = "robot_"
    obstacle_geom_prefix: str = "obstacle_"


def base_mass_kg(params: MorphoGearParams) -> float:
    """Mass of the base (frame, battery, avionics, arms, motors) [kg]: the rest of the budget."""
    return params.mass_kg - 4 * LIMB_MASS_KG


def rotor_azimuths_rad(params: MorphoGearParams) -> list[float]:
    """Rotor azimuths: hexacopter X-layout at 30 + 60 k deg (between the limb diagonals)."""
    n = params.rotor_count
    return [math.radians(30.0) + 2.0 * math.pi * k / n for k in range(n)]


def layout(params: MorphoGearParams) -> TwinLayout:
    """The :class:`TwinLayout` of the model that :func:`build_mjcf` writes for ``params``."""
    az = rotor_azimuths_rad(params)
    joints = tuple(f"{limb}_theta{j}" for limb in LIMB_NAMES for j in range(3))
    return TwinLayout(
        joint_names=joints,
        rotor_names=tuple(f"rotor_{k}" for k in range(params.rotor_count)),
        rotor_xy_m=tuple(
            (params.rotor_arm_m * math.cos(a), params.rotor_arm_m * math.sin(a)) for a in az
        ),
        rotor_spin=tuple(1.0 if k % 2 == 0 else -1.0 for k in range(params.rotor_count)),
        thrust_max_n=rotor_thrust_max_n(params.propeller_diameter_m),
        torque_per_thrust_m=ROTOR_TORQUE_PER_THRUST_M,
    )


def _f(v: float) -> str:
    return f"{v:.12g}"


def _v(values: Sequence[float]) -> str:
    return " ".join(_f(v) for v in values)


def _obstacle_geoms(boxes: Sequence[Box]) -> list[str]:
    out = []
    for i, (lo, hi) in enumerate(boxes):
        centre = [(a + b) / 2.0 for a, b in zip(lo, hi, strict=True)]
        half = [max((b - a) / 2.0, 1e-4) for a, b in zip(lo, hi, strict=True)]
        out.append(
            f'<geom name="obstacle_{i}" type="box" pos="{_v(centre)}" size="{_v(half)}" '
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
        f'size="{_f(foot.radius_m)}" mass="{_f(FOOT_MASS_KG)}" condim="4" priority="1" '
        f'friction="{_v(friction)}" contype="2" conaffinity="1" rgba="0.9 0.5 0.1 1"'
    )
    w = foot.half_width_m
    if w == 0:
        return f'<geom name="robot_{name}_foot" type="sphere" pos="{_f(centre_m)} 0 0" {common}/>'
    return (
        f'<geom name="robot_{name}_foot" type="capsule" '
        f'fromto="{_f(centre_m)} {_f(-w)} 0 {_f(centre_m)} {_f(w)} 0" {common}/>'
    )


def _limb_xml(
    params: MorphoGearParams, index: int, draw: ImperfectionDraw | None, foot: FootModel
) -> str:
    name = LIMB_NAMES[index]
    az = params.limb_azimuth_rad[index]
    r = params.hip_radius_m
    lf, lt = params.femur_m, params.tibia_m
    friction = foot.friction()
    orient = f'euler="0 0 {_f(az)}"'  # leg frame: x outward along the diagonal
    if draw is not None:
        lf += float(draw.femur_error_m[index])
        lt += float(draw.tibia_error_m[index])
        friction = foot.friction(float(draw.foot_friction[index]))
        tilt = draw.mounting_rad[index]
        if np.any(tilt):
            orient = f'quat="{_v(shoulder_quat(az, float(tilt[0]), float(tilt[1])))}"'
    t0, t1, t2 = params.theta0_range_rad, params.theta1_range_rad, params.theta2_range_rad
    hip = (r * math.cos(az), r * math.sin(az), 0.0)
    foot_centre = lt  # the fingertips' centre is the tibia tip, the point the gait's IK places
    g = 'contype="2" conaffinity="1"'
    return f"""
      <body name="{name}_shoulder" pos="{_v(hip)}" {orient}>
        <joint name="{name}_theta0" type="hinge" axis="0 0 1" range="{_v(t0)}"/>
        <geom name="robot_{name}_shoulder" type="box" size="{_v(SHOULDER_HALF_SIZE_M)}" mass="{_f(SHOULDER_MASS_KG)}" {g} rgba="0.2 0.2 0.25 1"/>
        <body name="{name}_femur">
          <joint name="{name}_theta1" type="hinge" axis="0 -1 0" range="{_v(t1)}"/>
          <geom name="robot_{name}_femur" type="capsule" fromto="0 0 0 {_f(lf)} 0 0" size="{_f(FEMUR_RADIUS_M)}" mass="{_f(FEMUR_MASS_KG)}" {g} rgba="0.15 0.15 0.15 1"/>
          <body name="{name}_tibia" pos="{_f(lf)} 0 0">
            <joint name="{name}_theta2" type="hinge" axis="0 -1 0" range="{_v(t2)}"/>
            <geom name="robot_{name}_tibia" type="capsule" fromto="0 0 0 {_f(foot_centre)} 0 0" size="{_f(TIBIA_RADIUS_M)}" mass="{_f(TIBIA_MASS_KG)}" {g} rgba="0.3 0.3 0.3 1"/>
            {_foot_geom(name, foot_centre, foot, friction)}
          </body>
        </body>
      </body>"""


def _base_geoms(params: MorphoGearParams, draw: ImperfectionDraw | None) -> list[str]:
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
            f'<geom name="battery" type="sphere" pos="{_v(pos)}" size="{_f(BATTERY_GEOM_RADIUS_M)}" '
            f'mass="{_f(m_bat)}" contype="0" conaffinity="0" group="3" rgba="0 0 0 0"/>'
        )
    if core_mass <= 0:
        raise ValueError(f"mass_kg = {params.mass_kg} is too small for the twin's mass budget")
    out = [
        f'<geom name="robot_core" type="cylinder" size="{_f(params.body_radius_m)} '
        f'{_f(params.body_thickness_m / 2)}" mass="{_f(core_mass)}" {g} rgba="0.25 0.3 0.4 1"/>',
        *battery,
    ]
    prop_r = params.propeller_diameter_m / 2.0
    for k, a in enumerate(az):
        c, s = math.cos(a), math.sin(a)
        end = (params.rotor_arm_m * c, params.rotor_arm_m * s)
        start = (params.body_radius_m * c, params.body_radius_m * s)
        out.append(
            f'<geom name="robot_arm_{k}" type="capsule" fromto="{_v(start)} 0 {_v(end)} 0" '
            f'size="{_f(ARM_RADIUS_M)}" mass="{_f(ARM_MASS_KG)}" {g} rgba="0.1 0.1 0.1 1"/>'
        )
        out.append(
            f'<geom name="robot_motor_{k}" type="cylinder" pos="{_v(end)} {_f(MOTOR_HEIGHT_M / 2)}" '
            f'size="{_f(MOTOR_RADIUS_M)} {_f(MOTOR_HEIGHT_M / 2)}" mass="{_f(MOTOR_MASS_KG)}" {g} '
            'rgba="0.6 0.6 0.65 1"/>'
        )
        spin_rgba = "0.2 0.6 1 0.35" if k % 2 == 0 else "1 0.3 0.2 0.35"
        out.append(
            f'<geom name="robot_prop_{k}" type="cylinder" '
            f'pos="{_v(end)} {_f(MOTOR_HEIGHT_M + PROP_DISC_THICKNESS_M / 2)}" '
            f'size="{_f(prop_r)} {_f(PROP_DISC_THICKNESS_M / 2)}" mass="{_f(PROP_DISC_MASS_KG)}" '
            f'{g} rgba="{spin_rgba}"/>'
        )
        out.append(f'<site name="rotor_{k}" pos="{_v(end)} {_f(MOTOR_HEIGHT_M)}" size="0.01"/>')
    return out


def build_mjcf(
    params: MorphoGearParams,
    boxes: Sequence[Box] = (),
    world_size_m: Sequence[float] = (8.0, 4.0, 3.0),
    draw: ImperfectionDraw | None = None,
    foot: FootModel = DEFAULT_FOOT,
) -> str:
    """The twin's MJCF text for ``params`` and the obstacle ``boxes`` (static box geoms).

    Parameters
    ----------
    params : robot parameters (geometry, joint ranges, mass, rotors)
    boxes : ``((min xyz), (max xyz))`` obstacle corners [m]
    world_size_m : (3,) world extent [m]; the ground plane covers it with a margin
    draw : the run's hardware imperfections (link lengths, mounting tilts, battery, foot
        friction; module docstring); ``None``: the ideal robot
    foot : the feet's geometry and friction (:class:`FootModel`; a draw's foot friction
        replaces its sliding mu)
    """
    lay = layout(params)
    limbs = "".join(_limb_xml(params, i, draw, foot) for i in range(4))
    base = "\n        ".join(_base_geoms(params, draw))
    obstacles = "\n    ".join(_obstacle_geoms(boxes))
    sx, sy = world_size_m[0], world_size_m[1]
    plane_half = (sx / 2 + 5.0, sy / 2 + 5.0)
    stand_z = params.body_height_m + 0.05
    kp, stall = SERVO_STIFF_KP_NM_RAD, SERVO_STALL_TORQUE_NM
    if draw is not None:
        kp, stall = draw.imperfections.servo_kp_nm_rad, draw.imperfections.servo_stall_torque_nm
    servo = (
        f'kp="{_f(kp)}" kv="{_f(SERVO_KV_NMS_RAD)}" forcelimited="true" '
        f'forcerange="{_f(-stall)} {_f(stall)}"'
    )
    joint_ranges = (params.theta0_range_rad, params.theta1_range_rad, params.theta2_range_rad)
    servos = "\n    ".join(
        f'<position name="servo_{jn}" joint="{jn}" {servo} ctrllimited="true" '
        f'ctrlrange="{_v(joint_ranges[i % 3])}"/>'
        for i, jn in enumerate(lay.joint_names)
    )
    rotors = "\n    ".join(
        f'<motor name="thrust_{k}" site="rotor_{k}" ctrllimited="true" '
        f'ctrlrange="0 {_f(lay.thrust_max_n)}" '
        f'gear="0 0 1 0 0 {_f(-spin * lay.torque_per_thrust_m)}"/>'
        for k, spin in enumerate(lay.rotor_spin)
    )
    return f"""<mujoco model="morphogear">
  <compiler angle="radian" inertiafromgeom="true" autolimits="true"/>
  <option timestep="{_f(TIMESTEP_S)}" integrator="implicitfast" gravity="0 0 {_f(-params.gravity_m_s2)}"/>
  <default>
    <joint damping="{_f(JOINT_DAMPING_NMS_RAD)}" armature="{_f(SERVO_ARMATURE_KG_M2)}" limited="true"/>
  </default>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.95 0.97 1" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.72 0.74 0.76" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="16 16" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light name="sun" pos="{_f(sx / 2)} {_f(sy / 2)} 8" dir="0 0 -1" directional="true"/>
    <geom name="ground" type="plane" pos="{_f(sx / 2)} {_f(sy / 2)} 0" size="{_v(plane_half)} 0.1" material="grid" contype="1" conaffinity="2" friction="{_v(GROUND_FRICTION)}"/>
    {obstacles}
    <camera name="side" pos="{_f(sx / 2)} {_f(-sy * 1.2)} {_f(2.5)}" xyaxes="1 0 0 0 0.45 0.89" mode="fixed"/>
    <body name="base" pos="0 0 {_f(stand_z)}">
      <freejoint name="base_free"/>
      <camera name="chase" pos="-2.2 -2.2 1.6" xyaxes="0.707 -0.707 0 0.3 0.3 0.9" mode="trackcom"/>
        {base}{limbs}
    </body>
  </worldbody>
  <actuator>
    {servos}
    {rotors}
  </actuator>
</mujoco>
"""


def build_model(
    params: MorphoGearParams,
    boxes: Sequence[Box] = (),
    world_size_m: Sequence[float] = (8.0, 4.0, 3.0),
    draw: ImperfectionDraw | None = None,
    foot: FootModel = DEFAULT_FOOT,
) -> Any:
    """Compile :func:`build_mjcf` into an ``mujoco.MjModel`` (once per scenario, draw and
    foot)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(build_mjcf(params, boxes, world_size_m, draw, foot))
