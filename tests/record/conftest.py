"""Shared helpers of the recording tests: run a mission with a recorder, read a bag back."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import pytest

pytest.importorskip("rosbags", reason="the 'record' extra (rosbags) is not installed")
pytest.importorskip("mcap", reason="the mcap reader (test extra) is not installed")


def record_run(scenario_name: str, sim: str, out: Path, **kwargs):
    """Run ``scenario_name`` on ``sim`` with a recorder (its walker wrapped), write the bag at
    ``out``; ``(result, recorder)``."""
    from morphomove.control.base import make_walk_controller, walk_settings
    from morphomove.mission.options import MissionHooks, MissionOptions
    from morphomove.mission.runner import run_mission
    from morphomove.record.recorder import MissionRecorder
    from morphomove.world.scenario import load_scenario

    scenario = load_scenario(scenario_name)
    settings = walk_settings(scenario.spec.controller, scenario.params, None)
    rec = MissionRecorder()
    walker = rec.wrap_walker(make_walk_controller("mpc", scenario.params, settings.mpc))
    options = MissionOptions(plant=sim, walker=walker, **kwargs)
    result = run_mission(scenario, options, MissionHooks(on_plant=rec.attach))
    rec.write(result, out)
    return result, rec


def read_rosbags(path: Path):
    """``{topic: [(t_ns, message), ...]}``, ``{topic: msgtype}``, ``(start, end)`` read with
    the rosbags reader (every message decoded)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    out = defaultdict(list)
    with Reader(path) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for conn, t, raw in reader.messages():
            out[conn.topic].append((t, store.deserialize_cdr(raw, conn.msgtype)))
        span = (reader.start_time, reader.end_time)
    return dict(out), types, span


def read_mcap(path: Path):
    """``{topic: count}``, ``{topic: schema name}``, ``(first, last)`` log times, read with the
    mcap reader from the bag's ``.mcap`` file."""
    from mcap.reader import make_reader

    files = list(Path(path).glob("*.mcap"))
    assert len(files) == 1, files
    counts: dict[str, int] = defaultdict(int)
    schemas = {}
    times = []
    with open(files[0], "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] += 1
            schemas[channel.topic] = schema.name
            times.append(message.log_time)
    return dict(counts), schemas, (min(times), max(times))
