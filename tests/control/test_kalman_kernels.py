"""The Kalman filter's numba kernels against the filter's equations written as full matrices:
``R exp([w dt]x)``, ``F P F^T + Q``, ``K = P H^T (H P H^T + R)^-1``."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.control.kalman import KalmanEstimator
from morphomove.control.kalman_kernels import (
    exp_into,
    gyro_predict,
    log3,
    pose_correct,
    propagate,
)
from morphomove.control.measurements import ImuMeasurement, PoseMeasurement
from morphomove.rotations import so3_exp, so3_log

I3 = np.eye(3)


def _spd(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.normal(size=(n, n))
    return a @ a.T * 1e-3 + 1e-4 * np.eye(n)


@pytest.mark.parametrize("scale", [0.0, 1e-10, 1e-3, 0.5, 2.5])
def test_exp_and_log_are_the_rotations_modules(scale: float) -> None:
    rng = np.random.default_rng(1)
    out = np.empty((3, 3))
    for w in rng.normal(0.0, scale, (50, 3)):
        exp_into(w[0], w[1], w[2], out)
        np.testing.assert_allclose(out, so3_exp(w), rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.array(log3(out)), so3_log(out), rtol=0, atol=1e-15)


def test_gyro_predict_turns_the_attitude_and_grows_its_variance() -> None:
    rng = np.random.default_rng(2)
    r0 = so3_exp(rng.normal(0.0, 0.5, 3))
    r, p_att = r0.copy(), np.full(3, 1e-6)
    gyro, dt = rng.normal(0.0, 0.4, 3), 0.004
    gyro_predict(r, p_att, gyro, dt, 1e-8, 1e-8)
    np.testing.assert_allclose(r, r0 @ so3_exp(gyro * dt), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p_att, 1e-6 + (1e-8 / dt + 1e-8) * dt**2, rtol=1e-14)


@pytest.mark.parametrize("with_accel", [True, False])
def test_propagate_is_f_p_ft_plus_q(with_accel: bool) -> None:
    rng = np.random.default_rng(3)
    x0, p0 = rng.normal(size=6), _spd(rng, 6)
    accel, dt, q = rng.normal(size=3), 0.004, 0.3
    x, p = x0.copy(), p0.copy()
    propagate(x, p, dt, accel, with_accel, q)
    f = np.block([[I3, dt * I3], [0 * I3, I3]])
    qm = q * np.kron([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]], I3)
    a = accel if with_accel else np.zeros(3)
    np.testing.assert_allclose(x, f @ x0 + np.concatenate([0.5 * dt**2 * a, dt * a]), atol=1e-15)
    np.testing.assert_allclose(p, f @ p0 @ f.T + qm, rtol=1e-12, atol=1e-18)
    assert np.array_equal(p, p.T)


def test_pose_correct_is_the_kalman_update_of_a_delayed_pose() -> None:
    rng = np.random.default_rng(4)
    x0, p0 = rng.normal(size=6), _spd(rng, 6)
    r0, p_att0 = so3_exp(rng.normal(0.0, 0.3, 3)), np.array([1e-4, 2e-4, 3e-4])
    omega, tau = rng.normal(0.0, 0.5, 3), 0.012
    z, rot = rng.normal(size=3), so3_exp(rng.normal(0.0, 0.3, 3))
    pose_var, angle_var = np.full(3, 1e-6), np.full(3, 1e-5)
    x, p, r, p_att = x0.copy(), p0.copy(), r0.copy(), p_att0.copy()
    assert pose_correct(x, p, r, p_att, omega, z, rot, tau, pose_var, angle_var)
    h = np.hstack([I3, -tau * I3])
    s = h @ p0 @ h.T + np.diag(pose_var + 1e-12)
    k = p0 @ h.T @ np.linalg.inv(s)
    np.testing.assert_allclose(x, x0 + k @ (z - h @ x0), rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(p, (np.eye(6) - k @ h) @ p0, rtol=1e-9, atol=1e-15)
    gain = p_att0 / (p_att0 + angle_var + 1e-12)
    e = so3_log(r0.T @ rot @ so3_exp(omega * tau))
    np.testing.assert_allclose(r, r0 @ so3_exp(gain * e), atol=1e-14)
    np.testing.assert_allclose(p_att, (1.0 - gain) * p_att0, rtol=1e-14)


def test_pose_correct_refuses_a_singular_innovation_and_changes_nothing() -> None:
    x, p, r, p_att = np.zeros(6), np.zeros((6, 6)), np.eye(3), np.ones(3)
    zero = np.zeros(3)
    assert not pose_correct(x, p, r, p_att, zero, zero, I3, 0.0, -np.full(3, 1e-12), zero)
    assert not x.any() and not p.any() and np.array_equal(r, I3)


def test_the_filter_runs_on_state_arrays_of_any_layout() -> None:
    """A caller that replaces a state array by a strided one gets the same numbers."""
    start = PoseMeasurement(0.0, np.zeros(3), I3, np.diag([1e-6] * 6))
    a, b = KalmanEstimator(), KalmanEstimator()
    a.reset(start)
    b.reset(start)
    b.P = np.asfortranarray(b.P)
    b.R = np.asfortranarray(b.R)
    for k in range(1, 50):
        ms = [
            ImuMeasurement(
                0.004 * k, 0.004, np.array([0.1, 0.0, 0.2]), np.array([0.0, 0.1, 9.9]), 1e-3, 1e-2
            )
        ]
        if k % 2 == 0:
            ms.append(
                PoseMeasurement(0.004 * k - 0.01, np.array([0.01, 0.0, 0.0]), I3, start.covariance)
            )
        a.step(0.004 * k, ms)
        b.step(0.004 * k, ms)
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.P, a.P, rtol=0, atol=1e-18)
