import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.control.base import WalkController, make_walk_controller, walk_settings
from morphomove.control.commands import BodyPose
from morphomove.control.open_loop import OpenLoopWalker, nominal_cycle, nominal_substeps
from morphomove.control.reference import make_path
from morphomove.gait.stepping import rollout
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.schema import ControllerSpec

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


def test_walker_emits_its_plan_then_none():
    walker = make_walk_controller("open-loop", DEFAULT_PARAMS, walk_settings_default().mpc)
    assert isinstance(walker, OpenLoopWalker) and isinstance(walker, WalkController)
    assert not walker.closed_loop
    path = make_path([[0, 0], [0.5, 0]])
    pose = BodyPose(0.0, 0.0, 0.0, 0.0, 0.0)
    settings = walk_settings_default()
    walker.start(path, pose, settings)
    plan = nominal_substeps(
        path,
        [0, 0],
        0.0,
        THETA,
        settings.step_length_m,
        A_MAX,
        taper_m=settings.taper_m,
        min_frac=settings.min_frac,
        max_cycles=settings.cycle_budget(path.length_m),
    )
    np.testing.assert_array_equal(walker.plan_m, plan)
    far = BodyPose(1.0, 5.0, 5.0, 0.0, 1.0)  # the pose is ignored
    cmds = [walker.command(far, 0.0) for _ in range(len(plan))]
    np.testing.assert_array_equal([c.substeps_m for c in cmds], plan)
    assert [c.final for c in cmds] == [False] * (len(plan) - 1) + [True]
    assert [c.next_substep_m for c in cmds[:-1]] == [float(r[0]) for r in plan[1:]]
    assert walker.done and walker.command(far, 0.0) is None and walker.solve_times_s == []


def walk_settings_default():
    return walk_settings(ControllerSpec(), DEFAULT_PARAMS)


def test_closed_loop_plan_walks_the_loop():
    square = make_path([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    plan = nominal_substeps(square, [0, 0], 0.0, THETA, 0.12, A_MAX)
    xy = rollout([0, 0], plan.reshape(-1), THETA)
    assert len(plan) > 10 and xy[:, 0].max() > 0.99
    np.testing.assert_allclose(xy[-1], [0, 0], atol=1e-9)
