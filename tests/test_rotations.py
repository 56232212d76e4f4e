"""The rotation helpers of :mod:`morphomove.rotations`: exp and log are inverse, the quaternion
conversions round-trip, products and rotations agree with the matrices, and the CasADi form of
the quaternion-to-matrix formula gives the NumPy form's numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove import rotations as rot


def _random_rotations(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rot.so3_exp(rng.uniform(-1.0, 1.0, 3) * rng.uniform(0.0, 3.0)) for _ in range(n)]


def test_so3_exp_of_log_is_the_rotation() -> None:
    for r in _random_rotations(50):
        np.testing.assert_allclose(rot.so3_exp(rot.so3_log(r)), r, atol=1e-12)


def test_so3_log_of_exp_is_the_vector_below_pi() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        axis = rng.normal(size=3)
        w = axis / np.linalg.norm(axis) * rng.uniform(0.0, 3.0)
        np.testing.assert_allclose(rot.so3_log(rot.so3_exp(w)), w, atol=1e-9)
    np.testing.assert_array_equal(rot.so3_exp(np.zeros(3)), np.eye(3))
    np.testing.assert_array_equal(rot.so3_log(np.eye(3)), np.zeros(3))


def test_so3_exp_is_a_rotation_and_skew_is_the_cross_product() -> None:
    rng = np.random.default_rng(2)
    for r in _random_rotations(20):
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(rot.skew(a) @ b, np.cross(a, b), atol=1e-12)
        np.testing.assert_array_equal(rot.cross3(a, b), np.cross(a, b))
        np.testing.assert_array_equal(rot.vee(rot.skew(a)), a)


def test_elementary_rotations() -> None:
    a = 0.7
    np.testing.assert_allclose(rot.rot_z(a), rot.so3_exp(np.array([0.0, 0.0, a])), atol=1e-12)
    np.testing.assert_allclose(rot.rot_neg_y(a), rot.so3_exp(np.array([0.0, -a, 0.0])), atol=1e-12)
    assert rot.yaw_of(rot.rot_z(a)) == pytest.approx(a)


def test_euler_zyx_reads_back_the_angles() -> None:
    yaw, roll, pitch = 0.4, -0.2, 0.3
    r = (
        rot.rot_z(yaw)
        @ rot.so3_exp(np.array([0.0, pitch, 0.0]))
        @ rot.so3_exp(np.array([roll, 0.0, 0.0]))
    )
    assert rot.euler_zyx(r) == pytest.approx((yaw, roll, pitch))


def test_quaternion_round_trips() -> None:
    for r in _random_rotations(50, seed=3):
        q = rot.rotation_to_quat(r)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        assert q[0] >= 0.0
        np.testing.assert_allclose(rot.quat_to_rotation(q), r, atol=1e-12)
    rng = np.random.default_rng(4)
    for _ in range(50):
        q = rng.normal(size=4)
        q = q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)
        np.testing.assert_allclose(rot.rotation_to_quat(rot.quat_to_rotation(q)), q, atol=1e-12)


def test_quaternion_product_and_rotation_agree_with_the_matrices() -> None:
    rng = np.random.default_rng(5)
    rs = _random_rotations(20, seed=6)
    for a, b in zip(rs[:10], rs[10:], strict=True):
        qa, qb = rot.rotation_to_quat(a), rot.rotation_to_quat(b)
        np.testing.assert_allclose(rot.quat_to_rotation(rot.quat_mul(qa, qb)), a @ b, atol=1e-12)
        v = rng.normal(size=3)
        np.testing.assert_allclose(rot.quat_rotate(qa, v), a @ v, atol=1e-12)
        np.testing.assert_allclose(rot.quat_mul(qa, rot.quat_conj(qa)), [1, 0, 0, 0], atol=1e-12)


def test_quaternions_of_euler_angles_and_yaw() -> None:
    yaw, roll, pitch = 0.4, -0.2, 0.3
    q = rot.quat_from_rpy(roll, pitch, yaw)
    np.testing.assert_allclose(
        rot.euler_zyx(rot.quat_to_rotation(q)), (yaw, roll, pitch), atol=1e-12
    )
    np.testing.assert_allclose(rot.quat_yaw(yaw), rot.quat_from_rpy(0.0, 0.0, yaw), atol=1e-15)
    stack = rot.quat_from_rpy(np.zeros(3), np.zeros(3), np.array([0.0, 1.0, 2.0]))
    assert stack.shape == (3, 4)
    np.testing.assert_array_equal(rot.ros_quat(stack)[:, 3], stack[:, 0])
    np.testing.assert_allclose(
        rot.quat_axis(0, math.pi / 2), [math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0]
    )


def test_numpy_and_casadi_quaternion_forms_agree() -> None:
    ca = pytest.importorskip("casadi")
    from morphomove.control.flight.dynamics import quat_to_rotation as flight_quat_to_rotation

    sym = ca.SX.sym("q", 4)
    f = ca.Function("r", [sym], [flight_quat_to_rotation(sym)])
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        want = rot.quat_to_rotation(q)
        np.testing.assert_allclose(np.asarray(f(q)), want, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(flight_quat_to_rotation(q), want)
