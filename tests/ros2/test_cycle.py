"""The follower's decisions, without ROS: 8 x 200 int8 cycles in the executor's order, angles
rounded to the nearest degree, the corner switch, ``initial`` at the end, N = 5 beside N = 3."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from morphomove.control.commands import BodyPose
from morphomove.errors import ParameterError
from morphomove.ros2.cycle import TRAJECTORY_SIZE, FollowerCycle, cycle_samples
from morphomove.ros2.follower_setup import follower_settings, make_follower_cycle
from morphomove.ros2.joints import THETA_LIMBS, unpack_theta
from morphomove.ros2.marker_frame import MarkerFrame, pose_from_transform
from morphomove.sim.twin.command_path import DEFAULT_EXECUTOR
from morphomove.sim.twin.walk import walk_schedule
from morphomove.world.scenario import load_scenario

LINE = [(0.0, 0.0, 0.0), (3.6, 0.0, 0.0)]


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("paper-barrier")


def _pose(x: float, y: float = 0.0, yaw: float = 0.0) -> BodyPose:
    return BodyPose(0.0, x, y, 0.3, yaw)


def _walking(cycle: FollowerCycle, x: float = 0.0) -> None:
    """Start on the line at ``x`` and take the lead-in cycle."""
    cycle.start(LINE, _pose(x))
    assert cycle.decide(_pose(x)).lead_in


def test_a_cycle_is_8_by_200_int8_in_the_executors_order(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    _walking(cycle)
    d = cycle.decide(_pose(0.0))
    assert d.kind == "cycle" and not d.lead_in
    assert d.theta.dtype == np.int8 and d.theta.shape == (8 * TRAJECTORY_SIZE,)
    blocks = d.theta.reshape(8, TRAJECTORY_SIZE)
    for b, limb in enumerate(THETA_LIMBS):  # t1_FR, t2_FR, t1_BR, t2_BR, t1_BL, ...
        np.testing.assert_array_equal(blocks[2 * b], d.samples_deg[:, limb, 1])
        np.testing.assert_array_equal(blocks[2 * b + 1], d.samples_deg[:, limb, 2])
    assert THETA_LIMBS == (3, 2, 1, 0)  # FR, BR, BL, FL in the package's limb order
    np.testing.assert_array_equal(unpack_theta(d.theta)[..., 1:], d.samples_deg[..., 1:])
    assert np.all(d.samples_deg[..., 0] == 0)  # hip yaw held at 0
    assert d.time_scale == pytest.approx(1.0)


def test_samples_are_the_schedule_every_10_ms_rounded_to_the_nearest_degree(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    _walking(cycle)
    start = cycle.gait_state
    d = cycle.decide(_pose(0.0))
    assert d.command is not None
    sched = walk_schedule(replace(d.command, final=False), start, cycle.params, cycle.gait)
    assert sched.duration_s == pytest.approx(2.0)  # two 1 s sub-steps = 200 x 10 ms
    t = sched.times_s[0] + 0.01 * np.arange(1, TRAJECTORY_SIZE + 1)
    deg = np.degrees(sched.at(t))
    lim = DEFAULT_EXECUTOR.limits_deg
    rounded = np.clip(np.round(deg), lim[:, 0], lim[:, 1])
    np.testing.assert_array_equal(d.samples_deg[..., 1:], rounded[..., 1:])
    truncated = np.clip(np.trunc(deg), lim[:, 0], lim[:, 1])
    assert np.any(d.samples_deg[..., 1:] != truncated[..., 1:])  # not the authors' truncation


def test_cycles_join_up_and_the_lead_in_moves_no_body(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    cycle.start(LINE, _pose(0.0))
    first = cycle.decide(_pose(0.0))
    second = cycle.decide(_pose(0.0))
    assert first.lead_in and not second.lead_in
    assert first.command is not None and first.command.first_pair == 0
    # the lead-in: the legs stand for the first half, then pair 0 (FL + RR) swings alone
    assert np.all(first.samples_deg[:99] == first.samples_deg[0])
    moved = np.any(first.samples_deg != first.samples_deg[0], axis=(0, 2))
    assert moved.tolist() == [True, False, True, False]
    # the next cycle starts where the last one ended: no jump beyond a few degrees
    jump = np.abs(second.samples_deg[0].astype(int) - first.samples_deg[-1].astype(int))
    assert jump.max() <= 3
    assert np.abs(np.diff(second.samples_deg.astype(int), axis=0)).max() <= 5


def test_the_corner_switch_counts_corners_within_its_distance(scenario):
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    cycle.start(corners, _pose(0.0))
    assert cycle.decide(_pose(0.0)).corner_index == 1  # the start corner is reached at once
    assert cycle.decide(_pose(0.3, 0.0)).corner_index == 1
    assert cycle.decide(_pose(0.6, 0.0)).corner_index == 1
    assert cycle.decide(_pose(0.8, 0.0)).corner_index == 1  # 20 cm from corner 1
    assert cycle.decide(_pose(0.86, 0.0)).corner_index == 2  # 14 cm from it
    wide = make_follower_cycle(scenario, follower_settings(scenario, corner_switch_m=0.3))
    wide.start(corners, _pose(0.0))
    for x in (0.0, 0.3, 0.6):
        wide.decide(_pose(x))
    assert wide.decide(_pose(0.75, 0.0)).corner_index == 2


def test_initial_once_the_last_corner_is_within_15_cm_then_nothing(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    _walking(cycle)
    assert cycle.decide(_pose(3.4, 0.02)).kind == "cycle"  # 20 cm short
    d = cycle.decide(_pose(3.47, 0.02))
    assert d.kind == "initial" and d.theta.size == 0
    assert cycle.gait_state is None and not cycle.active
    assert cycle.decide(_pose(3.47, 0.02)).kind == "idle"
    cycle.start(LINE, _pose(0.0))  # a new walk starts standing: the lead-in again
    assert cycle.decide(_pose(0.0)).lead_in


def test_horizon_5_against_3(scenario):
    d = {}
    for n in (3, 5):
        cycle = make_follower_cycle(scenario, follower_settings(scenario, horizon=n))
        assert cycle.walker.mpc.horizon == n  # type: ignore[attr-defined]
        _walking(cycle)
        d[n] = cycle.decide(_pose(0.0, 0.05))
        assert d[n].theta.shape == (1600,)
    # N = 3 penalises cycle ends only up to stage 2: its third sub-step is no prediction;
    # N = 5 predicts the next cycle's first sub-step, where the last swing lands
    assert d[3].command is not None and d[3].command.next_substep_m is None
    assert d[5].command is not None and d[5].command.next_substep_m is not None
    assert not np.array_equal(d[3].samples_deg, d[5].samples_deg)


def test_the_bound_fraction_bounds_the_substeps(scenario):
    s = follower_settings(scenario, bound_fraction=0.85)
    assert s.walk.mpc.bound_m == pytest.approx(0.85 * scenario.params.a_max_m)
    default = follower_settings(scenario)
    assert default.walk.mpc.bound_m == follower_settings(scenario).walk.mpc.bound_m
    tight = make_follower_cycle(scenario, follower_settings(scenario, bound_fraction=0.7))
    _walking(tight)
    d = tight.decide(_pose(0.0, 0.4))  # far off the line: the bound is active
    assert d.command is not None
    assert np.max(np.abs(d.command.substeps_m)) <= 0.7 * scenario.params.a_max_m + 1e-9
    for bad in (0.0, 1.5, math.nan, 0.1):  # 0.1 a_max is below the nominal sub-step
        with pytest.raises(ParameterError, match="bound-fraction"):
            follower_settings(scenario, bound_fraction=bad)
    with pytest.raises(ParameterError, match="corner-switch-m"):
        follower_settings(scenario, corner_switch_m=0.0)


def test_no_corner_points_or_non_finite_ones_are_refused(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    for bad in ([], [(0.0, math.nan)]):
        with pytest.raises(ValueError, match="corner points"):
            cycle.start(bad, _pose(0.0))
    assert not cycle.active and cycle.decide(_pose(0.0)).kind == "idle"


def test_a_longer_schedule_is_played_faster_on_the_200_samples(scenario):
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    _walking(cycle)
    start = cycle.gait_state
    d = cycle.decide(_pose(0.0))
    assert d.command is not None
    slow = replace(cycle.gait, substep_s=1.5)
    sched = walk_schedule(replace(d.command, final=False), start, cycle.params, slow)
    samples, scale = cycle_samples(sched, TRAJECTORY_SIZE)
    assert samples.shape == (TRAJECTORY_SIZE, 4, 3) and scale == pytest.approx(1.5)


def test_the_marker_frame_reads_the_yaw():
    half = math.radians(30.0) / 2
    rot = (0.0, 0.0, math.sin(half), math.cos(half))  # ROS order x, y, z, w
    pose = pose_from_transform(1.5, (1.0, 2.0, 0.3), rot, MarkerFrame())
    assert (pose.t_s, pose.x_m, pose.y_m) == (1.5, 1.0, 2.0)
    assert pose.yaw_rad == pytest.approx(math.radians(30.0))
    offset = MarkerFrame(yaw_offset_deg=45.0)
    assert pose_from_transform(0, (0, 0, 0), rot, offset).yaw_rad == pytest.approx(
        math.radians(-15.0)
    )
    # the authors' reading of an identity orientation: a yaw of 180 deg (facts file)
    quirk = pose_from_transform(0, (0, 0, 0), (0.0, 0.0, 0.0, 1.0), MarkerFrame(0.0, "wxyz"))
    assert abs(quirk.yaw_rad) == pytest.approx(math.pi)
    for bad in ((math.nan, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 0.0)):
        with pytest.raises(ValueError):
            pose_from_transform(0, (0, 0, 0), bad, MarkerFrame())
    with pytest.raises(ParameterError, match="marker-axes"):
        MarkerFrame(axis_order="zyxw")


def test_the_lab_robot_walks_with_a_gait_its_knees_reach(scenario):
    lab = scenario.with_overrides([("simulator.robot", "lab")])
    for kw in ({}, {"horizon": 5, "bound_fraction": 0.85}):
        cycle = make_follower_cycle(lab, follower_settings(lab, **kw))
        cycle.start(LINE, _pose(0.0))
        x, last = 0.0, None
        for _ in range(4):
            d = cycle.decide(_pose(x, 0.01))
            assert d.kind == "cycle" and d.command is not None
            if last is not None:
                assert np.abs(d.samples_deg[0].astype(int) - last[-1]).max() <= 3
            last = d.samples_deg.astype(int)
            x += 0.0 if d.lead_in else math.cos(math.pi / 4) * float(d.command.substeps_m.sum())
        assert x > 0.3
