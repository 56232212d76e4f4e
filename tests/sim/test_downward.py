"""The downward rangefinder and optical-flow sensor: their readings match their specs, the
flow is the image motion of the surface below, and the twin's ray sees an obstacle's top."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove.control.downward_fusion import flow_body_velocity
from morphomove.control.measurements import FlowMeasurement, RangeMeasurement
from morphomove.robot import DEFAULT_PARAMS
from morphomove.rotations import rot_z, so3_exp
from morphomove.sim.downward import OpticalFlowModel, RangefinderModel, flat_floor_probe
from morphomove.sim.sensor_specs import OpticalFlowSpec, RangefinderSpec
from morphomove.sim.sensors import OnboardSensor, TrueState

G = 9.81


def _state(t: float, z: float = 1.0, v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0), rot=None) -> TrueState:
    r = rot_z(0.3) if rot is None else rot
    return TrueState(t, np.array([1.0, 2.0, z]), r, np.array(v, float), np.array(w, float))


def test_flat_floor_is_the_height_over_the_tilt() -> None:
    tilted = so3_exp(np.array([0.2, 0.0, 0.0]))
    assert flat_floor_probe(_state(0.0, 1.5, rot=tilted)) == pytest.approx(1.5 / math.cos(0.2))
    assert flat_floor_probe(_state(0.0, 1.5, rot=so3_exp(np.array([math.pi, 0, 0])))) == math.inf


def test_rangefinder_rate_noise_and_span() -> None:
    spec = RangefinderSpec()
    ranger = RangefinderModel(spec)
    ranger.start(0.0, np.random.default_rng(1))
    tick = 0.004
    readings = [ranger.read(_state(k * tick), 1.0) for k in range(1, 2501)]  # 10 s
    got = [r for r in readings if r is not None]
    assert len(got) == pytest.approx(10.0 * spec.rate_hz, abs=1)
    errors = np.array([r.range_m for r in got]) - (1.0 - spec.mount_depth_m)
    assert abs(errors.mean()) < 3 * spec.sigma_m / math.sqrt(len(got))
    assert errors.std() == pytest.approx(spec.sigma_m, rel=0.2)
    late = RangefinderModel(spec)
    late.start(0.0, np.random.default_rng(1))
    assert late.read(_state(0.1), spec.max_range_m + 0.5) is None  # beyond the span
    assert late.read(_state(0.2), spec.mount_depth_m + 0.01) is None  # closer than its minimum


def test_flow_is_the_image_motion_of_the_point_below() -> None:
    """The flow of a tilted, turning, moving body equals the rate at which the ground point on
    the optical axis moves through the image (finite differences), and the estimator's
    inversion gives back the body's velocity."""
    ranger = RangefinderSpec()
    m = ranger.mount_depth_m
    rot = so3_exp(np.array([0.1, -0.15, 0.3]))
    p, v, w = np.array([1.0, 2.0, 1.5]), np.array([0.3, -0.2, 0.1]), np.array([0.4, -0.3, 0.2])
    sensor = p + rot @ np.array([0.0, 0.0, -m])
    ground = sensor - rot[:, 2] * (sensor[2] / rot[2, 2])
    dt = 1e-6
    rot1 = rot @ so3_exp(w * dt)
    seen = rot1.T @ (ground - (p + v * dt + rot1 @ np.array([0.0, 0.0, -m])))
    image_rate = np.array([seen[0], seen[1]]) / -seen[2] / dt
    model = OpticalFlowModel(OpticalFlowSpec(sigma_rad_s=0.0), ranger)
    model.start(0.0, np.random.default_rng(0))
    below = sensor[2] / rot[2, 2] + m
    reading = model.read(TrueState(0.0, p, rot, v, w), below)
    assert reading is not None
    assert np.allclose(reading.flow_rad_s, image_rate, atol=1e-5)
    back = flow_body_velocity(reading.flow_rad_s, w, below - m, m)
    assert np.allclose(back, (rot.T @ v)[:2], atol=1e-9)


def test_flow_drops_out_too_close_and_too_fast() -> None:
    model = OpticalFlowModel()
    model.start(0.0, np.random.default_rng(0))
    assert model.read(_state(0.01), 0.04 + 0.05) is None  # 5 cm: out of focus
    assert model.read(_state(0.02, v=(3.0, 0.0, 0.0)), 0.04 + 0.3) is None  # 10 rad/s
    reading = model.read(_state(0.03, v=(0.5, 0.0, 0.0)), 0.04 + 0.3)
    assert isinstance(reading, FlowMeasurement)


def test_onboard_reads_downward_only_with_a_probe() -> None:
    sensor = OnboardSensor()
    sensor.start(_state(0.0), np.random.default_rng(0), G)
    assert not any(
        isinstance(m, RangeMeasurement | FlowMeasurement)
        for k in range(1, 50)
        for m in sensor.measure(_state(0.004 * k))
    )
    sensor.attach_probe(flat_floor_probe)
    kinds = {type(m) for k in range(50, 100) for m in sensor.measure(_state(0.004 * k))}
    assert {RangeMeasurement, FlowMeasurement} <= kinds


def test_the_twins_ray_sees_the_top_of_an_obstacle() -> None:
    from morphomove.sim.twin.plant import TwinPlant

    box = ((3.0, 0.0, 0.0), (3.5, 4.0, 1.2))
    plant = TwinPlant(DEFAULT_PARAMS, [box], seed=0, disturbance="none", sensor="onboard")
    probe = plant.sensing.sensor.probe  # type: ignore[attr-defined]
    level = np.eye(3)
    over_floor = TrueState(0.0, np.array([1.0, 2.0, 2.0]), level, np.zeros(3), np.zeros(3))
    over_box = TrueState(0.0, np.array([3.2, 2.0, 2.0]), level, np.zeros(3), np.zeros(3))
    assert probe(over_floor) == pytest.approx(2.0, abs=1e-6)
    assert probe(over_box) == pytest.approx(0.8, abs=1e-6)
