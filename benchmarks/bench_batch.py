"""Batch evaluation on all local cores and on Ray / Dask: parallel efficiency and overheads.

Rows (``benchmarks/common.py`` contract, plus ``efficiency`` or ``overhead_s`` where they apply):

* ``paper-table-twin-20``: ``morphomove experiment paper-table --sim twin --seeds 20`` (a fresh
  process, as a user runs it) with ``--jobs 2`` against ``peer = "jobs 1"``; ``efficiency`` =
  t(jobs 1) / (2 t(jobs 2)), the target >= 0.8 on a 2-core machine;
* ``sweep-kinematic-200``: ``morphomove sweep`` of 200 kinematic straight-line walks
  (5 values of ``controller.r`` x 2 disturbance levels x 2 controllers x 10 seeds), jobs 2
  against jobs 1, ``efficiency`` as above. Its diagnostics say where the rest goes:
  ``trial_slowdown``, the trials' own summed wall time (``elapsed_s`` of the results table)
  with jobs 2 over jobs 1 (above 1: a trial runs slower beside another); ``machine_slowdown``,
  the same ratio for a fixed NumPy loop (:data:`PROBE`) run alone and two at once in fresh
  processes beside each pair, which shares nothing with our code; ``workload_slowdown``, the
  same ratio for the sweep's own trials run in this process and then in two bare forked
  processes (:data:`FORK_PROBE`: no pool, no command line), the machine's slow-down of this
  workload with none of our batch machinery (``trial_slowdown`` near it: the pool adds
  little to a trial's time); ``serial_s``, the wall time
  of jobs 1 outside its trials (start-up, imports, outputs, exit); and
  ``efficiency_equal_speed``, the efficiency had the trials run two at a time as fast as
  alone (jobs 2's wall time less half the trials' extra time): the cost of our batch
  machinery alone;
* ``paper-table-kin-40``: the short job ``paper-table --sim kinematic --seeds 40``, jobs 2
  against jobs 1; ``overhead_s`` = t(jobs 2) - t(jobs 1), the target <= 3 s (worker start-up:
  imports, the MPC built once per worker);
* ``ray-per-trial``, ``dask-per-trial``: the time per trial of a no-op function mapped over
  :data:`NOOP_TRIALS` items on a local Ray instance / Dask cluster of 2 workers, started
  before the timing (their start-up is ``startup_s``), against the local pool of 2;
* ``ray-sweep-200``, ``dask-sweep-200``: the 200-walk sweep on those clusters (in this
  process, after start-up) against the local backend with 2 workers.

The jobs 1 / jobs 2 cases run as alternating pairs (:data:`TWIN_PAIRS`, :data:`SHORT_PAIRS`)
and report medians, with the spread of the pairs' efficiencies; the cluster cases run once
(``--quick``: smaller batches, one pair). On a 2-core machine shared with other work single
runs move by 10 % or more; run it on a quiet machine.

    .venv/bin/python benchmarks/bench_batch.py --json bench_batch.json [--quick]
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from common import Row, machine, parse_args
from morphomove.batch.backends import open_backend
from morphomove.batch.sweep import load_sweep, run_sweep
from morphomove.io import write_json

TWIN_ARGS = ["experiment", "paper-table", "--sim", "twin"]
"""The twin case's command line (before ``--seeds``, ``--jobs``)."""

TWIN_PAIRS = 2
"""Alternating jobs 1 / jobs 2 runs of the twin case (about 2 minutes each pair)."""

SHORT_PAIRS = 9
"""Alternating jobs 1 / jobs 2 runs of the short cases (seconds each): their medians."""

PROBE = (
    "import time\n"
    "import numpy as np\n"
    "a = np.random.default_rng(0).random(20000)\n"
    "t = time.process_time()\n"
    "for _ in range(2000):\n"
    "    b = np.sin(a) * 1.0001 + a\n"
    "print(time.process_time() - t)\n"
)
"""The machine probe: a fixed CPU-bound NumPy loop (about a second), its CPU time printed."""

FORK_PROBE = (
    "import os, sys, time\n"
    "from pathlib import Path\n"
    "from morphomove.batch.kinds import trial_runner\n"
    "from morphomove.batch.sweep import load_sweep\n"
    "specs = [t.spec for t in load_sweep(Path(sys.argv[1])).trials]\n"
    "run = trial_runner(specs)\n"
    "run(specs[0])\n"
    "t = time.process_time()\n"
    "for spec in specs:\n"
    "    run(spec)\n"
    "alone = time.process_time() - t\n"
    "pids = []\n"
    "for k in range(2):\n"
    "    pid = os.fork()\n"
    "    if pid == 0:\n"
    "        for spec in specs[k::2]:\n"
    "            run(spec)\n"
    "        os._exit(0)\n"
    "    pids.append(pid)\n"
    "for pid in pids:\n"
    "    os.waitpid(pid, 0)\n"
    "c = os.times()\n"
    "print((c.children_user + c.children_system) / alone)\n"
)
"""The workload probe (Linux): a sweep's trials in this process one after another, then in two
bare forked processes, half each, at once (no pool, no command line, no outputs); the CPU time
two at once over alone: the machine's own slow-down of *these* trials beside each other."""

NOOP_TRIALS = 500
"""Items of the per-trial overhead rows (``--quick``: 50)."""


def sweep_spec(seeds: int) -> str:
    """The kinematic sweep file: 5 x 2 cells x 2 controllers x ``seeds`` seeds."""
    return (
        "kind: walk\ncontrollers: [mpc, open-loop]\n"
        f"seeds: {seeds}\n"
        "grid:\n  controller.r: [0.1, 0.2, 0.5, 1.0, 2.0]\n"
        "  simulator.disturbance: [default, rough]\n"
    )


def _noop(x: int) -> int:
    return x


def cli_seconds(argv: list[str]) -> float:
    """Wall time of ``morphomove ARGV`` in a fresh process [s]."""
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "morphomove", *argv],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=os.environ.copy(),
    )
    return time.perf_counter() - t0


def probe_slowdown() -> float:
    """CPU time of :data:`PROBE` two at once (the mean) over alone: the machine's own slow-down
    of a CPU-bound process beside another."""

    def start() -> subprocess.Popen[str]:
        return subprocess.Popen(
            [sys.executable, "-c", PROBE], stdout=subprocess.PIPE, text=True, env=os.environ
        )

    def seconds(*procs: subprocess.Popen[str]) -> list[float]:
        return [float(p.communicate()[0]) for p in procs]

    (alone,) = seconds(start())
    both = seconds(start(), start())
    return statistics.fmean(both) / alone


def workload_slowdown(spec: Path) -> float:
    """:data:`FORK_PROBE` on the sweep file ``spec``, in a fresh process."""
    out = subprocess.run(
        [sys.executable, "-c", FORK_PROBE, str(spec)],
        check=True,
        capture_output=True,
        text=True,
        env=os.environ,
    )
    return float(out.stdout)


def trials_seconds(folder: Path) -> float:
    """The summed ``elapsed_s`` of a sweep's results table in ``folder`` [s]."""
    import pyarrow.parquet as pq

    return float(sum(pq.read_table(folder / "results.parquet").column("elapsed_s").to_pylist()))


def jobs_pair(
    case: str,
    argv_of: Callable[[str], list[str]],
    pairs: int,
    outputs: Callable[[], Path] | None = None,
    spec: Path | None = None,
) -> tuple[Row, dict[str, float]]:
    """``case`` with ``--jobs 2`` against ``--jobs 1`` (CLI), ``pairs`` times alternating; the
    row (medians) and its extras: ``efficiency`` from the medians, and the lowest and highest
    of the pairs' own efficiencies (the machine's noise). ``outputs``: for a sweep, the folder
    its last run wrote, and ``spec`` its file (then the diagnostics of the module docstring,
    medians over the pairs)."""
    t1s, t2s, slow, probe, work, serial, equal = [], [], [], [], [], [], []
    for _ in range(pairs):
        t1s.append(cli_seconds(argv_of("1")))
        e1 = trials_seconds(outputs()) if outputs else 0.0
        t2s.append(cli_seconds(argv_of("2")))
        if outputs:
            e2 = trials_seconds(outputs())
            slow.append(e2 / e1)
            serial.append(t1s[-1] - e1)
            equal.append(t1s[-1] / (2 * (t2s[-1] - (e2 - e1) / 2)))
            probe.append(probe_slowdown())
            if spec is not None:
                work.append(workload_slowdown(spec))
    t1, t2 = statistics.median(t1s), statistics.median(t2s)
    each = [a / (2 * b) for a, b in zip(t1s, t2s, strict=True)]
    extra = {"efficiency": t1 / (2 * t2), "overhead_s": t2 - t1}
    if pairs > 1:
        extra |= {"efficiency_min": min(each), "efficiency_max": max(each), "pairs": pairs}
    if outputs:
        extra |= _spread("trial_slowdown", slow)
        extra["machine_slowdown"] = statistics.median(probe)
        if work:
            extra |= _spread("workload_slowdown", work)
        extra["serial_s"] = statistics.median(serial)
        extra["efficiency_equal_speed"] = statistics.median(equal)
    return Row(case, t2, "jobs 1", t1), extra


def _spread(name: str, values: list[float]) -> dict[str, float]:
    """``name``: the median of ``values``; ``name_min``, ``name_max``: their range."""
    return {name: statistics.median(values), f"{name}_min": min(values), f"{name}_max": max(values)}


def main() -> None:
    """Run every case and report the rows."""
    args = parse_args(__doc__.splitlines()[0])
    quick = args.quick
    twin_seeds, kin_seeds, sweep_seeds = (1, 4, 2) if quick else (20, 40, 10)
    twin_pairs, short_pairs = (1, 1) if quick else (TWIN_PAIRS, SHORT_PAIRS)
    noop_n = 50 if quick else NOOP_TRIALS
    tmp = Path(tempfile.mkdtemp(prefix="bench_batch."))
    spec = tmp / "sweep.yaml"
    spec.write_text(sweep_spec(sweep_seeds))
    rows: list[tuple[Row, dict[str, float]]] = []
    runs = iter(range(1000))
    last: list[Path] = []

    def sweep_argv(jobs: str) -> list[str]:
        last[:] = [tmp / f"out{next(runs)}"]
        return ["sweep", str(spec), "--out", str(last[0]), "--jobs", jobs]

    rows.append(
        jobs_pair(
            "paper-table-twin-20",
            lambda j: [*TWIN_ARGS, "--seeds", str(twin_seeds), "--jobs", j],
            twin_pairs,
        )
    )
    rows.append(jobs_pair("sweep-kinematic-200", sweep_argv, short_pairs, lambda: last[0], spec))
    rows.append(
        jobs_pair(
            "paper-table-kin-40",
            lambda j: ["experiment", "paper-table", "--seeds", str(kin_seeds), "--jobs", j],
            short_pairs,
        )
    )
    sweep = load_sweep(spec)  # the same 200 walks as the CLI rows
    with open_backend("local", 2) as local:
        list(local.map(_noop, list(range(4))))  # start the pool
        t0 = time.perf_counter()
        list(local.map(_noop, list(range(noop_n))))
        local_noop = (time.perf_counter() - t0) / noop_n
        t0 = time.perf_counter()
        run_sweep(sweep, tmp / "local-sweep", local)
        local_sweep = time.perf_counter() - t0
    for name in ("ray", "dask"):
        t0 = time.perf_counter()
        with open_backend(name, 2) as engine:
            list(engine.map(_noop, list(range(4))))
            startup = time.perf_counter() - t0
            t0 = time.perf_counter()
            list(engine.map(_noop, list(range(noop_n))))
            per = (time.perf_counter() - t0) / noop_n
            t0 = time.perf_counter()
            run_sweep(sweep, tmp / f"{name}-sweep", engine)
            whole = time.perf_counter() - t0
        rows.append(
            (Row(f"{name}-per-trial", per, "local jobs 2", local_noop), {"startup_s": startup})
        )
        rows.append((Row(f"{name}-sweep-200", whole, "local jobs 2", local_sweep), {}))
    print(f"machine: {machine()}")
    print(f"{'case':<22} {'ours [s]':>12} {'peer':<14} {'peer [s]':>12} {'ratio':>8}  extra")
    for r, extra in rows:
        more = ", ".join(f"{k} {v:.3g}" for k, v in extra.items())
        print(
            f"{r.case:<22} {r.ours_s:>12.6f} {r.peer:<14} {r.peer_s:>12.6f} {r.ratio:>8.3g}  {more}"
        )
    if args.json:
        write_json(
            args.json,
            {"machine": machine(), "rows": [{**r.to_json(), **extra} for r, extra in rows]},
        )


if __name__ == "__main__":
    main()
