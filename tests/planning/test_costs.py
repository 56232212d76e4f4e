"""Energy / time model: derived values, overrides, plan estimates and bad robot values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove.errors import ParameterError, ScenarioError
from morphomove.planning.costs import (
    edge_costs,
    energy_model,
    estimate_plan,
    hover_endurance_s,
    objective_weights,
)
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.scenario import parse_scenario


def _scenario(**extra: object) -> dict:
    d: dict = {
        "world": {"size_m": [2.0, 2.0, 1.0], "resolution_m": 0.1},
        "start": [0.5, 0.5, 0.0],
        "goal": [1.5, 1.5, 0.0],
    }
    d.update(extra)
    return d


def test_hover_power_from_momentum_theory() -> None:
    p = DEFAULT_PARAMS
    m = energy_model(p)
    thrust = p.mass_kg * p.gravity_m_s2
    area = 6 * math.pi * (13 * 0.0254 / 2) ** 2
    ideal = thrust**1.5 / math.sqrt(2 * 1.225 * area)
    assert m.hover_power_w == pytest.approx(ideal / 0.6)
    assert 1400 < m.hover_power_w < 1700


def test_endurance_matches_morphogear_flight_time() -> None:
    # MorphoGear: 8000 mAh, about 12 minutes of flight.
    minutes = hover_endurance_s(energy_model(DEFAULT_PARAMS)) / 60
    assert 10.0 < minutes < 14.0


def test_walk_speed_is_eq_x() -> None:
    p = DEFAULT_PARAMS
    m = energy_model(p)
    # two sub-steps of length a give 2 a cos(theta) (eq. X) in 2 t_sub
    expected = 2 * p.walk_step_length_m * math.cos(math.radians(45)) / (2 * p.walk_substep_time_s)
    assert m.walk_speed_m_s == pytest.approx(expected)
    assert m.walk_power_w == pytest.approx(12 * p.servo_power_w + p.avionics_power_w)


def test_heavier_robot_needs_more_hover_power() -> None:
    base = energy_model(DEFAULT_PARAMS).hover_power_w
    heavy = energy_model(MorphoGearParams(mass_kg=2 * DEFAULT_PARAMS.mass_kg)).hover_power_w
    assert heavy == pytest.approx(base * 2**1.5)


def test_scenario_robot_key_overrides_model() -> None:
    sc = parse_scenario(_scenario(robot={"servo_power_w": 10.0, "fly_speed_m_s": 3.0}))
    m = energy_model(sc.params)
    assert m.walk_power_w == pytest.approx(12 * 10.0 + 15.0)
    assert m.fly_speed_m_s == 3.0


def test_scenario_gait_timing_and_step_length_reach_the_model() -> None:
    base = energy_model(parse_scenario(_scenario()).params)
    slow = energy_model(parse_scenario(_scenario(robot={"walk_substep_time_s": 2.0})).params)
    assert base.walk_speed_m_s == pytest.approx(0.12 * math.cos(math.radians(45)) / 1.0)
    assert slow.walk_speed_m_s == pytest.approx(base.walk_speed_m_s / 2)
    assert slow.walk_energy_j_per_m == pytest.approx(2 * base.walk_energy_j_per_m)
    # controller.step_length_m is the same number as robot.walk_step_length_m: the estimate
    # walks with the step the follower walks with
    short = parse_scenario(_scenario(controller={"step_length_m": 0.08}))
    assert short.params.walk_step_length_m == 0.08
    assert energy_model(short.params).walk_speed_m_s == pytest.approx(
        base.walk_speed_m_s * 0.08 / 0.12
    )


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("servo_power_w", -1.0),
        ("rotor_figure_of_merit", 1.5),
        ("climb_efficiency", 0.0),
        ("walk_step_length_m", 0.5),
        ("avionics_power_w", -2.0),
        ("battery_voltage_v", 0.0),
    ],
)
def test_bad_energy_values_name_the_key(key: str, value: float) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(_scenario(robot={key: value}))
    assert info.value.key == f"robot.{key}"
    assert info.value.exit_code == 2
    with pytest.raises(ParameterError):
        MorphoGearParams(**{key: value})


def test_objective_weights_reject_unknown() -> None:
    assert objective_weights("energy").energy == 1.0
    with pytest.raises(ValueError, match="objective"):
        objective_weights("paper")


def test_estimate_walk_fly_walk_plan() -> None:
    m = energy_model(DEFAULT_PARAMS)
    walk1 = Segment(Mode.WALK, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    fly = Segment(
        Mode.FLY, np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [3.0, 0.0, 1.0], [3.0, 0.0, 0.0]])
    )
    walk2 = Segment(Mode.WALK, np.array([[3.0, 0.0, 0.0], [3.0, 2.0, 0.0]]))
    plan = Plan((walk1, fly, walk2), 0, 0.0)
    cost = estimate_plan(plan, DEFAULT_PARAMS)
    t_fly = 1.0 / m.climb_speed_m_s + 2.0 / m.fly_speed_m_s + 1.0 / m.climb_speed_m_s
    e_fly = m.fly_power_w * t_fly + m.climb_energy_j_per_m * 1.0
    walk_m = 3.0
    assert cost.takeoffs == 1 and cost.landings == 1
    assert cost.walk_m == pytest.approx(walk_m) and cost.fly_m == pytest.approx(4.0)
    assert cost.time_s == pytest.approx(
        walk_m / m.walk_speed_m_s + t_fly + m.takeoff_time_s + m.landing_time_s
    )
    assert cost.energy_j == pytest.approx(
        walk_m * m.walk_energy_j_per_m + e_fly + m.takeoff_energy_j + m.landing_energy_j
    )


def test_diagonal_climb_is_not_dearer_than_separate_moves() -> None:
    # t = max(dh / v, dz / v_z): climbing while translating saves time (subadditive cost).
    diag = Plan((Segment(Mode.FLY, np.array([[0.0, 0, 1], [2.0, 0, 2]])),), 0, 0.0)
    split = Plan((Segment(Mode.FLY, np.array([[0.0, 0, 1], [2.0, 0, 1], [2.0, 0, 2]])),), 0, 0.0)
    a = estimate_plan(diag, DEFAULT_PARAMS)
    b = estimate_plan(split, DEFAULT_PARAMS)
    assert a.time_s < b.time_s and a.energy_j < b.energy_j


@pytest.mark.parametrize("objective", ["energy", "time", "distance"])
def test_heuristic_rate_is_a_lower_bound(objective: str) -> None:
    m = energy_model(DEFAULT_PARAMS)
    c = edge_costs(m, objective)
    rng = np.random.default_rng(3)
    for _ in range(200):
        dh, dz = rng.uniform(0, 2), rng.uniform(-2, 2)
        t = max(dh / c.fly_speed_m_s, abs(dz) / c.climb_speed_m_s)
        fly = c.fly_time_coef * t + c.climb_per_m * max(dz, 0) + c.length_coef * math.hypot(dh, dz)
        assert fly >= c.heuristic_per_m * math.hypot(dh, dz) - 1e-9
    assert c.walk_per_m >= c.heuristic_per_m
