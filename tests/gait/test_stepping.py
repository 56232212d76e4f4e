import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.gait.stepping import (
    casadi_rollout_function,
    pair_signs,
    rollout,
    substep_displacement,
)
from morphomove.robot import DEFAULT_PARAMS

THETA = DEFAULT_PARAMS.diagonal_angle_rad
A_MAX = DEFAULT_PARAMS.a_max_m


def _paper_eq_x(xy, a, theta0):
    """Eq. (X) literally: one step of two sub-steps of length a along x."""
    first = np.array([a * math.cos(theta0), a * math.sin(theta0)])
    second = np.array([a * math.cos(theta0), -a * math.sin(theta0)])
    return np.asarray(xy) + first + second


def _paper_eq_y(xy, a, theta0):
    """Eq. (Y) literally: one step of two sub-steps of length a along y."""
    first = np.array([a * math.sin(theta0), a * math.cos(theta0)])
    second = np.array([-a * math.sin(theta0), a * math.cos(theta0)])
    return np.asarray(xy) + first + second


def test_equal_substeps_reproduce_eq_x():
    a = 0.12
    xy = rollout([0.3, -0.2], [a, a], THETA)
    np.testing.assert_allclose(xy[-1], [0.3 + 2 * a * math.cos(THETA), -0.2], atol=1e-12)
    # first sub-step goes along +theta: (a cos, a sin)
    np.testing.assert_allclose(xy[1] - xy[0], [a * math.cos(THETA), a * math.sin(THETA)])


def test_opposite_substeps_reproduce_eq_y():
    a = 0.1
    xy = rollout([0.0, 0.0], [a, -a], THETA)
    np.testing.assert_allclose(xy[-1], [0.0, 2 * a * math.cos(THETA)], atol=1e-12)


@given(st.floats(-A_MAX, A_MAX), st.floats(-5, 5), st.floats(-5, 5))
@settings(max_examples=50)
def test_paper_equations_x_and_y_for_the_x_layout(a, x, y):
    # eq. (X): sub-steps (a, a); eq. (Y): sub-steps (a, -a), which for theta = 45 deg is the
    # paper's (a sin, a cos) + (-a sin, a cos)
    np.testing.assert_allclose(
        rollout([x, y], [a, a], THETA)[-1], _paper_eq_x([x, y], a, THETA), atol=1e-12
    )
    np.testing.assert_allclose(
        rollout([x, y], [a, -a], THETA)[-1], _paper_eq_y([x, y], a, THETA), atol=1e-12
    )


def test_first_pair_and_yaw():
    a = 0.1
    # starting with pair 1 the first sub-step goes along -theta
    xy = rollout([0.0, 0.0], [a], THETA, first_pair=1)
    np.testing.assert_allclose(xy[1], [a * math.cos(THETA), -a * math.sin(THETA)], atol=1e-15)
    # yawed body: the whole step rotates with it
    xy = rollout([0.0, 0.0], [a, a], THETA, yaw=math.pi / 2)
    np.testing.assert_allclose(xy[-1], [0.0, 2 * a * math.cos(THETA)], atol=1e-12)
    np.testing.assert_array_equal(pair_signs(4, 1), [-1, 1, -1, 1])
    dx, dy = substep_displacement(2.0, -1.0, 0.3, 0.1, math.cos, math.sin)
    assert (dx, dy) == pytest.approx((2 * math.cos(-0.2), 2 * math.sin(-0.2)))


def test_unequal_substeps_move_without_turning():
    xy = rollout([0.0, 0.0], [0.1, 0.05], THETA)
    d = xy[-1]
    assert d[0] > 0 and d[1] > 0  # a diagonal direction neither x nor y


@given(
    st.lists(st.floats(-A_MAX, A_MAX), min_size=1, max_size=8),
    st.floats(-math.pi, math.pi),
    st.integers(0, 1),
)
@settings(max_examples=50, deadline=None)
def test_numpy_and_casadi_forms_agree(a, yaw, first_pair):
    f = casadi_rollout_function(len(a), first_pair)
    xy_ca = np.asarray(f([0.5, -1.0], a, THETA, yaw)).T
    xy_np = rollout([0.5, -1.0], a, THETA, yaw, first_pair)[1:]
    np.testing.assert_allclose(xy_ca, xy_np, atol=1e-12)
