import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.control.open_loop import OpenLoopController, nominal_cycle, nominal_substeps
from morphomove.control.reference import make_path
from morphomove.gait.stepping import rollout
from morphomove.robot import DEFAULT_PARAMS

THETA = DEFAULT_PARAMS.diagonal_angle_rad
A_MAX = DEFAULT_PARAMS.a_max_m


@settings(max_examples=100)
@given(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-math.pi, math.pi))
def test_nominal_cycle_moves_by_the_requested_displacement(dx, dy, yaw):
    a = nominal_cycle([dx, dy], yaw, THETA)
    np.testing.assert_allclose(rollout([0, 0], a, THETA, yaw)[-1], [dx, dy], atol=1e-12)


def test_straight_line_plan_is_nominal_then_shorter_and_ends_at_the_goal():
    path = make_path([[0, 0], [3.6, 0]])
    plan = nominal_substeps(path, [0, 0], 0.0, THETA, 0.12, A_MAX, taper_m=0.34)
    np.testing.assert_allclose(plan[0], [0.12, 0.12])
    np.testing.assert_allclose(plan[:, 0], plan[:, 1])  # equal pairs: no lateral motion
    assert plan[-1, 0] < 0.12  # the taper shortens the last steps
    xy = rollout([0, 0], plan.reshape(-1), THETA)
    np.testing.assert_allclose(xy[-1], [3.6, 0.0], atol=1e-9)
    np.testing.assert_allclose(xy[::2, 1], 0.0, atol=1e-12)  # cycle ends on the line


def test_plan_follows_corners_and_stays_within_bounds():
    path = make_path([[0, 0], [1, 0], [1, 1], [0, 1.5]])
    plan = nominal_substeps(path, [0, 0], 0.4, THETA, 0.12, A_MAX)
    assert np.all(np.abs(plan) <= A_MAX)
    xy = rollout([0, 0], plan.reshape(-1), THETA, 0.4)
    np.testing.assert_allclose(xy[-1], [0, 1.5], atol=1e-9)


def test_controller_emits_rows_then_none():
    c = OpenLoopController(np.array([[0.1, 0.1], [0.05, 0.05]]))
    assert c.next_cycle() is not None and c.next_cycle() is not None
    assert c.done and c.next_cycle() is None


def test_closed_loop_plan_walks_the_loop():
    square = make_path([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    plan = nominal_substeps(square, [0, 0], 0.0, THETA, 0.12, A_MAX)
    xy = rollout([0, 0], plan.reshape(-1), THETA)
    assert len(plan) > 10 and xy[:, 0].max() > 0.99
    np.testing.assert_allclose(xy[-1], [0, 0], atol=1e-9)
