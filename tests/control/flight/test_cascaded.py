"""The cascaded flight controller and its registration."""

import math

import numpy as np
import pytest

from morphomove.control.base import FlightController, make_flight_controller
from morphomove.control.flight import (
    CascadedFlightController,
    FlightState,
    RotorLayout,
    VehicleParams,
    polyline_reference,
)
from morphomove.errors import ScenarioError

T_MAX = 30.0
AZ = np.radians(30.0 + 60.0 * np.arange(6))
ROTORS = RotorLayout(
    xy_m=0.4 * np.column_stack([np.cos(AZ), np.sin(AZ)]),
    spin=np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
    torque_per_thrust_m=0.02,
    thrust_max_n=T_MAX,
)
VEHICLE = VehicleParams(mass_kg=10.4, inertia_kg_m2=np.array([0.22, 0.22, 0.36]))


def test_cascaded_is_registered_and_implements_the_role():
    ctl = make_flight_controller("cascaded", VEHICLE, ROTORS)
    assert isinstance(ctl, CascadedFlightController) and isinstance(ctl, FlightController)
    with pytest.raises(ScenarioError) as exc:
        make_flight_controller("nope", VEHICLE, ROTORS)
    assert exc.value.key == "controller.flight"


def test_controller_hover_balances_weight_and_corrects_an_offset():
    veh = VehicleParams(mass_kg=10.4, inertia_kg_m2=np.array([0.22, 0.22, 0.36]))
    ctl = CascadedFlightController(veh, ROTORS)
    level = FlightState(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    ref = polyline_reference(np.zeros((2, 3))).at(0.0)
    out = ctl.step_output(level, ref, 0.0, 0.004)
    np.testing.assert_array_equal(ctl.step(level, ref, 0.0, 0.004), out.allocation.thrusts_n)
    assert math.isclose(out.allocation.thrusts_n.sum(), 10.4 * 9.81, rel_tol=1e-9)
    np.testing.assert_allclose(out.wrench[1:], 0.0, atol=1e-12)
    # body displaced to -x: the controller tilts the thrust towards +x (positive pitch torque)
    shifted = FlightState(np.array([-0.5, 0.0, 0.0]), np.zeros(3), np.eye(3), np.zeros(3))
    out = ctl.step_output(shifted, ref, 0.0, 0.004)
    assert out.desired_rotation[0, 2] > 0.0
    assert out.wrench[2] > 0.0


def test_cross_product_is_numpys_to_the_last_bit():
    from morphomove.rotations import cross3

    rng = np.random.default_rng(3)
    for _ in range(200):
        a, b = rng.normal(size=3) * 10.0 ** rng.integers(-3, 3), rng.normal(size=3)
        assert np.array_equal(cross3(a, b), np.cross(a, b))
