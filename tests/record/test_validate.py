"""``morphomove validate BAG``: the Table III figures of a recording, the real robot's (a bag
written here with rosbags' writer, as ``ros2 bag record`` would) or the twin's own (its true
figures are the mission JSON's)."""

from __future__ import annotations

import argparse
import json
import shutil
import sys

import numpy as np
import pytest

from morphomove.errors import MorphoMoveError
from morphomove.mission.metrics import cross_track_errors, rmse, walk_figures
from morphomove.record.validate import ValidateOptions, validate_bag

LINE = """\
name: line
description: a short straight walk on open ground
world:
  size_m: [3.0, 2.0, 2.0]
  resolution_m: 0.05
  obstacles: []
start: [0.5, 1.0, 0.0]
goal: [1.5, 1.0, 0.0]
planner:
  inflation_m: 0.0
"""

METRIC_KEYS = (
    "rmse_m",
    "max_error_m",
    "final_error_m",
    "substep_rmse_m",
    "substep_max_error_m",
    "goal_distance_m",
    "along_track_final_m",
)


def validate_cli(argv, capsys):
    """``morphomove validate ...`` through a parser holding only the command: ``(exit code,
    stdout, stderr)``, errors reported as the console script reports them."""
    from morphomove.cli import validate

    parser = argparse.ArgumentParser(prog="morphomove")
    validate.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["validate", *argv])
    try:
        code = args.func(args)
    except MorphoMoveError as exc:
        print(f"morphomove validate: error: {exc}", file=sys.stderr)
        code = exc.exit_code
    out = capsys.readouterr()
    return code, out.out, out.err


# ----------------------------------------------------------------- a real robot's bag
CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]])
RATE_HZ = 100.0
CYCLE_S = 2.0
INITIAL_S = 14.5
"""When the made-up follower says ``initial`` (every corner reached) [s]."""


def _robot_walk(marker_yaw_rad=0.0):
    """A made-up walk along ``CORNERS``: times, positions swaying sideways, yaws (body)."""
    t = np.arange(0.0, 16.0, 1.0 / RATE_HZ)
    s = np.clip(t / 16.0, 0.0, 1.0) * 1.5  # arc length along the corners
    first = s <= 1.0
    xy = np.where(first[:, None], np.c_[s, 0 * s], np.c_[np.ones_like(s), s - 1.0])
    sway = 0.02 * np.sin(2 * np.pi * t / CYCLE_S)
    normal = np.where(first[:, None], [0.0, 1.0], [-1.0, 0.0])
    yaw = np.radians(3.0) * t / t[-1]
    return t, xy + sway[:, None] * normal, yaw


def _write_robot_bag(path, storage, *, topics=("/vicon/morphogear", "/corner_points"), yaw0=0.0):
    """A bag as the lab records it: mocap poses (the marker frame turned by ``yaw0``), the
    corner points once, and (if asked) the executor's ``/request_angles`` every cycle."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    t, xy, yaw = _robot_walk()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3

    def header(t_s):
        sec, nsec = divmod(round(t_s * 1e9), 1_000_000_000)
        stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)
        return T["std_msgs/msg/Header"](stamp=stamp, frame_id="world")

    def quat(a):
        return T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=np.sin(a / 2), w=np.cos(a / 2))

    with Writer(path, version=8, storage_plugin=plugin) as w:
        conns = {
            name: w.add_connection(name, kind, typestore=store)
            for name, kind in (
                ("/vicon/morphogear", "geometry_msgs/msg/TransformStamped"),
                ("/corner_points", "geometry_msgs/msg/PoseArray"),
                ("/request_angles", "std_msgs/msg/Empty"),
                ("/theta_angles", "std_msgs/msg/Int8MultiArray"),
                ("/morphogear_sudo_cmd", "std_msgs/msg/String"),
            )
            if name in topics
        }

        def put(name, t_s, msg, kind):
            w.write(conns[name], round(t_s * 1e9), store.serialize_cdr(msg, kind))

        if "/corner_points" in conns:
            poses = [
                T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=c[0], y=c[1], z=0.0),
                    orientation=quat(0.0),
                )
                for c in CORNERS
            ]
            corners = T["geometry_msgs/msg/PoseArray"](header=header(0.0), poses=poses)
            put("/corner_points", 0.0, corners, "geometry_msgs/msg/PoseArray")
        for k in range(len(t)):
            if "/vicon/morphogear" in conns:
                tr = T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=xy[k, 0], y=xy[k, 1], z=0.3),
                    rotation=quat(yaw[k] + yaw0),
                )
                msg = T["geometry_msgs/msg/TransformStamped"](
                    header=header(t[k]), child_frame_id="morphogear", transform=tr
                )
                put("/vicon/morphogear", t[k], msg, "geometry_msgs/msg/TransformStamped")
            if "/request_angles" in conns and k and k % round(CYCLE_S * RATE_HZ) == 0:
                empty = T["std_msgs/msg/Empty"]()
                put("/request_angles", t[k] + 0.005, empty, "std_msgs/msg/Empty")
            if "/theta_angles" in conns and k % round(CYCLE_S * RATE_HZ) == 0:
                cycle = T["std_msgs/msg/Int8MultiArray"](
                    layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0),
                    data=np.zeros(1600, dtype=np.int8),
                )
                put("/theta_angles", t[k] + 0.02, cycle, "std_msgs/msg/Int8MultiArray")
        if "/morphogear_sudo_cmd" in conns:
            initial = T["std_msgs/msg/String"](data="initial")
            put("/morphogear_sudo_cmd", INITIAL_S, initial, "std_msgs/msg/String")
    return t, xy, yaw


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_real_robots_bag_gives_the_metric_functions_figures(tmp_path, storage):
    topics = ("/vicon/morphogear", "/corner_points", "/request_angles")
    t, xy, yaw = _write_robot_bag(tmp_path / "run", storage, topics=topics)
    result = validate_bag(tmp_path / "run")
    assert result.storage == storage
    assert (result.path_source, result.cycle_source) == ("/corner_points", "/request_angles")
    (doc,) = [r.to_json() for r in result.results]  # no truth in a real robot's bag
    assert (doc["source"], doc["topic"]) == ("measured", "/vicon/morphogear")
    ends = np.arange(1, len(t))[np.arange(1, len(t)) % round(CYCLE_S * RATE_HZ) == 0]
    assert doc["samples"] == len(ends) == 7
    assert doc["rmse_m"] == pytest.approx(rmse(cross_track_errors(xy[ends], CORNERS)), abs=1e-12)
    every = cross_track_errors(xy[1:], CORNERS)
    assert doc["substep_rmse_m"] == pytest.approx(rmse(every), abs=1e-12)
    assert doc["substep_max_error_m"] == pytest.approx(every.max(), abs=1e-12)
    want = walk_figures(t, xy, yaw, CORNERS)
    assert doc["heading_drift_deg_per_m"] == pytest.approx(want.heading_drift_deg_per_m)
    assert doc["time_to_goal_s"] == pytest.approx(t[-1])
    assert doc["max_abs_heading_deg"] == pytest.approx(3.0, abs=1e-6)


def test_theta_angles_cycles_and_initial_end_the_walk(tmp_path):
    """A live graph's bag without /request_angles: each /theta_angles cycle ends when the next
    one arrives, the last one where the follower said ``initial``, which ends the walk."""
    topics = ("/vicon/morphogear", "/corner_points", "/theta_angles", "/morphogear_sudo_cmd")
    t, xy, _ = _write_robot_bag(tmp_path / "run", "sqlite3", topics=topics)
    result = validate_bag(tmp_path / "run")
    assert result.cycle_source == "/theta_angles"
    assert result.walks[0].end_s == pytest.approx(INITIAL_S)
    (doc,) = [r.to_json() for r in result.results]
    period = round(CYCLE_S * RATE_HZ)
    starts = np.arange(0, len(t), period)
    ends = [*(starts[1:][t[starts[1:]] < INITIAL_S] + 2), round(INITIAL_S * RATE_HZ)]
    assert doc["samples"] == len(ends)
    assert doc["rmse_m"] == pytest.approx(rmse(cross_track_errors(xy[ends], CORNERS)), abs=1e-12)
    assert doc["time_to_goal_s"] == pytest.approx(INITIAL_S)


def test_only_mocap_and_corners_give_every_sample_figures_the_cycle_ones_absent(tmp_path, capsys):
    _write_robot_bag(tmp_path / "run", "mcap")
    (doc,) = validate_bag(tmp_path / "run").to_json()["results"]
    assert doc["rmse_m"] is None and doc["samples"] == 0
    assert doc["substep_rmse_m"] == pytest.approx(0.02 / np.sqrt(2), rel=0.05)  # the sway's RMS
    assert "gait-cycle ends" in doc["metrics_reason"]
    code, out, _ = validate_cli([str(tmp_path / "run")], capsys)
    assert code == 0 and "cycle-end figures absent" in out and "measured" in out


def test_the_marker_frames_yaw_offset_is_taken_off(tmp_path):
    _write_robot_bag(tmp_path / "a", "mcap")
    _write_robot_bag(tmp_path / "b", "mcap", yaw0=np.radians(135.0))
    a = validate_bag(tmp_path / "a").results[0]
    b = validate_bag(tmp_path / "b", ValidateOptions(marker_yaw_deg=135.0)).results[0]
    off = validate_bag(tmp_path / "b").results[0]
    assert a.figures is not None and b.figures is not None and off.figures is not None
    assert b.figures.max_abs_heading_deg == pytest.approx(a.figures.max_abs_heading_deg)
    assert off.figures.max_abs_heading_deg == pytest.approx(138.0, abs=1e-6)


def test_a_bare_mcap_file_and_a_path_on_the_command_line(tmp_path, capsys):
    _write_robot_bag(tmp_path / "run", "mcap", topics=("/vicon/morphogear",))
    bare = tmp_path / "bare.mcap"
    shutil.copy(next((tmp_path / "run").glob("*.mcap")), bare)
    path = ";".join(f"{x},{y}" for x, y in CORNERS)
    code, out, _ = validate_cli([str(bare), "--path", path, "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["schema_version"] == 2 and doc["path_source"] == "--path"
    want = validate_bag(tmp_path / "run", ValidateOptions(path_m=CORNERS)).to_json()
    assert doc["results"][0]["substep_rmse_m"] == want["results"][0]["substep_rmse_m"]
    out_file = tmp_path / "v.json"
    code, _, _ = validate_cli([str(bare), "--path", path, "--json", str(out_file)], capsys)
    assert code == 0 and json.loads(out_file.read_text())["results"]


@pytest.mark.parametrize(
    ("make", "argv", "needle"),
    [
        (None, [], "does not exist"),
        ("text", [], "is not a ROS 2 bag"),
        ("corners", [], "has no pose"),
        ("mocap", [], "has no path"),
        ("mocap", ["--path", "1,x"], "--path"),
        ("broken", [], "cannot read the bag"),
    ],
)
def test_bad_bags_exit_2_naming_the_problem(tmp_path, capsys, make, argv, needle):
    bag = tmp_path / "bag"
    if make == "text":
        bag = tmp_path / "notes.txt"
        bag.write_text("not a bag")
    elif make == "corners":
        _write_robot_bag(bag, "mcap", topics=("/corner_points",))
    elif make == "mocap":
        _write_robot_bag(bag, "sqlite3", topics=("/vicon/morphogear",))
    elif make == "broken":
        _write_robot_bag(bag, "mcap")
        next(bag.glob("*.mcap")).write_bytes(b"\x89MCAP0\r\n garbage")
    code, out, err = validate_cli([str(bag), *argv], capsys)
    assert code == 2 and needle in err and out == ""
    assert "Traceback" not in err


def test_without_the_record_extra_it_says_what_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    code, _, err = validate_cli([str(tmp_path)], capsys)
    assert code == 2 and "pip install 'morphomove[record]'" in err


# ----------------------------------------------------------------- MorphoMove's own bags
def test_a_walk_fly_walk_recording_gives_its_mission_jsons_figures(tmp_path):
    """The kinematic plant's recording of the default mission (two walks, a flight between):
    one /corner_points per walk, a /request_angles per cycle end, the true figures the JSON's;
    no mocap on this plant, so no measured figures."""
    from .conftest import read_rosbags, record_run

    result, _ = record_run("paper-barrier", "kinematic", tmp_path / "pb", seed=0)
    mission = result.to_json()
    msgs, _, _ = read_rosbags(tmp_path / "pb")
    walks = [s for s in mission["segments_executed"] if s["mode"] == "walk"]
    assert len(msgs["/corner_points"]) == len(walks) == 2
    assert len(msgs["/request_angles"]) == sum(len(s["cycle_end_poses"]) for s in walks)
    doc = validate_bag(tmp_path / "pb").to_json()
    assert len(doc["walks"]) == 2
    (true,) = doc["results"]
    assert (true["source"], true["topic"]) == ("true", "/executed_path")
    for key in METRIC_KEYS:
        assert true[key] == pytest.approx(mission[key], abs=1e-9), key
    assert true["samples"] == mission["samples"]
    # a live run's own recording does not call its pose log the truth: it is what it measured
    meta = tmp_path / "pb" / "metadata.yaml"
    text = meta.read_text()
    assert "morphomove.truth" in text
    meta.write_text("".join(ln for ln in text.splitlines(True) if "morphomove.truth" not in ln))
    (measured,) = validate_bag(tmp_path / "pb").to_json()["results"]
    assert (measured["source"], measured["topic"]) == ("measured", "/executed_path")
    assert measured["rmse_m"] == true["rmse_m"]


# ----------------------------------------------------------------- the twin's own bag
@pytest.fixture(scope="module")
def twin_line(tmp_path_factory):
    """A short straight walk on the twin, seed 0, recorded, with its mission JSON."""
    from morphomove.cli import main

    folder = tmp_path_factory.mktemp("line")
    (folder / "line.yaml").write_text(LINE)
    bag, js = folder / "line", folder / "line.json"
    argv = ["mission", str(folder / "line.yaml"), "--sim", "twin", "--seed", "0"]
    code = main([*argv, "--record", str(bag), "--json", str(js)])
    assert code == 0
    return bag, json.loads(js.read_text())


@pytest.mark.slow
def test_the_twins_true_figures_are_its_mission_jsons(twin_line, capsys):
    bag, mission = twin_line
    code, out, _ = validate_cli([str(bag), "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert (doc["path_source"], doc["cycle_source"]) == ("/corner_points", "/request_angles")
    measured, true = doc["results"]
    assert (measured["source"], true["source"]) == ("measured", "true")
    assert true["samples"] == mission["samples"] > 0
    for key in METRIC_KEYS:
        assert true[key] == pytest.approx(mission[key], abs=1e-3), key  # within 1 mm
    first, last = mission["segments_executed"][0]["pose_range"]
    traj = np.array(mission["trajectory"])
    assert true["time_to_goal_s"] == pytest.approx(traj[last, 0] - traj[first, 0])
    # the measured figures: the same walk seen through the sensing noise
    assert measured["samples"] == true["samples"]
    assert any(measured[k] != true[k] for k in METRIC_KEYS)
    assert measured["rmse_m"] == pytest.approx(true["rmse_m"], abs=2e-3)
    assert measured["heading_drift_deg_per_m"] == pytest.approx(
        true["heading_drift_deg_per_m"], abs=0.5
    )


@pytest.mark.slow
def test_the_twins_bag_as_sqlite3_gives_the_same_figures(twin_line, tmp_path):
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer

    bag, _ = twin_line
    copy = tmp_path / "copy"
    with Reader(bag) as reader, Writer(copy, version=8, storage_plugin=StoragePlugin.SQLITE3) as w:
        for key, value in (reader.storage.metadata.custom or {}).items():
            w.set_custom_data(key, value)
        conns = {
            c.id: w.add_connection(c.topic, c.msgtype, msgdef=c.msgdef.data, rihs01=c.digest)
            for c in reader.connections
        }
        for conn, t_ns, raw in reader.messages():
            w.write(conns[conn.id], t_ns, raw)
    a, b = validate_bag(bag).to_json(), validate_bag(copy).to_json()
    assert (a["storage"], b["storage"]) == ("mcap", "sqlite3")
    assert a["results"] == b["results"]
