"""The ``kalman-flow`` estimator: the range holds the height (and ignores an obstacle's top),
the flow holds the velocity, and a hover on the onboard sensors stays put where the IMU alone
drifts."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.control.downward_fusion import (
    DownwardConfig,
    FlowKalmanEstimator,
    flow_update,
    range_update,
)
from morphomove.control.estimation import make_estimator
from morphomove.control.kalman import KalmanConfig, KalmanEstimator
from morphomove.rotations import rot_z
from morphomove.sim.downward import flat_floor_probe
from morphomove.sim.sensors import OnboardSensor, TrueState

G = 9.81


def test_the_onboard_sensor_names_the_flow_estimator() -> None:
    assert isinstance(make_estimator(OnboardSensor().estimator, G), FlowKalmanEstimator)


def test_range_corrects_the_height_and_gates_out_an_obstacle() -> None:
    x = np.array([0.0, 0.0, 1.00, 0.0, 0.0, 0.0])
    p = np.diag([1e-4, 1e-4, 0.05**2, 1e-4, 1e-4, 1e-4])
    level = np.eye(3)
    x1, p1, ok = range_update(x, p, level, 1.06, 0.02, 0.04, 5.0)  # says 1.10 m
    assert ok and 1.00 < x1[2] < 1.10 and p1[2, 2] < p[2, 2]
    x2, p2, ok = range_update(x, p, level, 1.06 - 1.2, 0.02, 0.04, 5.0)  # a 1.2 m box below
    assert not ok and x2 is x and p2 is p


def test_flow_corrects_the_velocity_not_the_position() -> None:
    x = np.zeros(6)
    p = np.eye(6) * 0.01
    p[0, 3] = p[3, 0] = 0.005  # a correlated position
    x1, p1, ok = flow_update(x, p, rot_z(np.pi / 2), np.array([0.1, 0.0]), 0.05, 3.0)
    assert ok
    assert np.allclose(x1[:3], 0.0)  # the position integrates the velocity
    assert x1[4] > 0.05 and abs(x1[3]) < 1e-12  # body x is world y at a 90 deg heading
    assert p1[4, 4] < p[4, 4]
    assert np.allclose(p1, p1.T)


def _hover(estimator: KalmanEstimator, seconds: float, seed: int) -> float:
    """Horizontal error [m] of ``estimator`` after a still hover at 1.2 m on the onboard
    sensors (biased IMU, range and flow over a flat floor)."""
    sensor = OnboardSensor()
    sensor.attach_probe(flat_floor_probe)
    still = TrueState(0.0, np.array([1.0, 2.0, 1.2]), rot_z(0.5), np.zeros(3), np.zeros(3))
    estimator.reset(sensor.start(still, np.random.default_rng(seed), G))
    # the take-off left a velocity error the legs' odometry did not see (and the filter
    # knows its velocity to about that)
    estimator.x[3:5] += 0.03
    estimator.P[3:5, 3:5] = np.eye(2) * 0.03**2
    tick = 0.004
    for k in range(1, round(seconds / tick) + 1):
        t = k * tick
        now = TrueState(t, still.position_m, still.rotation, np.zeros(3), np.zeros(3))
        estimator.step(t, sensor.measure(now))
    return float(np.linalg.norm(estimator.x[:2] - still.position_m[:2]))


@pytest.mark.parametrize("seed", [0, 1])
def test_a_hover_on_flow_stays_put_where_the_imu_alone_drifts(seed: int) -> None:
    imu_only = _hover(KalmanEstimator(KalmanConfig(gravity_m_s2=G)), 8.0, seed)
    with_flow = _hover(FlowKalmanEstimator(KalmanConfig(gravity_m_s2=G)), 8.0, seed)
    assert imu_only > 0.2  # 3 cm/s for 8 s
    assert with_flow < 0.1
    assert with_flow < imu_only / 3


def test_the_guess_is_not_the_simulated_noise() -> None:
    """The estimator assumes its own figures (the project's rule): a spec's noise does not
    reach it."""
    cfg = DownwardConfig()
    from morphomove.sim.sensor_specs import OpticalFlowSpec, RangefinderSpec

    assert cfg.range_sigma_m != RangefinderSpec().sigma_m
    assert cfg.flow_sigma_rad_s != OpticalFlowSpec().sigma_rad_s
    assert cfg.mount_depth_m == RangefinderSpec().mount_depth_m  # the nominal geometry


def _tilted_hover_velocity_error(downward: DownwardConfig, seconds: float = 20.0) -> float:
    """Horizontal velocity error [m/s] at the end of a still hover at 2 m whose attitude
    estimate starts 2 mrad off (a gyro's random walk over the walk before the take-off)."""
    from morphomove.rotations import so3_exp

    sensor = OnboardSensor()
    sensor.attach_probe(flat_floor_probe)
    still = TrueState(0.0, np.array([1.0, 2.0, 2.0]), np.eye(3), np.zeros(3), np.zeros(3))
    estimator = FlowKalmanEstimator(KalmanConfig(gravity_m_s2=G), downward)
    estimator.reset(sensor.start(still, np.random.default_rng(4), G))
    estimator.R = so3_exp(np.array([0.0, 2e-3, 0.0]))  # 20 mm/s^2 along x
    tick = 0.004
    tail = []
    for k in range(1, round(seconds / tick) + 1):
        t = k * tick
        now = TrueState(t, still.position_m, still.rotation, np.zeros(3), np.zeros(3))
        estimator.step(t, sensor.measure(now))
        if t > seconds - 2.0:
            tail.append(estimator.x[3])
    return abs(float(np.mean(tail)))


def test_the_flight_bias_takes_out_a_tilt_error() -> None:
    """A constant acceleration error leaves the flow's proportional correction a steady
    velocity error (the position then runs away); the bias integrator takes it out."""
    without = _tilted_hover_velocity_error(DownwardConfig(bias_time_s=1e9))
    with_bias = _tilted_hover_velocity_error(DownwardConfig())
    assert without > 0.02
    assert with_bias < without / 4
