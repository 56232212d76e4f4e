"""MorphoGear's physical parameters (paper Table I and the MorphoGear AIM-2023 paper).

:class:`MorphoGearParams` is frozen and validated on construction: a value outside its
physical range (:data:`PARAM_RANGES`, e.g. 6 to 100 kg, 4 to 12 rotors) or impossible geometry
(a body height at or beyond the fully stretched limb, empty joint ranges, a diagonal that does
not move the gait forward) raises :class:`~morphomove.errors.ParameterError` naming the field
instead of producing NaNs or infinities downstream.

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
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, NamedTuple

from morphomove.errors import ParameterError

LIMB_NAMES: tuple[str, str, str, str] = ("front_left", "rear_left", "rear_right", "front_right")
"""Limb order used by every per-limb array in the package."""

DIAGONAL_PAIRS: tuple[tuple[int, int], tuple[int, int]] = ((0, 2), (3, 1))
"""Limb indices of diagonal pair 0 (FL + RR, +45 deg) and pair 1 (FR + RL, -45 deg)."""

INCH_M = 0.0254


def _deg(value: float) -> float:
    return math.radians(value)


class ParamRange(NamedTuple):
    """The physical range ``[low, high]`` of a number (each element of a tuple), its unit and
    why the range is what it is."""

    low: float
    high: float
    unit: str
    why: str

    def problem(self, value: float) -> str | None:
        """Why ``value`` lies outside the range, or None when it lies inside."""
        if self.low <= value <= self.high:
            return None
        unit = f" {self.unit}" if self.unit else ""
        return (
            f"must be between {self.low:g} and {self.high:g}{unit} ({self.why}), "
            f"got {_number(value)}"
        )


_LIMB_M = ParamRange(0.01, 2.0, "m", "legs and frame of a 10 kg class robot")
_ANGLE_RAD = ParamRange(-math.pi, math.pi, "rad", "a joint limit is an angle")
_FRACTION = ParamRange(0.01, 1.0, "", "an efficiency: above 0 and at most 1")
_DURATION_S = ParamRange(0.1, 600.0, "s", "a manoeuvre of the robot: 0.1 s to 10 min")

PARAM_RANGES: dict[str, ParamRange] = {
    "body_height_m": _LIMB_M,
    "femur_m": _LIMB_M,
    "tibia_m": _LIMB_M,
    "theta0_range_rad": _ANGLE_RAD,
    "theta1_range_rad": _ANGLE_RAD,
    "theta2_range_rad": _ANGLE_RAD,
    "mass_kg": ParamRange(6.0, 100.0, "kg", "a 10 kg class multirotor; legs and 12 rotors: 5.8 kg"),
    "hip_radius_m": _LIMB_M,
    "limb_azimuth_rad": ParamRange(-2 * math.pi, 2 * math.pi, "rad", "one turn either way"),
    "rotor_count": ParamRange(4, 12, "", "quadcopter to dodecacopter"),
    "rotor_arm_m": ParamRange(0.05, 5.0, "m", "motor distance of a 10 kg class frame"),
    "propeller_diameter_m": ParamRange(0.05, 2.0, "m", "2 to 80 inch; MorphoGear has 13 inch"),
    "body_radius_m": _LIMB_M,
    "body_thickness_m": _LIMB_M,
    "gravity_m_s2": ParamRange(1.0, 30.0, "m/s^2", "the Moon (1.6) to Jupiter (24.8)"),
    "walk_step_length_m": ParamRange(0.001, 2.0, "m", "1 mm up; at most a_max, checked apart"),
    "walk_substep_time_s": ParamRange(0.01, 60.0, "s", "a servo move: 10 ms to a minute"),
    "servo_power_w": ParamRange(0.01, 1000.0, "W", "one joint servo: 10 mW to 1 kW"),
    "avionics_power_w": ParamRange(0.0, 1000.0, "W", "computers and sensors: none to 1 kW"),
    "air_density_kg_m3": ParamRange(0.01, 10.0, "kg/m^3", "Mars (0.02) up; sea level 1.225"),
    "rotor_figure_of_merit": _FRACTION,
    "climb_efficiency": _FRACTION,
    "drag_area_m2": ParamRange(0.001, 10.0, "m^2", "frontal area of a 10 kg class robot"),
    "fly_speed_m_s": ParamRange(0.1, 50.0, "m/s", "multirotor cruise speeds"),
    "climb_speed_m_s": ParamRange(0.1, 20.0, "m/s", "multirotor climb speeds"),
    "takeoff_time_s": _DURATION_S,
    "landing_time_s": _DURATION_S,
    "battery_capacity_ah": ParamRange(0.1, 1000.0, "Ah", "a drone battery"),
    "battery_voltage_v": ParamRange(1.0, 1000.0, "V", "one cell (3.7 V) to a 1 kV pack"),
    "battery_usable_fraction": _FRACTION,
}
"""The physical range of every :class:`MorphoGearParams` field (a test checks that each field
has one), enforced on construction: a ``robot:`` override outside its range is an error naming
the key. Within them every derived power, energy and time of the energy model
(:func:`morphomove.planning.costs.energy_model`) is finite, and the MuJoCo twin's mass budget
(legs 2.9 kg, up to 12 motors and arms 2.9 kg) leaves a base (``mass_kg >= 6``)."""

DIAGONAL_ANGLE_RANGE_RAD = (math.radians(5.0), math.radians(85.0))
"""Range of theta, the azimuth of pair 0's diagonal (paper eq. X, the first of
``limb_azimuth_rad``): the gait's net forward speed ``2 a cos(theta)`` per cycle and its
sideways sub-step ``a sin(theta)`` are both positive only strictly between 0 and 90 deg (45 deg
on MorphoGear)."""

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = _SHORT.maxlong = 24
"""Offending values in messages, cut short (an override may be a huge string or integer)."""


def _number(value: float) -> str:
    """``value`` for a message, short even for an integer of hundreds of digits."""
    return f"{value:g}" if isinstance(value, float) else _SHORT.repr(value)


def _range_problem(name: str, value: Any) -> str | None:
    """Why ``value`` (a number, or a tuple of them) lies outside ``PARAM_RANGES[name]``."""
    for v in value if isinstance(value, tuple) else (value,):
        problem = PARAM_RANGES[name].problem(v)
        if problem is not None:
            return problem
    return None


def _is_number(value: Any) -> bool:
    """A real int or float (``bool`` is an ``int`` subclass in Python: refused) that is finite
    (an int always is; ``math.isfinite`` would overflow on one of hundreds of digits)."""
    if isinstance(value, bool):
        return False
    return isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))


def _type_problem(annotation: str, value: Any) -> str | None:
    """Why ``value`` does not fit a field annotated ``annotation``, or ``None`` when it does.

    Handles every annotation used by :class:`MorphoGearParams` (``float``, ``int``,
    ``tuple[float, ...]`` of a fixed length); any other annotation raises ``TypeError`` so a new
    field cannot slip through unchecked.
    """
    if annotation == "float":
        return None if _is_number(value) else f"must be a finite number, got {_SHORT.repr(value)}"
    if annotation == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
        return None if ok else f"must be an integer, got {_SHORT.repr(value)}"
    if annotation.startswith("tuple[") and set(annotation[6:-1].split(", ")) == {"float"}:
        n = len(annotation[6:-1].split(", "))
        if not isinstance(value, tuple) or len(value) != n:
            return f"must be a list of {n} numbers, got {_SHORT.repr(value)}"
        bad = [v for v in value if not _is_number(v)]
        if bad:
            return f"must hold finite numbers only, got {_SHORT.repr(bad[0])} in {value!r}"
        return None
    raise TypeError(f"no type check for annotation {annotation!r}")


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
        for f in fields(self):  # then the physical ranges (PARAM_RANGES)
            problem = _range_problem(f.name, getattr(self, f.name))
            if problem is not None:
                raise ParameterError(problem, f.name)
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
        low, high = DIAGONAL_ANGLE_RANGE_RAD
        if not low <= self.limb_azimuth_rad[0] <= high:
            raise ParameterError(
                f"the first azimuth (pair 0's diagonal, theta of paper eq. X) must be between "
                f"{low:.4f} and {high:.4f} rad (5 to 85 deg) so that the canter gait moves "
                f"forward, got {_number(self.limb_azimuth_rad[0])}",
                "limb_azimuth_rad",
            )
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
