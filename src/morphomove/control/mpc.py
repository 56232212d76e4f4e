"""The MPC path follower of paper Section V-B, built once and solved as a small box QP.

Problem (one gait cycle ahead; stage ``k`` = after sub-step ``k``)
---------------------------------------------------------------
State ``p = (x, y)`` in the world; input ``u_k`` = signed length of sub-step ``k`` (``k = 1..N``,
pairs alternating from ``first_pair``), model eqs. (X)/(Y) as written once in
:func:`morphomove.gait.stepping.substep_displacement` and turned into CasADi by
:func:`~morphomove.gait.stepping.casadi_rollout_function`::

    min_u  sum_{k in P} ||p_k(u) - r_k||^2_Q  +  R sum_{k=1..N} u_k^2
    s.t.   p_k = p_0 + sum_{j<=k} u_j R(yaw) d_{pair(j)},     |u_k| <= b

with ``Q = diag(3, 3)``, ``R = 0.2``, ``N = 3`` (paper Table II; ``controller:`` in the scenario).

Which predicted positions are penalised (``P``)
    The paper's sum runs over ``x_u(k), k = 0..N-1``; ``x_u(0)`` is the measured state and does
    not depend on ``u``, and ``u(N-1)`` then acts on no penalised state. We penalise the
    positions **at the end of each gait cycle inside the horizon**: ``P = {2, 4, ...} <= N``
    (``P = {1}`` when ``N = 1``), the state ``x(k)`` of eq. (X), reached after both pairs have
    stepped. Mid-cycle positions (odd ``k``) carry the gait's inherent zig-zag of
    ``a sin(theta)`` (8.5 cm for 0.12 m sub-steps): penalising them too (``penalise="all"``)
    makes the controller centre the zig-zag on the path, i.e. walk with its cycle-end positions
    offset from the path by about half the zig-zag (the errors of both choices are in
    docs/results/twin.md, "The MPC's stage cost"). For ``N = 3`` the third input enters only
    through ``R`` and comes out 0, exactly as in the paper's literal sum.

How the bound maps onto the diagonal sub-steps
    ``b`` bounds each sub-step's length **along its own diagonal**: ``|u_k| <= a_max`` with
    ``a_max = sqrt((l_F + l_T)^2 - H^2)`` (eq. amax), the stroke of the stance feet, which is the
    body's displacement along that diagonal. Its x-component is then at most
    ``a_max cos(theta)``. The authors' code used the tighter ``|u_k| <= a_max cos(theta)``;
    ``bound_m`` selects it.

Solver
    With ``Q`` isotropic, ``p_k - p_0 = R(yaw) D_k u`` and ``D_k^T R^T Q R D_k = q D_k^T D_k``: the
    Hessian does not depend on the yaw (nor on the state or reference); it is checked
    numerically once and then passed as a constant. The QP data ``g`` (from the CasADi rollout),
    the box-QP solve with CasADi's ``conic`` interface (DAQP by default: an exact dual
    active-set method, silent, as fast as qpOASES here; ``solver`` picks another plugin) and the
    predicted positions (the same rollout at the solution) form **one** CasADi ``Function``,
    built once per pair order. A step calls it with the state, yaw, references and the warm
    start (the previous solution shifted by the applied sub-steps, passed as the solver's initial
    guess ``x0``; plugins that keep their own working set may not use it).
    ``benchmarks/bench_mpc.py`` compares it with IPOPT ``nlpsol`` built anew every step (as the
    authors' ROS node did) and built once; its timings are in docs/results/benchmarks.md, "MPC".

Failure
    Every solution is checked independently of the solver: finite, and optimal for the box QP
    (projected-gradient residual ``|u - clip(u - (H u + g))| <= 1e-7``). A solution failing the
    check raises
    :class:`~morphomove.errors.ControlError` (``on_failure="raise"``, the default), or, with
    ``on_failure="hold"``, returns all-zero sub-steps (hold still: the feet step in place) with
    ``status = "fallback_hold"``. Never a NaN step. A non-finite state or reference always raises.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.mpc_config import (
    SUPPORTED_SOLVERS,
    MPCConfig,
    OnFailure,
    Penalise,
    penalised_stages,
)
from morphomove.errors import ControlError, ParameterError
from morphomove.gait.stepping import casadi_rollout_function
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams

__all__ = [
    "KKT_TOL",
    "MPC",
    "SUPPORTED_SOLVERS",
    "MPCConfig",
    "MPCStep",
    "OnFailure",
    "Penalise",
    "penalised_stages",
]


@dataclass(frozen=True, eq=False)
class MPCStep:
    """One MPC solve.

    Attributes
    ----------
    substeps_m : (N,) optimal signed sub-step lengths [m] (within the bound)
    u_raw_m : (N,) the QP solver's own answer before the final clip to the bound [m] (what the
        bound tests check: the clip only removes rounding, at most 1e-7 past the bound, or the
        optimality check would have failed); NaN-able on a ``fallback_hold``
    predicted_m : (N, 2) predicted positions after each sub-step [m] (stepping model)
    solve_time_s : wall time of the whole step (set parameters, solve, predict) [s]
    status : ``"solved"`` or ``"fallback_hold"``
    first_pair : the pair performing sub-step 1
    cost : optimal cost without its constant term (``0.5 u^T H u + g^T u``)
    """

    substeps_m: NDArray[np.float64]
    predicted_m: NDArray[np.float64]
    solve_time_s: float
    status: str
    first_pair: int
    cost: float
    u_raw_m: NDArray[np.float64]


class _QP:
    """The QP for one pair order, fused into one CasADi ``Function`` (built once).

    ``fn(xy0 (2), yaw, refs (2, N), u_warm (N)) -> (u (N), g (N), xy (2, N))``: the QP data from
    the CasADi rollout, the conic solve warm-started at ``u_warm``, and the predicted positions
    from the same rollout. ``h`` is the (constant) Hessian for the optimality check.
    """

    def __init__(self, cfg: MPCConfig, theta: float, first_pair: int, bound_m: float) -> None:
        n = cfg.horizon
        xy0 = ca.SX.sym("xy0", 2)
        yaw = ca.SX.sym("yaw")
        refs = ca.SX.sym("refs", 2, n)
        u = ca.SX.sym("u", n)
        f = casadi_rollout_function(n, first_pair)
        xy = f(xy0, u, theta, yaw)
        q = ca.diag(ca.DM(list(cfg.q_diag)))
        cost = cfg.r * ca.sumsqr(u)
        for k in penalised_stages(n, cfg.penalise):
            e = xy[:, k - 1] - refs[:, k - 1]
            cost += ca.mtimes([e.T, q, e])
        hess, grad = ca.hessian(cost, u)
        g0 = ca.substitute(grad, u, ca.DM.zeros(n))
        data = ca.Function("mpc_qp_data", [xy0, yaw, refs], [hess, g0])
        # H = 2 (sum_k D_k^T R(yaw)^T Q R(yaw) D_k + R I): with isotropic Q it does not depend on
        # the yaw, the state or the reference. The SX expression still holds cos^2 + sin^2, so
        # check numerically and then pass H as a constant.
        probe = [np.asarray(data([0.3, -0.2], y, np.ones((2, n)))[0]) for y in (0.0, 1.0, -2.5)]
        self.h_const = bool(all(np.max(np.abs(p - probe[0])) < 1e-12 for p in probe))
        self.h = probe[0]
        opts: dict[str, Any] = {"error_on_fail": False}
        if cfg.solver == "qpoases":
            opts.update({"printLevel": "none", "sparse": False})
        elif cfg.solver == "osqp":
            opts.update({"osqp": {"verbose": False, "eps_abs": 1e-10, "eps_rel": 1e-10}})
        elif cfg.solver == "qrqp":
            opts.update({"print_iter": False, "print_header": False, "print_info": False})
        try:
            self.solver = ca.conic(
                "mpc_qp",
                cfg.solver,
                {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity(0, n)},
                opts,
            )
        except RuntimeError as exc:
            raise ParameterError(
                f"CasADi cannot build QP solver {cfg.solver!r}: {str(exc).splitlines()[0]}",
                "controller.solver",
            ) from None
        mx_xy0 = ca.MX.sym("xy0", 2)
        mx_yaw = ca.MX.sym("yaw")
        mx_refs = ca.MX.sym("refs", 2, n)
        mx_warm = ca.MX.sym("u_warm", n)
        h_mx, g_mx = data(mx_xy0, mx_yaw, mx_refs)
        h_use = ca.DM(self.h) if self.h_const else h_mx
        sol = self.solver(
            h=h_use, g=g_mx, lbx=ca.DM.ones(n) * -bound_m, ubx=ca.DM.ones(n) * bound_m, x0=mx_warm
        )
        outs = [sol["x"], g_mx, f(mx_xy0, sol["x"], theta, mx_yaw)]
        if not self.h_const:
            outs.append(h_mx)
        self.fn = ca.Function("mpc_step", [mx_xy0, mx_yaw, mx_refs, mx_warm], outs)


class MPC:
    """The MPC follower's optimiser: build once (:meth:`__init__`), then :meth:`solve` per cycle.

    Parameters
    ----------
    params : robot parameters (diagonal angle theta, a_max)
    config : MPC settings
    """

    def __init__(
        self, params: MorphoGearParams = DEFAULT_PARAMS, config: MPCConfig | None = None
    ) -> None:
        self.params = params
        self.config = config if config is not None else MPCConfig()
        self.theta = params.diagonal_angle_rad
        self.bound_m = self.config.bound_m if self.config.bound_m is not None else params.a_max_m
        self._qps = (
            _QP(self.config, self.theta, 0, self.bound_m),
            _QP(self.config, self.theta, 1, self.bound_m),
        )
        n = self.config.horizon
        self._warm = [np.zeros(n), np.zeros(n)]
        self._lb = np.full(n, -self.bound_m)
        self._ub = np.full(n, self.bound_m)

    @property
    def horizon(self) -> int:
        """N, the number of predicted sub-steps."""
        return self.config.horizon

    def reset(self) -> None:
        """Forget the warm start."""
        self._warm = [np.zeros(self.horizon), np.zeros(self.horizon)]

    def solve(
        self,
        xy_m: ArrayLike,
        yaw_rad: float,
        refs_m: ArrayLike,
        first_pair: int = 0,
        applied: int = 2,
    ) -> MPCStep:
        """Optimal sub-steps from position ``xy_m`` (2,) and yaw towards ``refs_m`` (N, 2).

        ``applied`` is how many sub-steps the caller will execute (for the warm-start shift).

        Raises
        ------
        ControlError
            Non-finite inputs, or a failed solve with ``on_failure="raise"``.
        """
        t0 = time.perf_counter()
        n = self.horizon
        xy = np.asarray(xy_m, dtype=float).reshape(2)
        refs = np.asarray(refs_m, dtype=float).reshape(n, 2)
        if not (np.all(np.isfinite(xy)) and math.isfinite(yaw_rad) and np.all(np.isfinite(refs))):
            raise ControlError(
                f"MPC got a non-finite state or reference: xy={xy.tolist()}, yaw={yaw_rad}"
            )
        pair = first_pair % 2
        qp = self._qps[pair]
        out = qp.fn(xy, yaw_rad, refs.T, self._warm[pair])
        u = np.asarray(out[0], dtype=float).reshape(-1)
        u_raw = u.copy()
        g = np.asarray(out[1], dtype=float).reshape(-1)
        pred = np.asarray(out[2], dtype=float).T
        h = qp.h if qp.h_const else np.asarray(out[3], dtype=float)
        status = "solved"
        residual = _kkt_residual(u, h, g, self.bound_m)
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(pred)) and residual <= KKT_TOL):
            if self.config.on_failure == "raise":
                raise ControlError(
                    f"MPC QP solve failed ({self.config.solver}): solution {u.tolist()} is not "
                    f"optimal (projected-gradient residual {residual:.3g}) at xy={xy.tolist()}, "
                    f"yaw={yaw_rad:.4f}; set controller on_failure: hold to stand still instead"
                )
            u = np.zeros(n)
            pred = np.tile(xy, (n, 1))
            status = "fallback_hold"
        u = np.clip(u, self._lb, self._ub)
        shift = min(max(applied, 0), n)
        self._warm[pair] = np.concatenate([u[shift:], np.zeros(shift)])
        cost = float(0.5 * u @ h @ u + g @ u)
        return MPCStep(u, pred, time.perf_counter() - t0, status, pair, cost, u_raw)


KKT_TOL = 1e-7
"""Largest accepted projected-gradient residual of a QP solution (in the cost's units / m)."""


def _kkt_residual(
    u: NDArray[np.float64], h: NDArray[np.float64], g: NDArray[np.float64], bound: float
) -> float:
    """``max |u - clip(u - (H u + g), -b, b)|``: zero exactly at the box QP's optimum."""
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(g))):
        return math.inf
    grad = h @ u + g
    return float(np.max(np.abs(u - np.clip(u - grad, -bound, bound))))
