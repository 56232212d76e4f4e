"""Speed of the MuJoCo digital twin against real time: walking and flying.

Rows (``benchmarks/common.py`` contract), each with the defaults (the twin's default servo and
disturbance level, ``mocap`` sensing) on the real robot's command path (``stack``, the
default) and again on the ``ideal`` one (``-ideal`` rows; the continuous joint schedule every
4 ms control tick):

* ``twin-walk``: stand up (0.6 s settle), then 4 gait cycles of 0.12 m sub-steps, one command
  each, walking on from one to the next as in a mission (the walk's lead-in and lead-out
  included; on ``stack`` with the holds between cycles: about 11 s of simulated walking);
* ``twin-fly``: stand up, take off, climb 1.8 m, fly 1.7 m, descend and land (about 15 s).
* ``estimator-step``: one control tick of the ``mocap`` sensor's Kalman filter
  (:class:`~morphomove.control.estimation.KalmanEstimator`): a 250 Hz IMU reading every tick, a
  120 Hz pose every other tick, replayed over 2650 ticks (the ideal twin-walk case's count)
  from a seeded generator; ``ours_s`` per tick, ``peer = "tick-4ms"`` the control tick it must
  fit in, so the ratio is the share of the tick's real-time budget the filter takes.

``ours_s`` is the median wall time of one run, ``peer = "real-time"`` and ``peer_s`` the
simulated duration of that run, so ``ratio = wall / simulated`` is the inverse real-time factor
(0.1 = ten times faster than real time); each ``-cpu`` row is the same run timed in the
process's CPU time instead of the wall time. The JSON's ``realtime_factor`` maps each twin row
to ``peer_s / ours_s`` (simulated over wall or CPU time). The model is built once, outside the
timing; every timed run starts with ``reset`` (model apart from state). Pin it to one core to
compare (``taskset -c 0``; child processes inherit the pinning):

    .venv/bin/python benchmarks/bench_twin.py --json bench_twin.json [--quick] [--baseline REV]

``--baseline REV`` (a git revision of this repository, e.g. ``main``) times the same cases on
that revision's package beside this one's, in the same run: ``git archive REV src`` is unpacked
into a temporary folder and every case runs in child processes of this script, one with that
``src`` first on the path and one with this checkout's, in alternating order over
:data:`ROUNDS` rounds of half the repeats each (so a change of the machine's load hits both
alike); each row's time is the median over all rounds. The baseline's rows carry the suffix
``@REV`` (a commit id shortened), the JSON's ``baseline`` maps each twin row to the baseline's
real-time factor and ``speedup`` to our factor over the baseline's. The JSON's ``load`` gives
the load average (1, 5, 15 min) before and after the measurement and the cores this process
may run on.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np

from common import Row, machine, report
from morphomove.control.commands import FlyCommand, WalkCommand
from morphomove.control.estimation import so3_exp
from morphomove.control.kalman import KalmanEstimator
from morphomove.control.measurements import ImuMeasurement, Measurement, PoseMeasurement
from morphomove.io import write_json
from morphomove.mission.flight import fly
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.twin.physics import TwinConfig
from morphomove.sim.twin.plant import TwinPlant

WALL = ((3.5, 0.0, 0.0), (3.8, 4.0, 1.2))
FLY_PATH = np.array([[2.8, 2.0, 0.0], [2.8, 2.0, 1.8], [4.5, 2.0, 1.8], [4.5, 2.0, 0.0]])
TICK_S = 0.004
N_TICKS = 2650
ROUNDS = 2
"""Rounds of child runs per source tree with ``--baseline``."""
HERE = Path(__file__).resolve().parent


def estimator_stream(seed: int = 0) -> list[tuple[float, list[Measurement]]]:
    """``(t, measurements)`` of :data:`N_TICKS` control ticks: an IMU reading each tick (body
    nearly level, small rates), a pose of 1 mm / 0.5 mrad noise 12 ms old every other tick."""
    rng = np.random.default_rng(seed)
    cov = np.diag([1e-6] * 3 + [2.5e-7] * 3)
    out: list[tuple[float, list[Measurement]]] = []
    for k in range(1, N_TICKS + 1):
        t = k * TICK_S
        gyro = rng.normal(0.0, 0.05, 3)
        accel = rng.normal(0.0, 0.2, 3) + np.array([0.0, 0.0, 9.81])
        ms: list[Measurement] = [ImuMeasurement(t, TICK_S, gyro, accel, 1e-3, 1e-2)]
        if k % 2 == 0:
            rot = so3_exp(rng.normal(0.0, 0.01, 3))
            ms.append(PoseMeasurement(t - 0.012, rng.normal(0.0, 0.01, 3), rot, cov))
        out.append((t, ms))
    return out


def case_times(repeats: int) -> dict[str, tuple[list[float], float]]:
    """Every case's run times [s] (``repeats`` each, after one warm-up) and the simulated
    duration [s] (the peer: the tick for ``estimator-step``): the twin's walking and flying on
    both command paths, in wall and in CPU time (``-cpu``), and the filter's tick."""
    out: dict[str, tuple[list[float], float]] = {}
    for path, suffix in (("stack", ""), ("ideal", "-ideal")):
        plant = TwinPlant(DEFAULT_PARAMS, [WALL], seed=0, config=TwinConfig(command_path=path))

        def walk(plant: TwinPlant = plant) -> None:
            plant.reset(np.array([1.0, 2.0, 0.0]))
            for k in range(4):
                plant.walk(WalkCommand(np.array([0.12, 0.12]), 0, final=k == 3))

        def flight(plant: TwinPlant = plant) -> None:
            plant.reset(FLY_PATH[0])
            fly(plant, FlyCommand(FLY_PATH), None)

        for case, fn in (("twin-walk", walk), ("twin-fly", flight)):
            fn()  # warm-up
            wall = run_times(fn, repeats, time.perf_counter)
            simulated = float(plant.data.time)  # reset zeroes the clock: one run's duration
            out[case + suffix] = (wall, simulated)
            out[case + suffix + "-cpu"] = (run_times(fn, repeats, time.process_time), simulated)
    stream = estimator_stream()
    start = PoseMeasurement(0.0, np.zeros(3), np.eye(3), np.diag([1e-6] * 6))

    def estimate() -> None:
        est = KalmanEstimator()
        est.reset(start)
        for t, ms in stream:
            est.step(t, ms)

    estimate()
    out["estimator-step"] = (
        [t / len(stream) for t in run_times(estimate, repeats, time.perf_counter)],
        TICK_S,
    )
    return out


def run_times(fn: Callable[[], object], repeats: int, clock: Callable[[], float]) -> list[float]:
    """``repeats`` times of ``fn()`` on ``clock`` [s] (``time.process_time``: the process's CPU
    time, on a shared machine less sensitive to the other processes than the wall time)."""
    times = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return times


def rows_of(times: dict[str, tuple[list[float], float]], suffix: str = "") -> list[Row]:
    """One row per case: the median time against real time (the tick for the filter)."""
    rows = []
    for case, (ts, peer_s) in times.items():
        peer = "tick-4ms" if case == "estimator-step" else "real-time"
        rows.append(Row(case + suffix, statistics.median(ts), peer, peer_s))
    return rows


def child_times(src: Path, repeats: int) -> dict[str, tuple[list[float], float]]:
    """:func:`case_times` in a child process of this script with ``src`` first on the path."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(src), str(HERE)]))
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--child", "--repeats", str(repeats)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0:
        raise SystemExit(f"bench_twin child on {src} failed:\n{proc.stderr[-2000:]}")
    data = json.loads(proc.stdout.splitlines()[-1])
    return {k: (v[0], v[1]) for k, v in data.items()}


def side_by_side(rev: str, repeats: int) -> tuple[list[Row], list[Row], str]:
    """Our rows and the baseline's (``git archive rev src``), :data:`ROUNDS` rounds of child
    runs in alternating order; returns ``(ours, baseline, commit)``."""
    root = HERE.parent
    commit = git(root, "rev-parse", "--verify", rev + "^{commit}").strip()
    archive = subprocess.run(
        ["git", "-C", str(root), "archive", "--format=tar", commit, "src"],
        capture_output=True,
        check=True,
    ).stdout
    ours: dict[str, tuple[list[float], float]] = {}
    base: dict[str, tuple[list[float], float]] = {}
    with tempfile.TemporaryDirectory(prefix="bench_twin_") as tmp:
        with tarfile.open(fileobj=BytesIO(archive)) as tar:
            tar.extractall(tmp, filter="data")
        trees = [(Path(tmp) / "src", base), (root / "src", ours)]
        for k in range(ROUNDS):
            for src, into in trees if k % 2 == 0 else trees[::-1]:
                for case, (ts, peer_s) in child_times(src, repeats).items():
                    into.setdefault(case, ([], peer_s))[0].extend(ts)
    return rows_of(ours), rows_of(base, "@" + label(rev, commit)), commit


def label(rev: str, commit: str) -> str:
    """The baseline's name in its rows: ``rev`` as given, a full commit id shortened."""
    return commit[:8] if rev == commit else rev


def git(root: Path, *args: str) -> str:
    """The output of ``git -C root args``."""
    return subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
    ).stdout


def parse() -> argparse.Namespace:
    """The common ``--json OUT`` and ``--quick``, and ``--baseline REV``."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", metavar="OUT", help="write the results as JSON")
    p.add_argument("--quick", action="store_true", help="fewer repeats (smoke test)")
    p.add_argument("--baseline", metavar="REV", help="also time git revision REV's package")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--repeats", type=int, default=0, help=argparse.SUPPRESS)
    return p.parse_args()


def realtime_factors(rows: list[Row], suffix: str = "") -> dict[str, float]:
    """Each twin row's simulated over measured time, by case (``suffix`` removed)."""
    return {r.case.removesuffix(suffix): r.peer_s / r.ours_s for r in rows if r.peer == "real-time"}


def main() -> None:
    """Time the cases (beside the baseline's with ``--baseline``) and report them."""
    args = parse()
    repeats = args.repeats or (3 if args.quick else 7)
    if args.child:
        print(json.dumps(case_times(repeats)))
        return
    load: dict[str, Any] = {"before": list(os.getloadavg())}
    if args.baseline:
        rows, base_rows, commit = side_by_side(args.baseline, max(1, repeats // ROUNDS))
    else:
        rows, base_rows, commit = rows_of(case_times(repeats)), [], ""
    load["after"] = list(os.getloadavg())
    load["cores_usable"] = sorted(os.sched_getaffinity(0))
    report(rows + base_rows, None)
    factors = realtime_factors(rows)
    for case, factor in factors.items():
        print(f"{case:<22} {factor:>8.1f}x real time")
    result: dict[str, Any] = {"machine": machine(), "load": load}
    if args.baseline:
        name = label(args.baseline, commit)
        base = realtime_factors(base_rows, "@" + name)
        speedup = {c: factors[c] / base[c] for c in factors if c in base}
        for case, x in speedup.items():
            print(f"{case:<22} {base[case]:>8.1f}x at {name} (speedup {x:.2f})")
        result["baseline"] = {"rev": args.baseline, "commit": commit, "realtime_factor": base}
        result["speedup"] = speedup
    print(f"load average before {load['before']}, after {load['after']}")
    if args.json:
        result |= {"rows": [r.to_json() for r in rows + base_rows], "realtime_factor": factors}
        write_json(args.json, result)


if __name__ == "__main__":
    main()
