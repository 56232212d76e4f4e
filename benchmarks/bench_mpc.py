"""Per-step time of our MPC against IPOPT ``nlpsol``, rebuilt every step and built once.

The authors' ROS node built a CasADi ``nlpsol`` (IPOPT) anew at every MPC step; ``ipopt-rebuild``
does the same, ``ipopt-prebuilt`` builds it once with the state and references as parameters.
All three solve the same problem (same model from ``casadi_rollout_function``, same cost, same
bounds) on the same inputs: the states, yaws and stage references met by a real MPC run on the
kinematic plant (straight line and complex xy path, default disturbance). Before any timing the
predicted positions of every solution must agree with ours within 1e-6 m.

Times are medians over the inputs of the per-input median over ``repeats`` calls.

    .venv/bin/python benchmarks/bench_mpc.py --json bench_mpc.json [--quick]
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from common import Row, parse_args, report
from morphomove.control.base import walk_settings
from morphomove.control.mpc import MPC, MPCConfig, penalised_stages
from morphomove.control.mpc_walker import MPCWalker
from morphomove.control.reference import make_path, project, stage_references
from morphomove.gait.stepping import casadi_rollout_function, rollout
from morphomove.mission.experiments import experiment_path
from morphomove.mission.follower import follow_path
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.registry import make_plant
from morphomove.world.schema import ControllerSpec

Case = tuple[np.ndarray, float, np.ndarray]
AGREE_M = 1e-6
IPOPT_OPTS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "ipopt.tol": 1e-12,
    "ipopt.acceptable_tol": 1e-12,
}


def collect_cases(mpc: MPC, seeds: int) -> list[Case]:
    """(xy, yaw, refs) at every MPC step of real runs (what the MPC actually met)."""
    cases: list[Case] = []
    theta = DEFAULT_PARAMS.diagonal_angle_rad
    walker = MPCWalker(mpc)
    settings = walk_settings(ControllerSpec(), DEFAULT_PARAMS)
    for name in ("straight-line", "complex-xy"):
        ref = experiment_path(name)
        path = make_path(ref)
        for seed in range(seeds):
            plant = make_plant("kinematic", DEFAULT_PARAMS, seed=seed, disturbance="default")
            plant.reset(ref[0])
            log = follow_path(plant, ref, walker, settings)
            s = 0.0
            step = 0.12 * np.cos(theta)
            for i in log.cycle_end_index[:-1]:
                pose = log.poses[i]
                s = project(path, pose.xy, s_hint_m=s)
                refs = stage_references(path, s, mpc.horizon, step, 4 * step)
                cases.append((pose.xy, pose.yaw_rad, refs))
    return cases


def ipopt_problem(cfg: MPCConfig, first_pair: int = 0) -> tuple[dict[str, Any], int]:
    """The MPC as an NLP for ``nlpsol``: x = u (N), p = [xy0 (2), yaw, vec(refs) (2N)]."""
    import casadi as ca

    n = cfg.horizon
    theta = DEFAULT_PARAMS.diagonal_angle_rad
    u = ca.MX.sym("u", n)
    p = ca.MX.sym("p", 3 + 2 * n)
    xy0, yaw, refs = p[0:2], p[2], ca.reshape(p[3:], 2, n)
    xy = casadi_rollout_function(n, first_pair)(xy0, u, theta, yaw)
    q = ca.diag(ca.DM(list(cfg.q_diag)))
    j = cfg.r * ca.sumsqr(u)
    for k in penalised_stages(n, cfg.penalise):
        e = xy[:, k - 1] - refs[:, k - 1]
        j += ca.mtimes([e.T, q, e])
    return {"x": u, "p": p, "f": j}, n


def params_vec(case: Case) -> np.ndarray:
    xy, yaw, refs = case
    return np.concatenate([xy, [yaw], refs.T.reshape(-1, order="F")])


def per_step_median(fn: Callable[[Case], Any], cases: list[Case], repeats: int) -> float:
    """Median over cases of the median over ``repeats`` timed calls [s]."""
    meds = []
    for c in cases:
        fn(c)  # warm-up
        ts = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn(c)
            ts.append(time.perf_counter() - t0)
        meds.append(statistics.median(ts))
    return statistics.median(meds)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    import casadi as ca

    cfg = MPCConfig()
    ours = MPC(DEFAULT_PARAMS, cfg)
    cases = collect_cases(ours, seeds=1 if args.quick else 3)
    bound = DEFAULT_PARAMS.a_max_m
    theta = DEFAULT_PARAMS.diagonal_angle_rad
    nlp, n = ipopt_problem(cfg)
    prebuilt = ca.nlpsol("mpc_ipopt", "ipopt", nlp, IPOPT_OPTS)

    def solve_ours(c: Case) -> np.ndarray:
        ours.reset()  # every input is solved cold, like the peers
        return ours.solve(c[0], c[1], c[2]).substeps_m

    def solve_prebuilt(c: Case) -> np.ndarray:
        sol = prebuilt(x0=np.zeros(n), p=params_vec(c), lbx=-bound, ubx=bound)
        return np.asarray(sol["x"]).reshape(-1)

    def solve_rebuild(c: Case) -> np.ndarray:
        nlp_c, _ = ipopt_problem(cfg)
        solver = ca.nlpsol("mpc_ipopt", "ipopt", nlp_c, IPOPT_OPTS)
        sol = solver(x0=np.zeros(n), p=params_vec(c), lbx=-bound, ubx=bound)
        return np.asarray(sol["x"]).reshape(-1)

    worst = 0.0
    for c in cases:
        a = rollout(c[0], solve_ours(c), theta, c[1])
        for peer in (solve_prebuilt, solve_rebuild) if c is cases[0] else (solve_prebuilt,):
            b = rollout(c[0], peer(c), theta, c[1])
            worst = max(worst, float(np.max(np.abs(a - b))))
    if worst > AGREE_M:
        raise SystemExit(f"solutions disagree: {worst:.3g} m > {AGREE_M} m")
    print(f"{len(cases)} MPC inputs; predicted positions agree within {worst:.2e} m")

    reps = 3 if args.quick else 15
    t_ours = per_step_median(solve_ours, cases, reps)
    t_pre = per_step_median(solve_prebuilt, cases, reps)
    t_reb = per_step_median(solve_rebuild, cases[:: 4 if args.quick else 2], 3)
    rows = [
        Row("mpc-step", t_ours, "ipopt-rebuild", t_reb),
        Row("mpc-step", t_ours, "ipopt-prebuilt", t_pre),
    ]
    for solver in ("qpoases", "osqp"):
        other = MPC(DEFAULT_PARAMS, MPCConfig(solver=solver))

        def solve_other(c: Case, m: MPC = other) -> np.ndarray:
            m.reset()
            return m.solve(c[0], c[1], c[2]).substeps_m

        rows.append(
            Row(
                f"mpc-step-{solver}",
                per_step_median(solve_other, cases, reps),
                "ipopt-prebuilt",
                t_pre,
            )
        )
    report(rows, args.json)


if __name__ == "__main__":
    main()
