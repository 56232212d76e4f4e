"""MorphoGear's physical parameters (paper Table I and the MorphoGear AIM-2023 paper).

:class:`MorphoGearParams` is frozen and validated on construction: impossible geometry (a body
height at or beyond the fully stretched limb, non-positive lengths, empty joint ranges) raises
:class:`~morphomove.errors.ParameterError` instead of producing NaNs downstream.

Conventions
-----------
* Body frame: x forward, y left, z up, origin at the body centre (the hip plane).
* Limbs sit on the body diagonals (X layout), in the order front-left, rear-left, rear-right,
  front-right (counter-clockwise from +x, at 45, 135, 225, 315 degrees).
* Diagonal pairs: pair 0 = front-left + rear-right (moves along +45 deg), pair 1 = front-right +
  rear-left (moves along -45 deg). This is the sub-step order of paper eq. (X).
* Joint angles: theta0 shoulder yaw about the body z axis (0 = limb along its diagonal),
  theta1 hip pitch and theta2 knee pitch in the leg plane, both in [-90, 0] deg (Table I):
  theta1 from the horizontal outward axis, theta2 relative to the femur, negative = down
  (the convention of eqs. (IK1)-(IK3); see :mod:`morphomove.gait.kinematics`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from morphomove.errors import ParameterError

LIMB_NAMES: tuple[str, str, str, str] = ("front_left", "rear_left", "rear_right", "front_right")
"""Limb order used by every per-limb array in the package."""

DIAGONAL_PAIRS: tuple[tuple[int, int], tuple[int, int]] = ((0, 2), (3, 1))
"""Limb indices of diagonal pair 0 (FL + RR, +45 deg) and pair 1 (FR + RL, -45 deg)."""

INCH_M = 0.0254


def _deg(value: float) -> float:
    return math.radians(value)


_ENERGY_POSITIVE = (
    "walk_step_length_m",
    "walk_substep_time_s",
    "servo_power_w",
    "air_density_kg_m3",
    "drag_area_m2",
    "fly_speed_m_s",
    "climb_speed_m_s",
    "takeoff_time_s",
    "landing_time_s",
    "battery_capacity_ah",
    "battery_voltage_v",
)
"""Energy-model fields that must be positive; ``avionics_power_w`` may be 0."""


def _is_number(value: Any) -> bool:
    """A real int or float (``bool`` is an ``int`` subclass in Python: refused) that is finite."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _type_problem(annotation: str, value: Any) -> str | None:
    """Why ``value`` does not fit a field annotated ``annotation``, or ``None`` when it does.

    Handles every annotation used by :class:`MorphoGearParams` (``float``, ``int``,
    ``tuple[float, ...]`` of a fixed length); any other annotation raises ``TypeError`` so a new
    field cannot slip through unchecked.
    """
    if annotation == "float":
        return None if _is_number(value) else f"must be a finite number, got {value!r}"
    if annotation == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
        return None if ok else f"must be an integer, got {value!r}"
    if annotation.startswith("tuple[") and set(annotation[6:-1].split(", ")) == {"float"}:
        n = len(annotation[6:-1].split(", "))
        if not isinstance(value, tuple) or len(value) != n:
            return f"must be a list of {n} numbers, got {value!r}"
        bad = [v for v in value if not _is_number(v)]
        return f"must hold finite numbers only, got {bad[0]!r} in {value!r}" if bad else None
    raise TypeError(f"no type check for annotation {annotation!r}")


_ENERGY_FRACTIONS = ("rotor_figure_of_merit", "climb_efficiency", "battery_usable_fraction")
"""Energy-model efficiencies, each in (0, 1]."""


@dataclass(frozen=True)
class MorphoGearParams:
    """Geometry, joint limits, mass and rotors of MorphoGear.

    Defaults are the paper's Table I (H, l_F, l_T, joint ranges) and the MorphoGear paper
    (10.4 kg, hexacopter, 13-inch propellers, motors about 0.8 m apart across).

    Attributes
    ----------
    body_height_m:
        H, hip to ground while standing and walking [m] (Table I: 0.31).
    femur_m, tibia_m:
        l_F and l_T [m] (Table I: 0.154, 0.206).
    theta0_range_rad, theta1_range_rad, theta2_range_rad:
        (min, max) joint ranges [rad] (Table I: +-35 deg, -90..0 deg, -90..0 deg).
    mass_kg:
        Total mass [kg].
    hip_radius_m:
        Horizontal distance of each hip (shoulder axis) from the body centre [m]. Not in the
        paper; 0.12 m fits the central frame under the propeller disc.
    limb_azimuth_rad:
        Azimuth of each limb's diagonal in the body frame, in :data:`LIMB_NAMES` order.
    rotor_count:
        Number of rotors (6: hexacopter).
    rotor_arm_m:
        Distance from the body centre to each motor [m]: half of the ~0.8 m across.
    propeller_diameter_m:
        13 inch = 0.3302 m.
    body_radius_m, body_thickness_m:
        The central body as a cylinder for the twin's collision and inertia [m].
    gravity_m_s2:
        Standard gravity.
    walk_step_length_m, walk_substep_time_s:
        The robot's nominal canter gait: sub-step length ``a`` [m] (``<= a_max``) and sub-step
        duration [s] (defaults 0.12 m and 1 s, what the rough MuJoCo model walked stably).
        These two fields are the **one source** of the nominal gait; everything else derives
        from the params it is given: the energy model's walking speed
        (:func:`morphomove.planning.costs.energy_model`), the kinematic plant's sub-step
        duration (:meth:`morphomove.sim.kinematic.KinematicPlantConfig.for_robot`), the twin's
        gait timing (:func:`morphomove.sim.twin.plant.twin_gait`) and the walk follower's
        nominal sub-step (:func:`morphomove.control.base.walk_settings` of a ``controller:``
        section without ``step_length_m``). A scenario's ``controller.step_length_m``, when
        set, is folded into ``walk_step_length_m`` of
        :attr:`morphomove.world.scenario.Scenario.params` (see
        :class:`morphomove.world.schema.ControllerSpec`), so the energy estimate and the walk
        use the same step length. Explicit configs built in code (a ``KinematicPlantConfig``,
        a ``GaitParams``, a ``WalkSettings`` with a number) still take precedence.
    servo_power_w ... battery_usable_fraction:
        The rest of the walk/fly energy and time model (servo and avionics power,
        air density, rotor figure of merit, climb efficiency, drag area, cruise and climb
        speeds, take-off and landing durations, battery). Their meaning, sources and the
        derived powers are documented in :mod:`morphomove.planning.costs`.
    """

    body_height_m: float = 0.31
    femur_m: float = 0.154
    tibia_m: float = 0.206
    theta0_range_rad: tuple[float, float] = (_deg(-35.0), _deg(35.0))
    theta1_range_rad: tuple[float, float] = (_deg(-90.0), 0.0)
    theta2_range_rad: tuple[float, float] = (_deg(-90.0), 0.0)
    mass_kg: float = 10.4
    hip_radius_m: float = 0.12
    limb_azimuth_rad: tuple[float, float, float, float] = field(
        default=(_deg(45.0), _deg(135.0), _deg(225.0), _deg(315.0))
    )
    rotor_count: int = 6
    rotor_arm_m: float = 0.40
    propeller_diameter_m: float = 13 * INCH_M
    body_radius_m: float = 0.15
    body_thickness_m: float = 0.08
    gravity_m_s2: float = 9.81
    # --- energy / time model of walking and flying (morphomove.planning.costs
    # derives every power, speed and fixed cost from these and documents the derivations).
    walk_step_length_m: float = 0.12
    walk_substep_time_s: float = 1.0
    servo_power_w: float = 6.0
    avionics_power_w: float = 15.0
    air_density_kg_m3: float = 1.225
    rotor_figure_of_merit: float = 0.6
    climb_efficiency: float = 0.6
    drag_area_m2: float = 0.15
    fly_speed_m_s: float = 2.0
    climb_speed_m_s: float = 1.0
    takeoff_time_s: float = 4.0
    landing_time_s: float = 4.0
    battery_capacity_ah: float = 8.0
    battery_voltage_v: float = 44.4
    battery_usable_fraction: float = 0.85

    def __post_init__(self) -> None:
        for f in fields(self):  # types first: True is not 1 kg, 6.5 is not a rotor count
            problem = _type_problem(str(f.type), getattr(self, f.name))
            if problem is not None:
                raise ParameterError(problem, f.name)
        positive = (
            "body_height_m",
            "femur_m",
            "tibia_m",
            "mass_kg",
            "hip_radius_m",
            "rotor_arm_m",
            "propeller_diameter_m",
            "body_radius_m",
            "body_thickness_m",
            "gravity_m_s2",
        )
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"must be a positive finite number, got {value!r}", name)
        if self.rotor_count < 3:
            raise ParameterError(f"must be at least 3, got {self.rotor_count}", "rotor_count")
        reach = self.femur_m + self.tibia_m
        if self.body_height_m >= reach:
            raise ParameterError(
                f"body height H = {self.body_height_m} m must be below the stretched limb "
                f"l_F + l_T = {reach:.4f} m "
                "(otherwise a_max = sqrt((l_F+l_T)^2 - H^2) is not real)",
                "body_height_m",
            )
        for name in ("theta0_range_rad", "theta1_range_rad", "theta2_range_rad"):
            value = getattr(self, name)
            try:
                lo, hi = (float(v) for v in value)
                ok = math.isfinite(lo) and math.isfinite(hi) and lo < hi
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ParameterError(
                    f"range must be (min, max) in radians with min < max, got {value!r}", name
                )
        try:
            az_ok = len(self.limb_azimuth_rad) == 4 and all(
                math.isfinite(float(v)) for v in self.limb_azimuth_rad
            )
        except (TypeError, ValueError):
            az_ok = False
        if not az_ok:
            raise ParameterError(
                f"needs exactly four finite azimuths [rad], got {self.limb_azimuth_rad!r}",
                "limb_azimuth_rad",
            )
        for name in _ENERGY_POSITIVE:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f"must be a positive finite number, got {value!r}", name)
        av = self.avionics_power_w
        if not isinstance(av, (int, float)) or not math.isfinite(av) or av < 0:
            raise ParameterError(
                f"must be a non-negative finite number, got {av!r}", "avionics_power_w"
            )
        for name in _ENERGY_FRACTIONS:
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ParameterError(f"must be a fraction in (0, 1], got {value!r}", name)
        if self.walk_step_length_m > self.a_max_m:
            raise ParameterError(
                f"must not exceed a_max = {self.a_max_m:.4f} m, got {self.walk_step_length_m!r}",
                "walk_step_length_m",
            )

    # ----------------------------------------------------------------- derived quantities
    @property
    def a_max_m(self) -> float:
        """Maximum step length, paper eq. (amax): ``sqrt((l_F + l_T)^2 - H^2)`` [m]."""
        return math.sqrt((self.femur_m + self.tibia_m) ** 2 - self.body_height_m**2)

    @property
    def weight_n(self) -> float:
        """Weight m g [N]."""
        return self.mass_kg * self.gravity_m_s2

    @property
    def rotor_disc_area_m2(self) -> float:
        """Total actuator-disc area of all rotors [m^2], for momentum theory."""
        return self.rotor_count * math.pi * (self.propeller_diameter_m / 2.0) ** 2

    @property
    def diagonal_angle_rad(self) -> float:
        """theta of paper eq. (X): the angle between pair 0's diagonal and the body x axis."""
        return self.limb_azimuth_rad[0]

    # ----------------------------------------------------------------- overrides
    def with_overrides(
        self, overrides: Mapping[str, Any], prefix: str = "robot"
    ) -> MorphoGearParams:
        """A copy with some fields replaced (the scenario's ``robot:`` key).

        Unknown names raise :class:`ParameterError` naming ``robot.<name>``; lists are turned
        into tuples; the result is validated like any other instance.
        """
        known = {f.name for f in fields(self)}
        clean: dict[str, Any] = {}
        for key, value in overrides.items():
            if key not in known:
                raise ParameterError(
                    f"unknown robot parameter; known: {', '.join(sorted(known))}", f"{prefix}.{key}"
                )
            clean[key] = tuple(value) if isinstance(value, list) else value
        try:
            return replace(self, **clean)
        except ParameterError as exc:
            raise ParameterError(str(exc).split(": ", 1)[-1], f"{prefix}.{exc.key}") from None


DEFAULT_PARAMS = MorphoGearParams()
"""The paper's robot."""
