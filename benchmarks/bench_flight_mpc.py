"""Flight NMPC solve time per step over twin flights, against IPOPT on the same problems.

The MPC (``mpc``, :mod:`morphomove.control.flight.mpc`: Gauss-Newton real-time iteration, one
HPIPM QP per step) flies a climb and a 2 m straight line in the MuJoCo twin with the default
hardware imperfections; every solve's wall time is recorded. The peer, IPOPT (``nlpsol``,
built once, exact Hessian, solved to convergence), is then given every problem the MPC met
(the same parameter vector: state, reference, limbs, integral) and the same warm start.
Rows: ``flight-mpc-step`` (medians) and ``flight-mpc-step-p99`` (99th percentiles) of the wall
time, the same of the solving thread's CPU time (``-cpu``: the wall time less what other
processes took from it on a shared machine). Target: median <= 5 ms, p99 <= 10 ms (wall) at the
50 Hz solve rate.

    .venv/bin/python benchmarks/bench_flight_mpc.py --json bench_flight_mpc.json [--quick]
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from common import Row, parse_args, report
from morphomove.control.commands import FlyCommand
from morphomove.control.flight import FlightMPC, FlightMPCConfig
from morphomove.mission.flight import fly
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.twin.plant import TwinPlant

TARGET_MEDIAN_S = 0.005
TARGET_P99_S = 0.010
PATH_M = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [2.0, 0.0, 1.0]])


def fly_and_record(seed: int) -> tuple[FlightMPC, list[tuple[np.ndarray, np.ndarray]]]:
    """Fly the MPC in the twin; return it and every (parameters, warm start) it solved."""
    plant = TwinPlant(DEFAULT_PARAMS, seed=seed, disturbance="default")
    plant.reset(np.zeros(2))
    mpc = FlightMPC(plant.vehicle, plant.rotors)
    problems: list[tuple[np.ndarray, np.ndarray]] = []
    guess = mpc._initial_guess

    def recorded(p: np.ndarray) -> np.ndarray:
        z = guess(p)
        problems.append((p.copy(), z.copy()))
        return z

    mpc._initial_guess = recorded  # type: ignore[method-assign]
    fly(plant, FlyCommand(PATH_M, land=True), mpc)
    return mpc, problems


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    seeds = 1 if args.quick else 3
    ours: list[float] = []
    cpu: list[float] = []
    problems: list[tuple[np.ndarray, np.ndarray]] = []
    failures = 0
    for seed in range(seeds):
        mpc, met = fly_and_record(seed)
        ours += mpc.solve_times_s
        cpu += [s.cpu_s for s in mpc.solves]
        problems += met
        failures += mpc.failures
    peer = FlightMPC(mpc.vehicle, mpc.rotors, FlightMPCConfig(solver="ipopt"))
    step = 10 if args.quick else 3
    peer_times: list[float] = []
    peer_cpu: list[float] = []
    gaps: list[float] = []
    nu = mpc.rotors.count
    for p, z in problems[::step]:
        t0, c0 = time.perf_counter(), time.thread_time()
        sol: Any = peer.solver(
            x0=z, p=p, lbg=peer._lbg, ubg=peer._ubg, lbx=peer._lbz, ubx=peer._ubz
        )
        peer_times.append(time.perf_counter() - t0)
        peer_cpu.append(time.thread_time() - c0)
        u_peer = np.asarray(sol["x"]).reshape(-1)[:nu]
        u_ours = np.asarray(mpc._gauss_newton_step(z, p)[0])[:nu]
        gaps.append(float(np.max(np.abs(u_peer - u_ours))))
    med, p99 = float(np.median(ours)), float(np.percentile(ours, 99))
    print(
        f"{len(ours)} MPC solves over {seeds} flights, {failures} failed; IPOPT on "
        f"{len(peer_times)} of them; first-stage thrusts: median gap {np.median(gaps):.3f} N "
        f"(one Gauss-Newton step vs converged)"
    )
    print(
        f"target median <= {TARGET_MEDIAN_S * 1e3:.0f} ms: {med * 1e3:.2f} ms "
        f"({'met' if med <= TARGET_MEDIAN_S else 'MISSED'}); p99 <= {TARGET_P99_S * 1e3:.0f} ms: "
        f"{p99 * 1e3:.2f} ms ({'met' if p99 <= TARGET_P99_S else 'MISSED'})"
    )
    rows = [
        Row("flight-mpc-step", med, "ipopt", float(np.median(peer_times))),
        Row("flight-mpc-step-p99", p99, "ipopt", float(np.percentile(peer_times, 99))),
        Row("flight-mpc-step-cpu", float(np.median(cpu)), "ipopt", float(np.median(peer_cpu))),
        Row(
            "flight-mpc-step-cpu-p99",
            float(np.percentile(cpu, 99)),
            "ipopt",
            float(np.percentile(peer_cpu, 99)),
        ),
    ]
    report(rows, args.json)


if __name__ == "__main__":
    main()
