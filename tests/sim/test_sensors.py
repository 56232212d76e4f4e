"""The sensors: each one's noise, latency and rate match its parameters; the plants run them
without changing their own disturbance draws; what leg odometry cannot see."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove.control.commands import WalkCommand
from morphomove.control.measurements import (
    ImuMeasurement,
    OdometryMeasurement,
    PoseMeasurement,
)
from morphomove.errors import ScenarioError
from morphomove.robot import DEFAULT_PARAMS
from morphomove.rotations import rot_z, so3_log
from morphomove.sim.kinematic import KinematicPlant, SlipModel
from morphomove.sim.registry import make_plant
from morphomove.sim.sensors import (
    EncoderSpec,
    IdealSensor,
    ImuSpec,
    MocapSensor,
    MocapSpec,
    OnboardSensor,
    PoseSensor,
    TrueState,
    TruthBuffer,
    make_sensor,
    sensor_names,
)

G = 9.81


def _still(t: float, xyz=(1.0, 2.0, 0.3), yaw: float = 0.4) -> TrueState:
    return TrueState(t, np.array(xyz, dtype=float), rot_z(yaw), np.zeros(3), np.zeros(3))


def _run(sensor: PoseSensor, duration_s: float, tick_s: float, seed: int = 0) -> list:
    """Every (arrival time, measurement) of ``sensor`` watching a still body."""
    sensor.start(_still(0.0), np.random.default_rng(seed), G)
    out = []
    for k in range(1, round(duration_s / tick_s) + 1):
        t = k * tick_s
        out += [(t, m) for m in sensor.measure(_still(t))]
    return out


def test_registry_and_protocol() -> None:
    assert {"ideal", "mocap", "onboard"} <= set(sensor_names())
    for name in sensor_names():
        s = make_sensor(name)
        assert isinstance(s, PoseSensor) and s.name == name
    own = MocapSensor(MocapSpec(rate_hz=50.0))
    assert make_sensor(own) is own
    with pytest.raises(ScenarioError) as info:
        make_sensor("gps", key="simulator.sensor")
    assert info.value.key == "simulator.sensor" and "onboard" in str(info.value)


def test_ideal_is_the_truth_every_tick() -> None:
    truth = TrueState(
        0.5, np.array([1.0, 2.0, 3.0]), rot_z(0.2), np.array([0.1, 0, 0]), np.array([0, 0, 0.3])
    )
    (m,) = IdealSensor().measure(truth)
    assert isinstance(m, PoseMeasurement) and m.t_s == 0.5
    assert np.array_equal(m.position_m, truth.position_m)
    assert np.array_equal(m.rotation, truth.rotation)
    assert np.array_equal(m.velocity_m_s, truth.velocity_m_s)
    assert not np.any(m.covariance)


def test_mocap_rate_latency_and_noise_match_its_spec() -> None:
    spec = MocapSpec()
    events = _run(MocapSensor(spec), 20.0, 0.004)
    poses = [(t, m) for t, m in events if isinstance(m, PoseMeasurement)]
    # rate: one pose per capture period
    assert abs(len(poses) - 20.0 * spec.rate_hz) <= 2
    captures = np.array([m.t_s for _, m in poses])
    assert np.allclose(np.diff(captures), spec.period_s)
    # latency: a capture arrives at the first tick after capture + latency
    delay = np.array([t - m.t_s for t, m in poses])
    assert delay.min() >= spec.latency_s - 1e-9 and delay.max() < spec.latency_s + 0.004 + 1e-9
    # noise: position and orientation standard deviations as specified, unbiased
    pos = np.array([m.position_m for _, m in poses]) - [1.0, 2.0, 0.3]
    assert np.allclose(pos.std(axis=0), spec.position_sigma_m, rtol=0.06)
    assert np.all(np.abs(pos.mean(axis=0)) < 0.1 * spec.position_sigma_m)
    ang = np.array([so3_log(rot_z(0.4).T @ m.rotation) for _, m in poses])
    assert np.allclose(ang.std(axis=0), spec.angle_sigma_rad, rtol=0.06)
    assert np.allclose(poses[0][1].covariance.diagonal()[:3], spec.position_sigma_m**2)


def test_imu_noise_density_and_gravity_match_its_spec() -> None:
    """A still, level body: the gyro reads its bias plus white noise of density / sqrt(dt);
    the accelerometer reads +g up, in the body frame."""
    spec, tick = ImuSpec(), 0.004
    events = _run(OnboardSensor(spec), 20.0, tick)
    imu = [m for _, m in events if isinstance(m, ImuMeasurement)]
    assert len(imu) == 5000 and all(m.dt_s == pytest.approx(tick) for m in imu)
    gyro = np.array([m.gyro_rad_s for m in imu])
    accel = np.array([m.accel_m_s2 for m in imu])
    sg = spec.gyro_density_rad_s_sqrt_hz / math.sqrt(tick)
    sa = spec.accel_density_m_s2_sqrt_hz / math.sqrt(tick)
    assert np.allclose(gyro.std(axis=0), sg, rtol=0.05) and imu[0].gyro_sigma_rad_s == sg
    assert np.allclose(accel.std(axis=0), sa, rtol=0.05) and imu[0].accel_sigma_m_s2 == sa
    assert np.all(
        np.abs(gyro.mean(axis=0)) < 4 * sg / math.sqrt(len(imu)) + 5 * spec.gyro_bias_rad_s
    )
    assert np.allclose(accel.mean(axis=0), [0.0, 0.0, G], atol=5 * spec.accel_bias_m_s2 + 0.01)
    assert not any(isinstance(m, PoseMeasurement) for _, m in events)  # no absolute pose


def test_onboard_passes_the_plants_odometry_on() -> None:
    s = OnboardSensor()
    s.start(_still(0.0), np.random.default_rng(0), G)
    odo = OdometryMeasurement(0.1, 0.1, np.array([0.01, 0.0]), 0.0, np.eye(3) * 1e-8)
    assert odo in s.measure(_still(0.1), odo)


def test_encoder_error_of_a_substep() -> None:
    """4096 counts per revolution over a 0.33 m lever: 0.25 mm and 1.0 mrad per sub-step."""
    xy, yaw = EncoderSpec().substep_sigma()
    assert xy == pytest.approx(0.25e-3, rel=0.02)
    assert yaw == pytest.approx(1.01e-3, rel=0.02)
    assert EncoderSpec(counts_per_rev=1024).substep_sigma()[0] == pytest.approx(4 * xy)


def test_truth_buffer_interpolates_between_samples() -> None:
    buf = TruthBuffer(size=4)
    assert buf.at(0.0) is None
    buf.push(_still(0.0, (0.0, 0.0, 0.0)))
    buf.push(_still(1.0, (1.0, 0.0, 0.0)))
    assert buf.at(0.25).position_m[0] == pytest.approx(0.25)
    assert buf.at(1.0).t_s == 1.0 and buf.at(-0.1) is None


def _walk(sensor: str, disturbance: str = "default", seed: int = 3) -> KinematicPlant:
    plant = make_plant(
        "kinematic", DEFAULT_PARAMS, seed=seed, disturbance=disturbance, sensor=sensor
    )
    assert isinstance(plant, KinematicPlant)
    plant.reset(np.zeros(3))
    for _ in range(10):
        plant.walk(WalkCommand(np.array([0.12, 0.12]), 0))
    return plant


def test_a_sensor_does_not_change_the_plants_disturbance_draws() -> None:
    """The sensor draws from a child generator: the same commands walk the same true path."""
    rows = {s: [p.as_row() for p in _walk(s).history] for s in sensor_names()}
    assert rows["mocap"] == rows["ideal"] == rows["onboard"]


def test_ideal_estimate_is_the_truth_and_mocap_is_close() -> None:
    ideal = _walk("ideal")
    assert ideal.observe() == ideal.truth()
    mocap = _walk("mocap")
    est, true = mocap.observe(), mocap.truth()
    err = math.hypot(est.x_m - true.x_m, est.y_m - true.y_m)
    assert 0.0 < err < 2e-3  # within a few of the motion capture's 0.3 mm


def test_leg_odometry_cannot_see_the_slip() -> None:
    """Onboard: with ideal stepping the estimate stays within the encoders' error of the truth;
    with the slip model it drifts by centimetres (the open-loop walk's error), which the legs
    cannot see."""

    def drift(disturbance: str) -> float:
        p = _walk("onboard", disturbance)
        est, true = p.observe(), p.truth()
        return math.hypot(est.x_m - true.x_m, est.y_m - true.y_m)

    ideal_stepping = drift("none")  # 20 sub-steps of 0.25 mm encoder error, gyro heading
    assert ideal_stepping < 5e-3
    assert drift("default") > max(1e-2, 3 * ideal_stepping)


def test_kinematic_plant_takes_a_sensor_object() -> None:
    own = MocapSensor(MocapSpec(position_sigma_m=0.05))
    plant = KinematicPlant(
        DEFAULT_PARAMS, rng=np.random.default_rng(0), slip=SlipModel.none(), sensor=own
    )
    assert plant.sensing.sensor is own and plant.capabilities.sensor == "mocap"


@pytest.mark.parametrize("sensor", ["mocap", "onboard"])
def test_the_estimate_error_stays_bounded_on_a_walk(sensor: str) -> None:
    """Every gait cycle of a 3 m walk with the slip model: motion capture keeps the estimate
    within a few of its 0.3 mm; onboard drifts, but by no more than the open-loop walk does."""
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=4, sensor=sensor)
    plant.reset(np.zeros(3))
    errors = []
    for _ in range(25):
        plant.walk(WalkCommand(np.array([0.12, 0.12]), 0))
        est, true = plant.observe(), plant.truth()
        errors.append(math.hypot(est.x_m - true.x_m, est.y_m - true.y_m))
    bound = 2e-3 if sensor == "mocap" else 0.06
    assert max(errors) < bound
