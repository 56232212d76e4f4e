"""The flight dynamics model: its composite mass properties, hover, and agreement with MuJoCo."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from morphomove.control.flight.dynamics import FlightModel, quat_to_rotation, rk_step
from morphomove.gait.kinematics import body_fk
from morphomove.robot import DEFAULT_PARAMS
from morphomove.rotations import rotation_to_quat

ACCEL_TOL_M_S2 = 1e-9
"""Model vs MuJoCo, linear acceleration [m/s^2]: the same rigid-body physics, so round-off only
(MuJoCo stores each body's inertia in principal axes, the model rebuilds the tensor)."""
ALPHA_TOL_RAD_S2 = 1e-8
"""Model vs MuJoCo, angular acceleration [rad/s^2] (as above)."""


@pytest.fixture(scope="module")
def twin() -> tuple[object, FlightModel]:
    from morphomove.gait.schedule import standing_pose_rad
    from morphomove.sim.twin.actuators import rotor_layout
    from morphomove.sim.twin.model import build_model, layout
    from morphomove.sim.twin.plant import twin_gait
    from morphomove.sim.twin.state import flight_mass_model

    model = build_model(DEFAULT_PARAMS)
    stand = standing_pose_rad(DEFAULT_PARAMS, twin_gait(DEFAULT_PARAMS))
    mass = flight_mass_model(model, DEFAULT_PARAMS, stand)
    return model, FlightModel(mass, rotor_layout(layout(DEFAULT_PARAMS)), 0.05)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return quat_to_rotation(q / np.linalg.norm(q))


def test_quaternion_round_trip() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        r = _random_rotation(rng)
        assert np.allclose(quat_to_rotation(rotation_to_quat(r)), r, atol=1e-12)


def test_the_tibia_frame_ends_at_the_gait_kinematics_foot(twin: tuple[object, FlightModel]) -> None:
    """The chain of the mass model is the gait's forward kinematics (foot = tibia tip)."""
    _, fm = twin
    rng = np.random.default_rng(2)
    q = rng.uniform([-0.5, -1.5, -1.5], [0.5, 0.0, 0.0], size=(4, 3))
    pos, rot = fm.mass.link_frames(q)
    tips = pos[:, 2] + rot[:, 2, :, 0] * DEFAULT_PARAMS.tibia_m
    assert np.allclose(tips, body_fk(q, DEFAULT_PARAMS), atol=1e-12)


def test_mass_and_standing_inertia_are_the_twins(twin: tuple[object, FlightModel]) -> None:
    import mujoco

    from morphomove.sim.twin.state import composite_inertia

    model, fm = twin
    assert fm.mass.mass_kg == pytest.approx(mujoco.mj_getTotalmass(model), rel=1e-12)
    assert fm.mass.mass_kg == pytest.approx(DEFAULT_PARAMS.mass_kg, rel=1e-9)
    _, j = fm.mass.composite()
    assert np.allclose(np.diag(j), composite_inertia(model, fm.mass.standing_rad), rtol=1e-9)


def test_a_limb_moves_the_centre_of_mass(twin: tuple[object, FlightModel]) -> None:
    _, fm = twin
    c0, j0 = fm.mass.composite()
    q = fm.mass.standing_rad.copy()
    q[0] = [0.0, 0.0, 0.0]  # front-left limb stretched out along its diagonal
    c1, j1 = fm.mass.composite(q)
    assert c1[0] > c0[0] + 0.002 and c1[1] > c0[1] + 0.002  # 3.2 mm each
    assert not np.allclose(j0, j1, rtol=1e-3)


def test_matched_model_takes_the_vehicle_estimate(twin: tuple[object, FlightModel]) -> None:
    _, fm = twin
    _, j = fm.mass.composite()
    target = np.diag(j) * np.array([1.1, 0.9, 1.05])
    m2 = fm.mass.matched(fm.mass.mass_kg * 1.05, target)
    assert m2.mass_kg == pytest.approx(fm.mass.mass_kg * 1.05)
    assert np.allclose(np.diag(m2.composite()[1]), target, rtol=1e-12)
    with pytest.raises(ValueError, match="negative"):
        fm.mass.matched(fm.mass.mass_kg, -target)


def test_hover_is_an_equilibrium(twin: tuple[object, FlightModel]) -> None:
    """Level, still, hover thrusts: no acceleration, also with a limb reaching out."""
    _, fm = twin
    q = fm.mass.standing_rad.copy()
    q[2] = [0.3, -0.2, -0.4]
    for joints in (None, q):
        t = fm.hover_thrusts(joints)
        a, alpha = fm.accelerations(np.eye(3), np.zeros(3), t, joints)
        assert np.allclose(a, 0.0, atol=1e-10) and np.allclose(alpha, 0.0, atol=1e-10)
        assert np.all(t > 0) and np.all(t < fm.rotors.thrust_max_n)


def test_the_motor_lag_is_first_order(twin: tuple[object, FlightModel]) -> None:
    _, fm = twin
    x = fm.state(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3), np.full(6, 10.0))
    u = np.full(6, 20.0)
    xd = fm.derivative(x, u, fm.parameters())
    assert np.allclose(xd[13:], (u - 10.0) / fm.time_constant_s)
    step = rk_step(fm.f, fm.nx, 6, 0.01)
    xn = np.asarray(step(x, u, fm.parameters())).ravel()
    assert np.allclose(xn[13:], 20.0 - 10.0 * np.exp(-0.01 / fm.time_constant_s), atol=1e-6)


def test_the_symbolic_and_numeric_forms_are_one_function(twin: tuple[object, FlightModel]) -> None:
    _, fm = twin
    x = ca.SX.sym("x", fm.nx)
    u = ca.SX.sym("u", 6)
    expr = fm.f(x, u, fm.parameters())
    g = ca.Function("g", [x, u], [expr])
    rng = np.random.default_rng(3)
    x0 = fm.state(
        rng.normal(size=3),
        rng.normal(size=3),
        _random_rotation(rng),
        rng.normal(size=3),
        rng.uniform(0, 30, 6),
    )
    u0 = rng.uniform(0, 30, 6)
    assert np.allclose(np.asarray(g(x0, u0)).ravel(), fm.derivative(x0, u0, fm.parameters()))


def _mujoco_base_accelerations(model, position, rot, v_world, omega_b, thrusts, joints):
    """Base accelerations of the twin with the limb joints held (locked: their accelerations
    are zero, the constraint forces act on the joints' own rows only)."""
    import mujoco

    d = mujoco.MjData(model)
    d.qpos[0:3] = position  # far above the ground: no contact
    d.qpos[3:7] = rotation_to_quat(rot)
    d.qpos[7:19] = np.asarray(joints).reshape(-1)
    d.qvel[0:3] = v_world
    d.qvel[3:6] = omega_b
    d.ctrl[:12] = np.asarray(joints).reshape(-1)
    d.ctrl[12:18] = thrusts
    mujoco.mj_forward(model, d)
    assert d.ncon == 0
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, m)
    acc = np.linalg.solve(m[:6, :6], d.qfrc_smooth[:6])
    return acc[0:3], acc[3:6]


def test_accelerations_agree_with_mujoco_on_sampled_states(
    twin: tuple[object, FlightModel],
) -> None:
    model, fm = twin
    rng = np.random.default_rng(7)
    lo = np.array([-0.6, -1.5, -1.5])
    hi = np.array([0.6, 0.0, 0.0])
    for _ in range(25):
        position = rng.uniform([-3.0, -3.0, 4.0], [3.0, 3.0, 8.0])
        rot = _random_rotation(rng)
        v = rng.normal(size=3)
        omega = rng.normal(scale=2.0, size=3)
        thrusts = rng.uniform(0.0, fm.rotors.thrust_max_n, 6)
        joints = rng.uniform(lo, hi, size=(4, 3))
        a_mj, alpha_mj = _mujoco_base_accelerations(model, position, rot, v, omega, thrusts, joints)
        a, alpha = fm.accelerations(rot, omega, thrusts, joints)
        assert np.allclose(a, a_mj, atol=ACCEL_TOL_M_S2), (a, a_mj)
        assert np.allclose(alpha, alpha_mj, atol=ALPHA_TOL_RAD_S2), (alpha, alpha_mj)
