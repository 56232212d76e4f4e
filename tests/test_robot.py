import dataclasses
import math

import pytest

from morphomove.errors import ParameterError
from morphomove.planning.costs import energy_model, hover_endurance_s
from morphomove.robot import (
    DEFAULT_PARAMS,
    DIAGONAL_PAIRS,
    LIMB_NAMES,
    PARAM_RANGES,
    MorphoGearParams,
)
from morphomove.sim.twin import model as twin_model


def test_a_max_matches_paper():
    assert DEFAULT_PARAMS.a_max_m == pytest.approx(0.1830, abs=5e-5)
    assert DEFAULT_PARAMS.a_max_m == pytest.approx(math.sqrt(0.36**2 - 0.31**2))


def test_table_one_defaults():
    p = DEFAULT_PARAMS
    assert (p.body_height_m, p.femur_m, p.tibia_m) == (0.31, 0.154, 0.206)
    assert [math.degrees(v) for v in p.theta0_range_rad] == pytest.approx([-35, 35])
    assert [math.degrees(v) for v in p.theta1_range_rad] == pytest.approx([-90, 0])
    assert [math.degrees(v) for v in p.theta2_range_rad] == pytest.approx([-90, 0])
    assert p.diagonal_angle_rad == pytest.approx(math.radians(45))
    assert LIMB_NAMES[0] == "front_left"
    # each pair is two opposite limbs
    for i, j in DIAGONAL_PAIRS:
        d = abs(p.limb_azimuth_rad[i] - p.limb_azimuth_rad[j])
        assert d == pytest.approx(math.pi)


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"body_height_m": 0.36}, "body_height_m"),  # H = l_F + l_T exactly
        ({"body_height_m": 0.5}, "body_height_m"),
        ({"femur_m": -0.1}, "femur_m"),
        ({"tibia_m": 0.0}, "tibia_m"),
        ({"theta1_range_rad": (0.0, 0.0)}, "theta1_range_rad"),
        ({"theta2_range_rad": (0.0, -1.0)}, "theta2_range_rad"),
        ({"theta0_range_rad": (0.0, math.inf)}, "theta0_range_rad"),
        ({"theta1_range_rad": (-1.0, 0.0, 1.0)}, "theta1_range_rad"),
        ({"theta1_range_rad": ("a", "b")}, "theta1_range_rad"),
        ({"limb_azimuth_rad": (0.0, 1.0, 2.0)}, "limb_azimuth_rad"),
        ({"mass_kg": float("nan")}, "mass_kg"),
    ],
)
def test_impossible_geometry_is_an_error(kwargs, key):
    with pytest.raises(ParameterError) as info:
        MorphoGearParams(**kwargs)
    assert info.value.key == key


def test_shorter_body_gives_longer_steps():
    p = MorphoGearParams(body_height_m=0.25)
    assert p.a_max_m == pytest.approx(math.sqrt(0.36**2 - 0.25**2))


def test_overrides_name_the_key():
    assert DEFAULT_PARAMS.with_overrides({"mass_kg": 11.0}).mass_kg == 11.0
    # YAML gives lists: they become tuples, and the result is hashable (used as a cache key)
    p = DEFAULT_PARAMS.with_overrides({"theta1_range_rad": [-1.2, 0.0]})
    assert p.theta1_range_rad == (-1.2, 0.0)
    hash(p)
    with pytest.raises(ParameterError, match=r"robot\.wings"):
        DEFAULT_PARAMS.with_overrides({"wings": 2})
    with pytest.raises(ParameterError, match=r"robot\.body_height_m"):
        DEFAULT_PARAMS.with_overrides({"body_height_m": 1.0})
    with pytest.raises(ParameterError, match=r"robot\.theta2_range_rad"):
        DEFAULT_PARAMS.with_overrides({"theta2_range_rad": [0.0, -1.0]})


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ({"mass_kg": True}, "mass_kg"),  # bool is an int subclass: not 1 kg
        ({"rotor_count": 6.5}, "rotor_count"),
        ({"rotor_count": True}, "rotor_count"),
        ({"theta0_range_rad": ["-0.5", 0.5]}, "theta0_range_rad"),
        ({"theta1_range_rad": [False, 0.0]}, "theta1_range_rad"),
        ({"limb_azimuth_rad": [0.1, 0.2, 0.3]}, "limb_azimuth_rad"),
        ({"avionics_power_w": False}, "avionics_power_w"),
        ({"battery_usable_fraction": True}, "battery_usable_fraction"),
        ({"climb_efficiency": "0.5"}, "climb_efficiency"),
    ],
)
def test_overrides_are_strictly_typed(override, key):
    with pytest.raises(ParameterError, match=rf"robot\.{key}: must"):
        DEFAULT_PARAMS.with_overrides(override)


@pytest.mark.parametrize("name", [f.name for f in dataclasses.fields(MorphoGearParams)])
def test_every_field_has_a_type_check(name):
    """A string or a boolean in any field (the energy fields at the end included) is refused."""
    for bad in ("1.0", True):
        with pytest.raises(ParameterError, match=rf"^{name}: must"):
            dataclasses.replace(DEFAULT_PARAMS, **{name: bad})


def test_integers_are_fine_for_float_fields():
    assert DEFAULT_PARAMS.with_overrides({"mass_kg": 11}).weight_n == pytest.approx(11 * 9.81)


def test_every_field_has_a_physical_range_that_admits_its_default():
    names = [f.name for f in dataclasses.fields(MorphoGearParams)]
    assert sorted(PARAM_RANGES) == sorted(names)
    for name in names:
        rng, value = PARAM_RANGES[name], getattr(DEFAULT_PARAMS, name)
        assert rng.why and rng.low < rng.high
        for v in value if isinstance(value, tuple) else (value,):
            assert rng.problem(v) is None, name


@pytest.mark.parametrize(
    ("name", "value", "words"),
    [
        ("mass_kg", 1e308, "must be between 6 and 100 kg"),
        ("mass_kg", 0.001, "must be between 6 and 100 kg"),
        ("rotor_count", 10**400, "must be between 4 and 12"),
        ("rotor_count", 20000, "must be between 4 and 12"),
        ("rotor_count", 3, "must be between 4 and 12"),
        ("propeller_diameter_m", 1e200, "must be between 0.05 and 2 m"),
        ("walk_substep_time_s", 1e300, "must be between 0.01 and 60 s"),
        ("walk_step_length_m", 1e-300, "must be between 0.001 and 2 m"),
        ("gravity_m_s2", 1e-3, "must be between 1 and 30 m/s^2"),
        ("battery_voltage_v", 1e12, "must be between 1 and 1000 V"),
    ],
)
def test_a_value_outside_its_range_names_the_key_range_and_value(name, value, words):
    with pytest.raises(ParameterError) as info:
        DEFAULT_PARAMS.with_overrides({name: value})
    text = str(info.value)
    assert info.value.key == f"robot.{name}" and text.startswith(f"robot.{name}: {words} (")
    assert len(text) < 200  # a 400-digit integer is shown cut short


def test_an_angle_range_element_outside_minus_pi_to_pi_is_refused():
    with pytest.raises(ParameterError, match=r"robot\.theta1_range_rad: must be between"):
        DEFAULT_PARAMS.with_overrides({"theta1_range_rad": [-1e9, 0.0]})


@pytest.mark.parametrize("degrees", [0.0, 90.0, -45.0, -80.0])
def test_the_diagonal_angle_must_let_the_gait_move_forward(degrees):
    az = [math.radians(degrees + k * 90.0) for k in range(4)]
    with pytest.raises(ParameterError, match="5 to 85 deg"):
        DEFAULT_PARAMS.with_overrides({"limb_azimuth_rad": az})


def _corner(pick: str) -> MorphoGearParams:
    """A robot with every energy-model field at the low or high end of its range (geometry
    kept valid), the worst cases of the derived powers, energies and times."""
    energy = {
        "mass_kg", "rotor_count", "propeller_diameter_m", "gravity_m_s2", "walk_substep_time_s",
        "servo_power_w", "avionics_power_w", "air_density_kg_m3", "rotor_figure_of_merit",
        "climb_efficiency", "drag_area_m2", "fly_speed_m_s", "climb_speed_m_s", "takeoff_time_s",
        "landing_time_s", "battery_capacity_ah", "battery_voltage_v", "battery_usable_fraction",
    }  # fmt: skip
    values = {n: getattr(PARAM_RANGES[n], pick) for n in energy}
    values["walk_step_length_m"] = PARAM_RANGES["walk_step_length_m"].low
    return DEFAULT_PARAMS.with_overrides(values)


@pytest.mark.parametrize("pick", ["low", "high"])
def test_the_energy_model_is_finite_at_the_corners_of_the_ranges(pick):
    model = energy_model(_corner(pick))
    for field in dataclasses.fields(model):
        value = getattr(model, field.name)
        assert math.isfinite(value) and value >= 0, field.name
    assert math.isfinite(hover_endurance_s(model)) and model.walk_speed_m_s > 0


def test_the_twins_mass_budget_leaves_a_base_at_the_lightest_robot_with_most_rotors():
    light = DEFAULT_PARAMS.with_overrides(
        {"mass_kg": PARAM_RANGES["mass_kg"].low, "rotor_count": PARAM_RANGES["rotor_count"].high}
    )
    per_rotor = twin_model.MOTOR_MASS_KG + twin_model.ARM_MASS_KG + twin_model.PROP_DISC_MASS_KG
    assert twin_model.base_mass_kg(light) - light.rotor_count * per_rotor > 0
