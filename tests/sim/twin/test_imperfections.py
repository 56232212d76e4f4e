"""Hardware imperfections of the twin: each off under ``none``, each changing the physics as
the hardware would, seeded draws, one cause alone."""

import math
from dataclasses import replace
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from morphomove.control.commands import FlyCommand, WalkCommand
from morphomove.gait.schedule import standing_pose_rad
from morphomove.mission.flight import fly
from morphomove.robot import DEFAULT_PARAMS, LIMB_NAMES
from morphomove.sim import hardware as hw
from morphomove.sim.twin.actuators import N_SERVOS, Rotors, Servos
from morphomove.sim.twin.imperfections import (
    CAUSE_FIELDS,
    CAUSES,
    DEFAULT_IMPERFECTIONS,
    ROUGH_IMPERFECTIONS,
    Imperfections,
    draw,
)
from morphomove.sim.twin.model import build_mjcf, build_model
from morphomove.sim.twin.physics import TwinConfig
from morphomove.sim.twin.plant import TwinPlant
from morphomove.sim.twin.stride import stride_run

TICK = 0.004


def _draw(imp, seed=0):
    return draw(imp, np.random.default_rng(seed))


def _weightless(imp, seed=0):
    """A plant of ``imp`` in zero gravity, its base welded in place (joints alone move), on the
    continuous command path (these tests are of the servo chain, not of the whole degrees)."""
    plant = TwinPlant(
        DEFAULT_PARAMS, seed=seed, imperfections=imp, config=TwinConfig(command_path="ideal")
    )
    plant.model.opt.gravity[:] = 0.0
    plant.reset(np.array([1.0, 2.0, 0.0]))
    plant.data.qpos[2] += 0.3  # clear of the ground
    plant.data.qvel[:] = 0.0
    mujoco.mj_forward(plant.model, plant.data)
    return plant


def _hold_base(plant):
    d = plant.data
    d.qvel[:6] = 0.0


# ------------------------------------------------------------------------------ magnitudes


def _stand(plant: TwinPlant) -> np.ndarray:
    """The (4, 3) joint angles the plant stands with, from its public gait and parameters."""
    return standing_pose_rad(plant.params, plant.gait)


def test_levels_and_only():
    none = Imperfections.level("none")
    assert Imperfections.level("none", hw.XM540_W270) == Imperfections() and none.active() == ()
    assert set(DEFAULT_IMPERFECTIONS.active()) == set(CAUSES) - {"gusts"}  # indoors: no wind
    assert set(ROUGH_IMPERFECTIONS.active()) == set(CAUSES)
    for cause in CAUSES:
        one = Imperfections.only(cause, level="rough")
        assert one.active() == (cause,)
        for f in CAUSE_FIELDS[cause]:
            assert getattr(one, f) == getattr(ROUGH_IMPERFECTIONS, f)
    only = Imperfections.only("zero_offset")
    # hand calibration (the default) leaves +-0.5 deg of the +-1 deg mounting error
    assert only.zero_offset_rad == hw.HAND_CALIBRATION_RESIDUAL_RAD and only.backlash_rad == 0.0
    with pytest.raises(ValueError, match="cause 'wobble'"):
        Imperfections.only("wobble")
    with pytest.raises(ValueError, match="level 'harsh'"):
        Imperfections.level("harsh")


def test_datasheet_gain():
    # KPP = gain / 128 PWM per pulse, 885 = stall torque: 59.4 N m/rad at the default 800
    assert pytest.approx(59.4, abs=0.1) == hw.SERVO_STOCK_KP_NM_RAD
    assert pytest.approx(4 * hw.SERVO_STOCK_KP_NM_RAD) == hw.SERVO_TUNED_KP_NM_RAD
    assert 0 <= hw.POSITION_P_GAIN_TUNED <= hw.POSITION_P_GAIN_MAX
    assert hw.position_gain_nm_rad(hw.POSITION_P_GAIN_STIFF) == pytest.approx(
        hw.SERVO_STIFF_KP_NM_RAD, rel=1e-3
    )
    assert 0 <= hw.POSITION_P_GAIN_STIFF <= hw.POSITION_P_GAIN_MAX
    assert hw.servo_torque_limit_nm(0.0) == hw.SERVO_STALL_TORQUE_NM
    assert hw.servo_torque_limit_nm(hw.SERVO_NO_LOAD_SPEED_RAD_S) == 0.0
    # the nominal bus fits a 250 Hz tick; the default Return Delay Time does not
    assert hw.sync_read_s(12) + hw.sync_write_s(12) < TICK
    assert hw.sync_read_s(12, return_delay_s=hw.RETURN_DELAY_DEFAULT_S) > TICK


# ------------------------------------------------------------------------------ the draw
def test_same_seed_same_draw_and_causes_draw_independently():
    a, b, c = (
        _draw(DEFAULT_IMPERFECTIONS, 3),
        _draw(DEFAULT_IMPERFECTIONS, 3),
        _draw(DEFAULT_IMPERFECTIONS, 4),
    )
    np.testing.assert_array_equal(a.zero_offset_rad, b.zero_offset_rad)
    np.testing.assert_array_equal(a.foot_friction, b.foot_friction)
    assert a.gust_seed == b.gust_seed
    assert not np.array_equal(a.zero_offset_rad, c.zero_offset_rad)
    alone = _draw(Imperfections.only("zero_offset"), 3)
    np.testing.assert_array_equal(alone.zero_offset_rad, a.zero_offset_rad)
    assert not np.any(alone.femur_error_m) and np.all(alone.foot_friction == 1.0)
    assert np.all(np.abs(a.zero_offset_rad) <= hw.HAND_CALIBRATION_RESIDUAL_RAD)
    assert np.all((a.foot_friction >= 0.8) & (a.foot_friction <= 1.2))
    assert np.all(np.abs(a.thrust_factor - 1.0) <= hw.THRUST_SPREAD)


def test_none_builds_the_ideal_twin():
    ideal = build_mjcf(DEFAULT_PARAMS)
    assert build_mjcf(DEFAULT_PARAMS, draw=_draw(Imperfections())) == ideal
    assert _draw(Imperfections()).geometry_is_ideal()
    assert build_mjcf(DEFAULT_PARAMS, draw=_draw(DEFAULT_IMPERFECTIONS)) != ideal


def test_same_seed_same_run():
    def run(seed):
        plant = TwinPlant(DEFAULT_PARAMS, seed=seed, disturbance="rough")
        plant.reset(np.array([1.0, 2.0, 0.0]))
        return [p.as_row() for p in plant.walk(WalkCommand(np.array([0.12, 0.12])))]

    assert run(5) == run(5)
    assert run(5) != run(6)


# ------------------------------------------------------------------------------ geometry
def test_link_lengths_mounting_and_battery_in_the_model():
    d = _draw(ROUGH_IMPERFECTIONS, 2)
    m = build_model(DEFAULT_PARAMS, draw=d)
    for i, limb in enumerate(LIMB_NAMES):
        tibia = m.body(f"{limb}_tibia")
        assert tibia.pos[0] == pytest.approx(DEFAULT_PARAMS.femur_m + d.femur_error_m[i])
        foot = m.geom(f"robot_{limb}_foot")
        assert foot.pos[0] == pytest.approx(DEFAULT_PARAMS.tibia_m + d.tibia_error_m[i])
        # the shoulder axis (leg z) is tilted by the drawn roll and pitch
        q = m.body(f"{limb}_shoulder").quat
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, q)
        z_axis = rot.reshape(3, 3)[:, 2]
        tilt = math.acos(z_axis[2])
        rx, ry = d.mounting_rad[i]
        assert tilt == pytest.approx(math.acos(math.cos(rx) * math.cos(ry)), abs=1e-9)
    data = mujoco.MjData(m)
    mujoco.mj_forward(m, data)
    base = m.body("base").id
    ideal_m = build_model(DEFAULT_PARAMS)
    ideal_d = mujoco.MjData(ideal_m)
    mujoco.mj_forward(ideal_m, ideal_d)
    shift = data.subtree_com[base][:2] - ideal_d.subtree_com[base][:2]
    total = mujoco.mj_getTotalmass(m)
    assert total == pytest.approx(DEFAULT_PARAMS.mass_kg)
    # the battery's share; the limbs' length errors move the COM by less than 0.1 mm
    np.testing.assert_allclose(shift, d.com_offset_m(total), atol=1e-4)
    assert np.linalg.norm(d.com_offset_m(total)) > 1e-3


def test_each_foot_uses_its_own_friction():
    imp = replace(Imperfections(), foot_friction_range=(0.5, 0.9))
    plant = TwinPlant(DEFAULT_PARAMS, seed=1, imperfections=imp)
    plant.reset(np.array([1.0, 2.0, 0.0]))
    m, d = plant.model, plant.data
    feet = {int(g): k for k, g in enumerate(plant.sim.index.foot_geoms)}
    seen = set()
    for c in d.contact[: d.ncon]:
        foot = feet.get(int(c.geom1), feet.get(int(c.geom2)))
        if foot is None:
            continue
        seen.add(foot)
        # the foot's friction, lower than the floor's 1.0 (without priority: the larger, 1.0)
        assert c.friction[0] == pytest.approx(plant.draw.foot_friction[foot])
        assert c.friction[0] < m.geom_friction[plant.sim.index.ground_geom][0]
    assert seen == {0, 1, 2, 3}


# ------------------------------------------------------------------------------ servo chain
class _Fake:
    def __init__(self):
        self.model = SimpleNamespace(
            jnt_qposadr=np.concatenate([[0], np.arange(7, 7 + N_SERVOS)]),  # free joint, hinges
            actuator_trnid=np.stack([np.arange(1, N_SERVOS + 7), np.zeros(N_SERVOS + 6, int)], 1),
        )
        self.data = SimpleNamespace(qpos=np.zeros(7 + N_SERVOS), ctrl=np.zeros(N_SERVOS + 6))


def _servos(imp, seed=0):
    fake = _Fake()
    return Servos(fake.model, _draw(imp, seed)), fake.data


def test_ideal_servo_passes_the_command_through():
    servos, data = _servos(Imperfections())
    q = np.linspace(-0.5, 0.0, 12)
    servos.command(q)
    servos.apply(data, TICK)
    np.testing.assert_array_equal(data.ctrl[:12], q)


def test_latency_delays_by_its_ticks():
    imp = replace(Imperfections(), command_delay_ticks=3)
    servos, data = _servos(imp)
    servos.hold(np.zeros(12))
    servos.command(np.full(12, -0.1))
    seen = []
    for _ in range(5):
        servos.apply(data, TICK)
        seen.append(data.ctrl[0])
    assert seen == [0.0, 0.0, 0.0, -0.1, -0.1]


def test_quantisation_to_encoder_pulses():
    servos, data = _servos(Imperfections.only("quantisation"))
    servos.command(np.full(12, -0.1234567))
    servos.apply(data, TICK)
    pulses = data.ctrl[:12] / hw.ENCODER_PULSE_RAD
    np.testing.assert_allclose(pulses, np.round(pulses), atol=1e-9)
    assert abs(data.ctrl[0] + 0.1234567) <= hw.ENCODER_PULSE_RAD / 2


def test_zero_offset_and_backlash_deadband():
    imp = replace(Imperfections.only("zero_offset"), backlash_rad=math.radians(1.0))
    servos, data = _servos(imp, seed=7)
    off = _draw(imp, 7).zero_offset_rad.reshape(-1)
    half = math.radians(0.5)
    target = np.full(12, -0.2)
    servos.hold(target)
    # output inside the play around target + offset: no restoring torque (ctrl = output)
    data.qpos[7:19] = target + off + 0.4 * half
    servos.apply(data, TICK)
    np.testing.assert_allclose(data.ctrl[:12], data.qpos[7:19])
    # output beyond the play: the servo pulls it back to the edge of the play
    data.qpos[7:19] = target + off + 3.0 * half
    servos.apply(data, TICK)
    np.testing.assert_allclose(data.ctrl[:12], target + off + half)


def test_zero_offset_moves_the_foot_by_forward_kinematics():
    plant = _weightless(Imperfections.only("zero_offset"), seed=3)
    for _ in range(200):  # 0.8 s: the servos settle on target + offset
        _hold_base(plant)
        plant.sim.advance(TICK, "test")
    off = plant.draw.zero_offset_rad
    q = plant.data.qpos[7:19].reshape(4, 3)
    np.testing.assert_allclose(q, _stand(plant) + off, atol=2e-4)
    p = DEFAULT_PARAMS
    m, d = plant.model, plant.data
    for i, limb in enumerate(LIMB_NAMES):
        t0, t1, t2 = q[i]
        reach = p.femur_m * math.cos(t1) + p.tibia_m * math.cos(t1 + t2)
        height = p.femur_m * math.sin(t1) + p.tibia_m * math.sin(t1 + t2)
        shoulder = m.body(f"{limb}_shoulder").id
        foot = m.geom(f"robot_{limb}_foot").id
        rel = d.geom_xpos[foot] - d.xpos[shoulder]
        base_rot = d.xmat[plant.sim.index.base_body].reshape(3, 3)
        rel_b = base_rot.T @ rel  # in the body frame
        az = p.limb_azimuth_rad[i] + t0
        expected = np.array([reach * math.cos(az), reach * math.sin(az), height])
        np.testing.assert_allclose(rel_b, expected, atol=2e-4)
        # and the offset is what moved it: the nominal angles put the foot elsewhere
        s0, s1, s2 = _stand(plant)[i]
        nominal = p.femur_m * math.cos(s1) + p.tibia_m * math.cos(s1 + s2)
        assert abs(reach - nominal) > 1e-5 or abs(t0 - s0) > 1e-4


def test_speed_limit_caps_the_joint_speed():
    imp = Imperfections.only("speed_limit", servo=hw.XM540_W270)
    plant = _weightless(imp)
    step = _stand(plant).copy()
    step[:, 0] += 0.5  # half a radian of shoulder yaw at once
    plant.sim.servos.command(step)
    fastest = 0.0
    for _ in range(100):
        _hold_base(plant)
        plant.sim.advance(TICK, "test")
        fastest = max(fastest, float(np.abs(plant.data.qvel[6:18]).max()))
    assert fastest <= hw.SERVO_NO_LOAD_SPEED_RAD_S * 1.15
    ideal = _weightless(Imperfections())
    ideal.sim.servos.command(step)
    ideal_fastest = 0.0
    for _ in range(100):
        _hold_base(ideal)
        ideal.sim.advance(TICK, "test")
        ideal_fastest = max(ideal_fastest, float(np.abs(ideal.data.qvel[6:18]).max()))
    assert ideal_fastest > 2 * hw.SERVO_NO_LOAD_SPEED_RAD_S


def test_latency_delays_the_joint_response_in_the_physics():
    def first_move(imp):
        plant = _weightless(imp)
        q0 = plant.data.qpos[7].copy()
        step = _stand(plant).copy()
        step[0, 0] += 0.2
        plant.sim.servos.command(step)
        for k in range(10):
            _hold_base(plant)
            plant.sim.advance(TICK, "test")
            if plant.data.qpos[7] - q0 > 1e-3:
                return k
        return None

    k_ideal = first_move(Imperfections())
    k_late = first_move(replace(Imperfections(), command_delay_ticks=3))
    assert k_ideal is not None and k_late == k_ideal + 3


def test_servo_gain_softens_the_stance():
    def sag(imp):
        plant = TwinPlant(
            DEFAULT_PARAMS, seed=0, imperfections=imp, config=TwinConfig(command_path="ideal")
        )
        plant.reset(np.array([1.0, 2.0, 0.0]))
        return float(np.abs(plant.data.qpos[7:19] - _stand(plant).reshape(-1)).max())

    xm540 = hw.XM540_W270
    stiff, tuned = sag(Imperfections()), sag(Imperfections.only("servo_gain", servo=xm540))
    # the load is the same: the sag scales with 1 / kp (400 / 237.6 = 1.68)
    ratio = hw.SERVO_STIFF_KP_NM_RAD / hw.SERVO_TUNED_KP_NM_RAD
    assert tuned / stiff == pytest.approx(ratio, rel=0.15)


# ------------------------------------------------------------------------------ rotors
def test_motor_lag_and_thrust_factor():
    imp = replace(Imperfections.only("motor_lag"), thrust_spread=0.05)
    d = _draw(imp, 2)
    rotors = Rotors(6, d)
    data = SimpleNamespace(ctrl=np.zeros(18))
    rotors.command(np.full(6, 10.0))
    tau = hw.MOTOR_TIME_CONSTANT_S
    n = round(tau / TICK)
    for _ in range(n):
        rotors.apply(data, TICK)
    # one time constant: 63 % of the step, scaled by each rotor's factor
    np.testing.assert_allclose(rotors.thrust_n, 10.0 * (1 - math.exp(-n * TICK / tau)))
    np.testing.assert_allclose(data.ctrl[12:], d.thrust_factor * rotors.thrust_n)
    ideal = Rotors(6, _draw(Imperfections()))
    ideal.command(np.full(6, 10.0))
    ideal.apply(data, TICK)
    np.testing.assert_array_equal(data.ctrl[12:], np.full(6, 10.0))


def test_flight_controller_gets_the_estimate():
    ideal = TwinPlant(DEFAULT_PARAMS, seed=3, disturbance="none")
    off = TwinPlant(DEFAULT_PARAMS, seed=3, imperfections=Imperfections.only("vehicle_estimate"))
    assert off.vehicle.mass_kg == pytest.approx(ideal.vehicle.mass_kg * off.draw.mass_factor)
    np.testing.assert_allclose(
        off.vehicle.inertia_kg_m2, ideal.vehicle.inertia_kg_m2 * off.draw.inertia_factor
    )
    assert off.draw.mass_factor != 1.0
    # the true mass is unchanged
    assert mujoco.mj_getTotalmass(off.model) == pytest.approx(DEFAULT_PARAMS.mass_kg)


def test_gusts_push_the_base_only_when_on():
    calm = TwinPlant(DEFAULT_PARAMS, seed=0, disturbance="default")
    assert calm.sim.wind is None
    windy = TwinPlant(DEFAULT_PARAMS, seed=0, imperfections=Imperfections.only("gusts", "rough"))
    windy.reset(np.array([1.0, 2.0, 0.0]))
    forces, vertical = [], []
    for _ in range(500):
        windy.sim.advance(TICK, "test")
        forces.append(windy.data.xfrc_applied[windy.sim.index.base_body, :2].copy())
        vertical.append(float(windy.data.xfrc_applied[windy.sim.index.base_body, 2]))
    f = np.array(forces)
    assert np.abs(f).max() > 0.05 and np.all(windy.data.xfrc_applied[:, 3:] == 0.0)
    # rough gusts are horizontal: the vertical drag comes only from the body's own small motion
    # relative to the air (the drag uses the air's velocity relative to the body)
    assert np.abs(vertical).max() < 0.01 * np.abs(f).max()
    # the same seed blows the same wind after a reset
    again = TwinPlant(DEFAULT_PARAMS, seed=0, imperfections=Imperfections.only("gusts", "rough"))
    again.reset(np.array([1.0, 2.0, 0.0]))
    again.sim.advance(TICK, "test")
    np.testing.assert_array_equal(again.data.xfrc_applied[again.sim.index.base_body, :2], f[0])


def _stride_tilt_rad(seed: int, stride_m: float, servo) -> float:
    """The largest body tilt over two gait cycles of ``stride_m`` sub-steps on ``servo``."""
    plant = TwinPlant(DEFAULT_PARAMS, seed=seed, disturbance="default", servo=servo)
    run = stride_run(plant, stride_m)
    assert not run.fell
    return run.tilt_rad


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_xm540_robot_walks_full_strides_upright(seed):
    a = DEFAULT_PARAMS.a_max_m
    # the stock gain (P 800) leans 36-38 deg here; the tuned P 3200 carries it
    assert _stride_tilt_rad(seed, a, hw.XM540_W270) < math.radians(5.5)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_mx106_robot_walks_two_thirds_of_a_max_upright_and_saturates_at_full_strides(seed):
    """The MX-106's 8.4 N m at 12 V carries sub-steps up to about 0.7 a_max (Table III walks
    0.12 m = 0.66 a_max); at a full stride its knees saturate and the body leans over 20 deg
    (docs/models/servo.md, "What the MX-106 carries")."""
    from morphomove.sim.servo import MX106

    a = DEFAULT_PARAMS.a_max_m
    assert _stride_tilt_rad(seed, 0.66 * a, MX106) < math.radians(5.0)
    assert _stride_tilt_rad(seed, a, MX106) > math.radians(20.0)


def test_a_robot_on_unequal_legs_lands():
    # seed 1's legs never touch down all four at once: the landing ends on the ground's hold
    plant = TwinPlant(DEFAULT_PARAMS, seed=1, disturbance="default")
    p0 = plant.reset(np.array([1.0, 2.0, 0.0]))
    path = np.array([[*p0.xy, 0.0], [*p0.xy, 0.4], [p0.x_m + 0.5, p0.y_m, 0.4]])
    fly(plant, FlyCommand(path))  # a timed_out touchdown would raise PlantFailure
    assert plant.feet_in_contact() >= 2 and abs(plant.observe().z_m) < 0.01
    assert plant.tilt_rad() < math.radians(3.0)
