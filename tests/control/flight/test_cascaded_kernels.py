"""The compiled cascaded step against the control law written plainly in NumPy (position PID
with its limits, tilt limit, desired attitude from the force and the yaw, SO(3) PD, the
allocation's pseudo-inverse when it fits)."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.control.flight import (
    CascadedFlightController,
    FlightGains,
    FlightState,
    RefPoint,
    RotorLayout,
    VehicleParams,
    allocate,
)
from morphomove.rotations import so3_exp

AZ = np.radians(30.0 + 60.0 * np.arange(6))
ROTORS = RotorLayout(
    xy_m=0.4 * np.column_stack([np.cos(AZ), np.sin(AZ)]),
    spin=np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
    torque_per_thrust_m=0.02,
    thrust_max_n=30.0,
)
VEHICLE = VehicleParams(mass_kg=10.4, inertia_kg_m2=np.array([0.22, 0.22, 0.36]))


GAINS = FlightGains()


def _law(state, ref, yaw, dt, integral, scale):  # type: ignore[no-untyped-def]
    """One step of the law: the new integral, the wrench and the desired rotation."""
    g, veh = GAINS, VEHICLE
    e = ref.position_m - state.position_m
    integral = np.clip(integral + e * dt, -1e3, 1e3)
    ki = np.array([g.ki_xy, g.ki_xy, g.ki_z])
    kp = np.array([g.kp_xy, g.kp_xy, g.kp_z])
    kd = np.array([g.kd_xy, g.kd_xy, g.kd_z])
    i_term = np.clip(ki * integral, -g.integral_limit_m_s2, g.integral_limit_m_s2)
    acc = ref.accel_m_s2 + kp * e + kd * (ref.velocity_m_s - state.velocity_m_s) + i_term
    if np.hypot(*acc[:2]) > g.accel_xy_max_m_s2:
        acc[:2] *= g.accel_xy_max_m_s2 / np.hypot(*acc[:2])
    acc[2] = np.clip(acc[2], -g.accel_down_max_m_s2, g.accel_up_max_m_s2)
    force = veh.mass_kg * (acc + np.array([0.0, 0.0, veh.gravity_m_s2]))
    force[2] = max(force[2], 0.1 * veh.mass_kg * veh.gravity_m_s2)
    max_xy = force[2] * np.tan(g.tilt_max_rad)
    if np.hypot(*force[:2]) > max_xy:
        force[:2] *= max_xy / np.hypot(*force[:2])
    b3 = force / np.linalg.norm(force)
    b2 = np.cross(b3, [np.cos(yaw), np.sin(yaw), 0.0])
    b2 /= np.linalg.norm(b2)
    rd = np.column_stack([np.cross(b2, b3), b2, b3])
    r, w = state.rotation, state.omega_rad_s
    skew = rd.T @ r - r.T @ rd
    e_r = 0.5 * np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    j = VEHICLE.inertia_kg_m2
    wn = np.array([g.att_omega_rp, g.att_omega_rp, g.att_omega_yaw])
    tau = -j * wn**2 * e_r - j * 2 * g.att_zeta * wn * w + np.cross(w, j * w)
    return integral, np.array([force @ r[:, 2] * scale, *tau]), rd


@pytest.mark.parametrize("spread", [0.01, 0.2, 2.0])
def test_step_equals_the_plain_law_and_its_allocation(spread: float) -> None:
    rng = np.random.default_rng(int(spread * 100))
    ctl = CascadedFlightController(VEHICLE, ROTORS)
    integral = np.zeros(3)
    saturated = 0
    for _ in range(300):
        state = FlightState(
            rng.normal(0, spread, 3),
            rng.normal(0, spread, 3),
            so3_exp(rng.normal(0, 0.2 * spread, 3)),
            rng.normal(0, spread, 3),
        )
        ref = RefPoint(rng.normal(0, spread, 3), rng.normal(0, spread, 3), rng.normal(0, 1, 3))
        yaw, scale = float(rng.uniform(-3, 3)), float(rng.choice([1.0, 0.4]))
        out = ctl.step_output(state, ref, yaw, 0.004, thrust_scale=scale)
        integral, wrench, rd = _law(state, ref, yaw, 0.004, integral, scale)
        np.testing.assert_allclose(ctl.integral, integral, rtol=0, atol=1e-15)
        np.testing.assert_allclose(out.wrench, wrench, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out.desired_rotation, rd, rtol=0, atol=1e-14)
        expect = allocate(wrench, ctl.mixer, ROTORS.thrust_max_n)
        np.testing.assert_allclose(out.allocation.thrusts_n, expect.thrusts_n, atol=1e-11)
        assert out.allocation.saturated == expect.saturated
        saturated += expect.saturated
        thrusts = ctl.step(state, ref, yaw, 0.004, thrust_scale=scale, integrate=False)
        np.testing.assert_allclose(thrusts, out.allocation.thrusts_n, atol=1e-11)
    if spread >= 2.0:
        assert saturated > 0  # the saturation branch was exercised
    else:
        assert saturated < 300


def test_integral_is_frozen_when_not_integrating_and_each_step_makes_a_new_array() -> None:
    ctl = CascadedFlightController(VEHICLE, ROTORS)
    state = FlightState(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    ref = RefPoint(np.array([0.1, -0.2, 0.3]), np.zeros(3), np.zeros(3))
    before = ctl.integral
    ctl.step(state, ref, 0.0, 0.01)
    assert ctl.integral is not before and not before.any()
    np.testing.assert_allclose(ctl.integral, [0.001, -0.002, 0.003], rtol=1e-12)
    held = ctl.integral.copy()
    ctl.step(state, ref, 0.0, 0.01, integrate=False)
    np.testing.assert_array_equal(ctl.integral, held)
