import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from morphomove.control.mpc import MPC, MPCConfig, penalised_stages
from morphomove.errors import ControlError, ParameterError
from morphomove.gait.stepping import pair_signs, rollout
from morphomove.robot import DEFAULT_PARAMS

THETA = DEFAULT_PARAMS.diagonal_angle_rad
A_MAX = DEFAULT_PARAMS.a_max_m
MPC3 = MPC(DEFAULT_PARAMS)
MPC5_ALL = MPC(DEFAULT_PARAMS, MPCConfig(horizon=5, penalise="all"))


def reference_solution(xy, yaw, refs, n, stages, q=3.0, r=0.2, first_pair=0, bound=A_MAX):
    """The same QP as a bounded least-squares problem, built by hand with NumPy."""
    signs = pair_signs(n, first_pair)
    dirs = np.array([[math.cos(yaw + s * THETA), math.sin(yaw + s * THETA)] for s in signs])
    rows, rhs = [], []
    for k in stages:
        a = np.zeros((2, n))
        a[:, :k] = dirs[:k].T
        rows.append(math.sqrt(q) * a)
        rhs.append(math.sqrt(q) * (refs[k - 1] - xy))
    rows.append(math.sqrt(r) * np.eye(n))
    rhs.append(np.zeros(n))
    res = lsq_linear(np.vstack(rows), np.concatenate(rhs), bounds=(-bound, bound), tol=1e-14)
    return res.x


def test_penalised_stages():
    assert penalised_stages(3) == (2,)
    assert penalised_stages(4) == (2, 4)
    assert penalised_stages(1) == (1,)
    assert penalised_stages(3, "all") == (1, 2, 3)


def test_hessian_does_not_depend_on_yaw_with_isotropic_q():
    # private on purpose: the constant Hessian is an internal choice with no public trace
    assert MPC3._qps[0].h_const
    assert not MPC(DEFAULT_PARAMS, MPCConfig(q_diag=(3.0, 1.0)))._qps[0].h_const


def test_straight_line_hand_solution():
    """Stage-2 reference 2 s cos(theta) ahead: u1 = u2 = q s / (q + r), u3 = 0 (only R)."""
    s = 0.12
    step = s * math.cos(THETA)
    refs = np.array([[step, 0.0], [2 * step, 0.0], [3 * step, 0.0]])
    res = MPC3.solve([0.0, 0.0], 0.0, refs)
    np.testing.assert_allclose(res.substeps_m, [3 * s / 3.2, 3 * s / 3.2, 0.0], atol=1e-9)
    assert res.status == "solved" and res.solve_time_s > 0


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-5, 5),
    st.floats(-5, 5),
    st.floats(-math.pi, math.pi),
    st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
    st.integers(0, 1),
)
def test_bounds_optimality_and_predictions(x, y, yaw, offs, first_pair):
    xy = np.array([x, y])
    refs = xy + np.array(offs).reshape(3, 2)
    res = MPC3.solve(xy, yaw, refs, first_pair=first_pair)
    u = res.substeps_m
    # the solver's own answer (before MPC.solve's final clip) respects the bound: the clip
    # cannot hide a QP built without it
    assert np.all(np.isfinite(res.u_raw_m)) and np.all(np.abs(res.u_raw_m) <= A_MAX + 1e-9)
    np.testing.assert_allclose(u, res.u_raw_m, rtol=0, atol=1e-9)
    # the CasADi prediction equals the NumPy stepping model
    np.testing.assert_allclose(
        res.predicted_m, rollout(xy, u, THETA, yaw, first_pair)[1:], atol=1e-10
    )
    ref_u = reference_solution(xy, yaw, refs, 3, (2,), first_pair=first_pair)
    np.testing.assert_allclose(u, ref_u, atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.lists(st.floats(-2.0, 2.0), min_size=10, max_size=10),
)
def test_horizon_five_all_stages_agrees_with_reference(yaw, offs):
    refs = np.array(offs).reshape(5, 2)
    res = MPC5_ALL.solve([0.0, 0.0], yaw, refs)
    assert np.all(np.abs(res.u_raw_m) <= A_MAX + 1e-9)
    ref_u = reference_solution(np.zeros(2), yaw, refs, 5, (1, 2, 3, 4, 5))
    np.testing.assert_allclose(res.substeps_m, ref_u, atol=1e-6)


def test_far_reference_is_held_by_the_qp_bound_not_by_the_clip():
    """The raw QP answer sits on the bound; a QP built with a wider bound would go past it."""
    far = [[5.0, 0.0]] * 3
    res = MPC3.solve([0.0, 0.0], 0.0, far)
    np.testing.assert_allclose(res.u_raw_m[:2], [A_MAX, A_MAX], atol=1e-9)
    wide = MPC(DEFAULT_PARAMS, MPCConfig(bound_m=10.0)).solve([0.0, 0.0], 0.0, far)
    assert np.max(np.abs(wide.u_raw_m)) > A_MAX + 0.1  # so the bound check above can fail


def test_authors_bound_a_max_cos_theta():
    b = A_MAX * math.cos(THETA)
    m = MPC(DEFAULT_PARAMS, MPCConfig(bound_m=b))
    res = m.solve([0.0, 0.0], 0.0, [[5.0, 0.0]] * 3)
    np.testing.assert_allclose(res.substeps_m[:2], [b, b])


def test_other_qp_solvers_agree():
    refs = np.array([[0.1, 0.05], [0.2, -0.03], [0.3, 0.0]])
    base = MPC3.solve([0.0, 0.01], 0.2, refs).substeps_m
    for solver in ("qrqp", "osqp"):
        u = MPC(DEFAULT_PARAMS, MPCConfig(solver=solver)).solve([0.0, 0.01], 0.2, refs).substeps_m
        np.testing.assert_allclose(u, base, atol=1e-6)


class _Broken:
    def __call__(self, *args):
        return [np.full(3, np.nan), np.zeros(3), np.zeros((2, 3))]


def test_forced_solver_failure_raises_control_error():
    m = MPC(DEFAULT_PARAMS)
    # private on purpose: the fault is injected into the compiled QP function itself
    m._qps[0].fn = _Broken()
    with pytest.raises(ControlError, match="on_failure"):
        m.solve([0.0, 0.0], 0.0, np.zeros((3, 2)))


def test_forced_solver_failure_can_hold_still():
    m = MPC(DEFAULT_PARAMS, MPCConfig(on_failure="hold"))
    # private on purpose: the fault is injected into the compiled QP function itself
    m._qps[0].fn = _Broken()
    res = m.solve([1.0, 2.0], 0.0, np.ones((3, 2)))
    assert res.status == "fallback_hold"
    np.testing.assert_array_equal(res.substeps_m, np.zeros(3))
    np.testing.assert_array_equal(res.predicted_m, [[1.0, 2.0]] * 3)


def test_suboptimal_solution_is_caught():
    """A finite but wrong answer (e.g. a solver stopping early) fails the optimality check."""
    m = MPC(DEFAULT_PARAMS)
    # private on purpose: the fault is injected into the compiled QP function itself
    real = m._qps[0].fn

    def early_stop(*args):
        out = real(*args)
        return [out[0] * 0.5, out[1], out[2]]

    m._qps[0].fn = early_stop
    with pytest.raises(ControlError, match="not optimal"):
        m.solve([0.0, 0.0], 0.0, [[0.1, 0.0], [0.2, 0.0], [0.3, 0.0]])


def test_non_finite_state_raises():
    with pytest.raises(ControlError, match="non-finite"):
        MPC3.solve([np.nan, 0.0], 0.0, np.zeros((3, 2)))


def test_bad_config_is_a_parameter_error():
    for bad in (0, 1, True, 2.0):
        with pytest.raises(ParameterError, match=r"controller\.horizon"):
            MPCConfig(horizon=bad)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"controller\.solver"):
        MPC(DEFAULT_PARAMS, MPCConfig(solver="no-such-solver"))
