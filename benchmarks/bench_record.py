"""Cost of recording a mission as a ROS 2 bag (``mission --record``) on the MuJoCo twin.

Rows (``benchmarks/common.py`` contract):

* ``record-cli``: the default mission as a user runs it,
  ``morphomove mission paper-barrier --sim twin --record OUT`` (a fresh process: imports,
  planning, the twin run with the sampler in its frame hook, the bag written at the end),
  against ``peer = "no --record"``, the same command without. ``ratio`` is the slow-down
  factor of recording (the requirement: at most 1.2);
* ``record-cli-cpu``: the same runs' CPU time (user + system of the child process), which
  other jobs on a shared machine disturb far less than the wall time;
* ``record-paper-barrier``: the same in one process (``run_mission`` with a
  :class:`~morphomove.record.recorder.MissionRecorder` attached, warm: no imports nor JIT
  compilation), against the mission without;
* ``record-write``: writing the bag alone (serialisation, MCAP with zstd chunks), against the
  mission's run without recording (``ratio``: its share of the run);
* ``record-hook``: the sampler's frame hook on 1000 control ticks (every call: the sampler at
  its rate keeps one in :data:`~morphomove.record.sampler.SAMPLE_EVERY_TICKS`), against the
  physics of 1000 ticks (``mj_step`` of one 4 ms tick) of the twin standing: the hook's share
  of the physics, which on a loaded machine the whole-mission rows cannot resolve.

Each mission is timed whole (planning, execution, writing), median over the repeats (5;
``--quick``: 1, without the warm-up run), the two variants taking turns going first so
drifting machine load hits them alike.

    .venv/bin/python benchmarks/bench_record.py --json bench_record.json [--quick]
"""

from __future__ import annotations

import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco

from common import Row, median_time, parse_args, report
from morphomove.control.base import make_walk_controller, walk_settings
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.record.recorder import MissionRecorder
from morphomove.record.sampler import TwinSampler
from morphomove.sim.twin.model import TIMESTEP_S, build_model
from morphomove.sim.twin.physics import TwinConfig
from morphomove.world.scenario import load_scenario

SCENARIO = "paper-barrier"


def main() -> None:
    """Time the mission with and without recording and report both rows."""
    args = parse_args(__doc__.splitlines()[0])
    repeats = 1 if args.quick else 5
    scenario = load_scenario(SCENARIO)
    settings = walk_settings(scenario.spec.controller, scenario.params, None)
    out_dir = Path(tempfile.mkdtemp(prefix="bench_record."))

    def plain() -> float:
        walker = make_walk_controller("mpc", scenario.params, settings.mpc)
        t0 = time.perf_counter()
        run_mission(scenario, MissionOptions(plant="twin", walker=walker))
        return time.perf_counter() - t0

    def recorded(k: int) -> tuple[float, float]:
        rec = MissionRecorder()
        walker = rec.wrap_walker(make_walk_controller("mpc", scenario.params, settings.mpc))
        t0 = time.perf_counter()
        result = run_mission(
            scenario, MissionOptions(plant="twin", walker=walker), MissionHooks(on_plant=rec.attach)
        )
        t1 = time.perf_counter()
        rec.write(result, out_dir / f"run{k}")
        t2 = time.perf_counter()
        return t2 - t0, t2 - t1

    try:
        if not args.quick:  # (--quick checks that the script runs, not its times)
            plain()  # warm-up: numba and CasADi compile, MuJoCo loads
        without, with_, writes = [], [], []
        for k in range(repeats):  # alternating which goes first
            if k % 2:
                without.append(plain())
            total, write = recorded(k)
            with_.append(total)
            writes.append(write)
            if not k % 2:
                without.append(plain())
    finally:
        shutil.rmtree(out_dir, ignore_errors=True)
    base = statistics.median(without)
    rows = [
        *_cli_rows(repeats),
        Row("record-paper-barrier", statistics.median(with_), "no recording", base),
        Row("record-write", statistics.median(writes), "mission run", base),
        _hook_row(repeats),
    ]
    report(rows, args.json)


def _cli_rows(repeats: int) -> list[Row]:
    """``record-cli`` and ``record-cli-cpu``: the ``mission`` command with and without
    ``--record``, each in a fresh process, taking turns going first; wall time, and the
    process's CPU time (user + system, ``RUSAGE_CHILDREN``)."""
    out_dir = Path(tempfile.mkdtemp(prefix="bench_record_cli."))
    command = [sys.executable, "-m", "morphomove", "mission", SCENARIO, "--sim", "twin"]

    def timed(extra: list[str]) -> tuple[float, float]:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(command + extra, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, cpu

    plain, recorded = [], []
    try:
        for k in range(repeats):
            if k % 2:
                plain.append(timed([]))
            recorded.append(timed(["--record", str(out_dir / f"run{k}")]))
            if not k % 2:
                plain.append(timed([]))
    finally:
        shutil.rmtree(out_dir, ignore_errors=True)
    return [
        Row(
            "record-cli",
            statistics.median(w for w, _ in recorded),
            "no --record",
            statistics.median(w for w, _ in plain),
        ),
        Row(
            "record-cli-cpu",
            statistics.median(c for _, c in recorded),
            "no --record (CPU)",
            statistics.median(c for _, c in plain),
        ),
    ]


def _hook_row(repeats: int) -> Row:
    """``record-hook``: 1000 sampler calls against 1000 control ticks of physics."""
    model = build_model(scenario_params())
    data = mujoco.MjData(model)
    nstep = max(1, round(TwinConfig().walk_tick_s / TIMESTEP_S))
    sampler = TwinSampler(model, every=1)

    def ticks() -> None:
        for _ in range(1000):
            mujoco.mj_step(model, data, nstep=nstep)

    def hooks() -> None:
        for _ in range(1000):
            sampler(model, data)

    return Row(
        "record-hook",
        median_time(hooks, repeats=max(3, repeats)),
        "1000 twin ticks",
        median_time(ticks, repeats=max(3, repeats)),
    )


def scenario_params() -> object:
    """The default mission's robot parameters."""
    return load_scenario(SCENARIO).params


if __name__ == "__main__":
    main()
