"""Rotor allocation: pseudo-inverse, prioritised saturation."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from morphomove.control.flight.allocation import RotorLayout, allocate, mixer_matrix

T_MAX = 30.0
AZ = np.radians(30.0 + 60.0 * np.arange(6))
ROTORS = RotorLayout(
    xy_m=0.4 * np.column_stack([np.cos(AZ), np.sin(AZ)]),
    spin=np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]),
    torque_per_thrust_m=0.02,
    thrust_max_n=T_MAX,
)
B = mixer_matrix(ROTORS)


def test_mixer_rows_are_thrust_and_torques():
    u = np.zeros(6)
    u[0] = 10.0  # rotor 0 at 30 deg, counter-clockwise
    w = B @ u
    x, y = ROTORS.xy_m[0]
    np.testing.assert_allclose(w, [10.0, 10.0 * y, -10.0 * x, -0.2])


@settings(max_examples=100, deadline=None)
@given(st.floats(20.0, 150.0), st.floats(-8.0, 8.0), st.floats(-8.0, 8.0), st.floats(-1.0, 1.0))
def test_pseudo_inverse_reproduces_a_feasible_wrench_exactly(fz, tx, ty, tz):
    w = np.array([fz, tx, ty, tz])
    u = np.linalg.pinv(B) @ w
    assume(np.all(u >= 0.0) and np.all(u <= T_MAX))  # feasible for the pseudo-inverse
    a = allocate(w, B, T_MAX)
    np.testing.assert_allclose(a.thrusts_n, u, atol=1e-12)
    np.testing.assert_allclose(a.wrench, w, atol=1e-9)
    assert not a.saturated
    assert a.rp_scale == 1.0 and a.yaw_scale == 1.0


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-50.0, 250.0),
    st.floats(-40.0, 40.0),
    st.floats(-40.0, 40.0),
    st.floats(-10.0, 10.0),
)
def test_saturation_keeps_thrusts_in_range(fz, tx, ty, tz):
    a = allocate([fz, tx, ty, tz], B, T_MAX)
    assert np.all(a.thrusts_n >= 0.0) and np.all(a.thrusts_n <= T_MAX)
    np.testing.assert_allclose(B @ a.thrusts_n, a.wrench, atol=1e-9)


def test_saturation_sacrifices_yaw_before_thrust_and_roll_pitch():
    hover = 102.0
    w = np.array([hover, 3.0, -2.0, 20.0])  # far too much yaw torque
    a = allocate(w, B, T_MAX)
    assert a.saturated
    np.testing.assert_allclose(a.wrench[:3], w[:3], atol=1e-9)  # thrust and roll/pitch kept
    assert 0.0 <= a.yaw_scale < 1.0
    assert abs(a.wrench[3]) < abs(w[3])


def test_collective_thrust_is_clipped_to_the_rotor_limit():
    a = allocate([1000.0, 0.0, 0.0, 0.0], B, T_MAX)
    np.testing.assert_allclose(a.thrusts_n, T_MAX)
