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
* ``record-write``: writing the bag alone (serialisation, MCAP with zstd chunks through
  ``mcap.writer.Writer``, ``metadata.yaml``), against the mission's run without recording
  (``ratio``: the bag's share of the mission's wall time; the library writer stays unless this
  is above 0.05);
* ``mcap-write``: the MCAP file of that bag alone (the serialised messages of one recorded run,
  :func:`~morphomove.record.mcap_writer.write_mcap` through ``mcap.writer.Writer``), against
  the hand-written writer the recorder used before (``handwritten_mcap.py``, kept here only as
  the peer) on the same messages; both files are read back with the mcap reader and must hold
  the same messages (the script exits non-zero otherwise);
* ``mcap-write-share``: the same library write against the mission's run without recording
  (``ratio``: the MCAP writer's own share of the mission's wall time, warm);
* ``mcap-write-cli-share``: the same library write against ``record-cli``'s command (the
  mission as a user records it, a fresh process);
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

import itertools
import json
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
from handwritten_mcap import write_mcap_by_hand
from morphomove.control.base import make_walk_controller, walk_settings
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.results import MissionResult
from morphomove.mission.runner import run_mission
from morphomove.record.bag import bag_channels, bag_metadata
from morphomove.record.mcap_writer import write_mcap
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

    last: list[tuple[MissionResult, MissionRecorder]] = []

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
        last[:] = [(result, rec)]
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
        library, by_hand = _mcap_times(*last[0], out_dir, repeats)
    finally:
        shutil.rmtree(out_dir, ignore_errors=True)
    base = statistics.median(without)
    cli = _cli_rows(repeats)
    rows = [
        *cli,
        Row("record-paper-barrier", statistics.median(with_), "no recording", base),
        Row("record-write", statistics.median(writes), "mission run", base),
        Row("mcap-write", library, "hand-written writer", by_hand),
        Row("mcap-write-share", library, "mission run", base),
        Row("mcap-write-cli-share", library, "mission --record", cli[0].ours_s),
        _hook_row(repeats),
    ]
    report(rows, args.json)


def _mcap_times(
    result: MissionResult, rec: MissionRecorder, out_dir: Path, repeats: int
) -> tuple[float, float]:
    """Median times [s] of writing the MCAP file of one recorded run with the library writer
    and with the hand-written one, the same messages, metadata and file contract (a new file
    each time); checks that both files read back to the same messages."""
    channels, blocks, counts = bag_channels(rec.messages(result))
    start = int(min(b.t_ns.min() for b in blocks))
    end = int(max(b.t_ns.max() for b in blocks))
    text = json.dumps(bag_metadata("bag", counts, start, end))
    meta = {"rosbag2": {"serialized_metadata": text}}
    serial = itertools.count()

    def library() -> Path:
        path = out_dir / f"library{next(serial)}.mcap"
        write_mcap(path, channels, blocks, meta)
        return path

    def by_hand() -> Path:
        path = out_dir / f"by_hand{next(serial)}.mcap"
        write_mcap_by_hand(path, channels, blocks, meta)
        return path

    if _read_back(library()) != _read_back(by_hand()):
        raise SystemExit("the library and hand-written MCAP writers wrote different messages")
    n = max(3, repeats)
    return median_time(library, repeats=n), median_time(by_hand, repeats=n)


def _read_back(path: Path) -> tuple[list[tuple[str, int, bytes]], list[tuple[str, dict]]]:
    """``(topic, log time, payload)`` of every message of an MCAP file in file order, and its
    metadata records, read with the mcap reader."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        messages = [
            (c.topic, m.log_time, m.data) for _, c, m in reader.iter_messages(log_time_order=False)
        ]
        metadata = [(r.name, dict(r.metadata)) for r in reader.iter_metadata()]
    return messages, metadata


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
