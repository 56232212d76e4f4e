"""The energy and time model of walking and flying: :class:`EnergyModel` of a robot.

What a metre of walking and a metre of flying cost in joules and seconds, every number derived
from :class:`~morphomove.robot.MorphoGearParams` (so the scenario's ``robot:`` key overrides
it); :mod:`.costs` prices edges and plans with it.

Walking (canter gait, paper eq. X)
    One sub-step moves the body by ``a`` along a leg diagonal at +-theta to the body x axis;
    two sub-steps give ``(2 a cos theta, 0)`` (eq. X), so the net forward speed is
    ``v_walk = 2 a cos(theta) / (2 t_sub) = a cos(theta) / t_sub``. Defaults: ``a = 0.12 m``,
    ``t_sub = 1 s`` (the sub-step that the rough MuJoCo model walked stably, see the facts page),
    ``theta = 45 deg``: ``v_walk = 0.0849 m/s``. The gait moves the body in any direction without
    turning; the model assumes the robot yaws to walk along its body axis, where the speed is
    highest (along a diagonal it would be ``a / (2 t_sub)``, 29 % slower). ``a`` and ``t_sub``
    are ``walk_step_length_m`` and ``walk_substep_time_s``, the one source of the nominal gait
    that the plants and the walk follower read too (a scenario's ``controller.step_length_m``
    is folded into ``walk_step_length_m`` when set, see
    :class:`morphomove.world.schema.ControllerSpec`).
    Power: 12 joint servos (4 limbs x 3 DOF) at ``servo_power_w`` each on average plus the
    avionics: ``P_walk = 12 * 6 W + 15 W = 87 W`` by default. The 6 W per servo is an
    *assumption* (no measurement is published): the two stance limbs carry the 102 N weight
    (knee torque about 0.5 * 102 N * 0.15 m = 7.6 N m, tens of watts in a loaded hobby-grade
    servo) while the two swinging limbs and the four shoulder servos are nearly idle.
    Walking then costs ``P_walk / v_walk = 1025 J/m`` and ``11.8 s/m``.

Flying (momentum theory)
    Hover thrust ``T = m g = 102.0 N`` over the total rotor disc area
    ``A = 6 * pi * (0.1651 m)^2 = 0.514 m^2`` needs the ideal induced power
    ``T^1.5 / sqrt(2 rho A) = 918 W``; with a figure of merit of 0.6 (typical of small
    fixed-pitch propellers) the shaft power is ``P_hover = 1531 W``. Forward flight adds the
    parasitic power ``0.5 rho (C_D A_f) v^3`` (0.7 W at 2 m/s with ``C_D A_f = 0.15 m^2``); the
    small reduction of induced power at low forward speed (the hover induced velocity is
    ``sqrt(T / (2 rho A)) = 9.0 m/s``, far above the 2 m/s cruise) is ignored, so the estimate
    errs on the high side. ``P_fly = P_hover + P_parasitic + P_avionics = 1547 W``.
    A flight piece with horizontal run ``dh`` and height change ``dz`` takes
    ``t = max(dh / v_fly, |dz| / v_climb)`` (the multirotor climbs while it translates) and
    costs ``P_fly t + m g max(dz, 0) / eta_climb`` (climbing lifts the weight at efficiency
    ``eta_climb = 0.6``; descending recovers nothing). At cruise: ``774 J/m`` and ``0.5 s/m``.
    Take-off (rotor spin-up, legs folded, lift-off) and landing (slow touchdown, legs to the
    standing pose) are fixed costs of ``takeoff_time_s = landing_time_s = 4 s`` at ``P_fly``:
    6.2 kJ each, on top of the vertical climb/descent of the flight piece itself.

Cross-check with the battery (MorphoGear paper: 8000 mAh, about 12 min of flight)
    ``8 Ah * 44.4 V * 0.85 usable = 1.09 MJ`` lasts ``1.09 MJ / 1547 W = 703 s = 11.7 min`` at
    hover, matching the reported ~12 min. The pack voltage is not published: a 6S pack
    (22.2 V) would give only 5.9 min, which no figure of merit <= 1 can stretch to 12 min, so
    the reported endurance implies a 12S pack (or two 6S packs); ``battery_voltage_v`` is that
    inference. :func:`hover_endurance_s` reports the estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from morphomove.robot import MorphoGearParams

__all__ = ["SERVO_COUNT", "EnergyModel", "energy_model", "hover_endurance_s"]

SERVO_COUNT = 12
"""Joint servos that work while walking: 4 limbs x 3 DOF (paper III-B)."""


@dataclass(frozen=True)
class EnergyModel:
    """Derived powers, speeds and fixed costs of walking and flying (module docstring).

    Attributes
    ----------
    walk_speed_m_s : float
        Net canter-gait speed ``a cos(theta) / t_sub`` [m/s].
    walk_power_w : float
        Servos plus avionics while walking [W].
    hover_power_w : float
        Shaft power in hover, ``T^1.5 / sqrt(2 rho A) / FM`` [W].
    fly_power_w : float
        Hover + parasitic at cruise + avionics [W].
    fly_speed_m_s, climb_speed_m_s : float
        Horizontal cruise and vertical speeds [m/s].
    climb_energy_j_per_m : float
        ``m g / eta_climb``: extra energy per metre of climb [J/m].
    takeoff_energy_j, takeoff_time_s, landing_energy_j, landing_time_s : float
        Fixed costs of a mode switch [J], [s].
    battery_energy_j : float
        Usable battery energy [J].
    """

    walk_speed_m_s: float
    walk_power_w: float
    hover_power_w: float
    fly_power_w: float
    fly_speed_m_s: float
    climb_speed_m_s: float
    climb_energy_j_per_m: float
    takeoff_energy_j: float
    takeoff_time_s: float
    landing_energy_j: float
    landing_time_s: float
    battery_energy_j: float

    @property
    def walk_energy_j_per_m(self) -> float:
        """Energy of one metre of walking [J/m]."""
        return self.walk_power_w / self.walk_speed_m_s


def energy_model(params: MorphoGearParams) -> EnergyModel:
    """Derive the :class:`EnergyModel` of a robot (formulas in the module docstring)."""
    theta = params.diagonal_angle_rad
    v_walk = params.walk_step_length_m * math.cos(theta) / params.walk_substep_time_s
    p_walk = SERVO_COUNT * params.servo_power_w + params.avionics_power_w
    thrust = params.weight_n
    ideal = thrust**1.5 / math.sqrt(2.0 * params.air_density_kg_m3 * params.rotor_disc_area_m2)
    p_hover = ideal / params.rotor_figure_of_merit
    p_par = 0.5 * params.air_density_kg_m3 * params.drag_area_m2 * params.fly_speed_m_s**3
    p_fly = p_hover + p_par + params.avionics_power_w
    battery = (
        params.battery_capacity_ah
        * 3600.0
        * params.battery_voltage_v
        * params.battery_usable_fraction
    )
    return EnergyModel(
        walk_speed_m_s=v_walk,
        walk_power_w=p_walk,
        hover_power_w=p_hover,
        fly_power_w=p_fly,
        fly_speed_m_s=params.fly_speed_m_s,
        climb_speed_m_s=params.climb_speed_m_s,
        climb_energy_j_per_m=thrust / params.climb_efficiency,
        takeoff_energy_j=p_fly * params.takeoff_time_s,
        takeoff_time_s=params.takeoff_time_s,
        landing_energy_j=p_fly * params.landing_time_s,
        landing_time_s=params.landing_time_s,
        battery_energy_j=battery,
    )


def hover_endurance_s(model: EnergyModel) -> float:
    """Hover time on the usable battery energy, ``E_battery / P_fly`` [s]."""
    return model.battery_energy_j / model.fly_power_w
