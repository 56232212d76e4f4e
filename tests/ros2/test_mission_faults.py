"""``morphomove ros2 mission`` on a live graph against a scripted robot: its faults
(no robot at all, the robot killed mid-walk, the mocap paused, Ctrl-C, bad options) and a
walk through a separate follower (``fake_robot.py`` plays the robot and the follower)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

FAKE_ROBOT = Path(__file__).with_name("fake_robot.py")
WALK_ONLY = ["--set", "world.obstacles=[]", "--set", "goal=[1.8,2.0,0.0]"]
"""The default mission's world without its wall, the goal 0.8 m ahead: a short walk."""


def _mission(*args: str) -> list[str]:
    return [sys.executable, "-m", "morphomove", "ros2", "mission", *WALK_ONLY, *args]


class _Robot:
    """The scripted robot in a subprocess; its output lines as they come."""

    def __init__(self, *args: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(FAKE_ROBOT), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )

    def wait_for_line(self, text: str, timeout_s: float = 120.0) -> bool:
        end = time.monotonic() + timeout_s
        assert self.proc.stdout is not None
        while time.monotonic() < end:
            line = self.proc.stdout.readline()
            if not line:
                return False
            if text in line:
                return True
        return False

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def robot_args() -> list[str]:
    return ["--time-scale", "0.3"]


@pytest.fixture
def robot(ros_domain: int, robot_args: list[str]) -> Iterator[_Robot]:
    r = _Robot(*robot_args)
    assert r.wait_for_line("fake robot up", 60)
    yield r
    r.stop()


def test_no_robot_at_all_exits_5_naming_each_missing_topic(ros_domain: int) -> None:
    run = subprocess.run(_mission(), capture_output=True, text=True, timeout=90)
    assert run.returncode == 5, run.stderr
    for name in ("/vicon/morphogear", "/request_angles", "/robot_state", "/theta_angles"):
        assert name in run.stderr
    assert "did not answer" in run.stderr


@pytest.mark.parametrize("robot_args", [["--time-scale", "0.3", "--die-at-cycle", "3"]])
def test_robot_killed_mid_walk_aborts_with_exit_5_and_the_json(
    robot: _Robot, tmp_path: Path
) -> None:
    out = tmp_path / "m.json"
    run = subprocess.run(_mission("--json", str(out)), capture_output=True, text=True, timeout=180)
    assert run.returncode == 5, run.stderr
    assert "/vicon/morphogear" in run.stderr.splitlines()[-1]  # the error names the stale topic
    data = json.loads(out.read_text())
    assert data["status"] == "aborted"
    assert robot.proc.wait(timeout=10) != 0  # it died, as scripted


@pytest.mark.parametrize("robot_args", [["--time-scale", "0.3", "--pause-mocap", "0.8:1.0"]])
def test_mocap_paused_for_a_second_holds_then_finishes(robot: _Robot, tmp_path: Path) -> None:
    out = tmp_path / "m.json"
    run = subprocess.run(_mission("--json", str(out)), capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stderr
    assert "pose stale: no /vicon/morphogear" in run.stderr
    assert "pose back on /vicon/morphogear" in run.stderr
    assert json.loads(out.read_text())["status"] == "reached"


@pytest.mark.parametrize("robot_args", [["--time-scale", "1.0"]])
def test_ctrl_c_mid_walk_writes_the_json_aborted_and_exits_130(
    robot: _Robot, tmp_path: Path
) -> None:
    out = tmp_path / "m.json"
    mission = subprocess.Popen(
        _mission("--json", str(out)), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert robot.wait_for_line("cycle 2")
        mission.send_signal(signal.SIGINT)
        _, err = mission.communicate(timeout=60)
    finally:
        if mission.poll() is None:
            mission.kill()
            mission.wait()
    assert mission.returncode == 130, err
    assert json.loads(out.read_text())["status"] == "aborted"


@pytest.mark.parametrize(
    ("args", "named"),
    [(["--follower", "nobody"], "--follower"), (["--robot-wait", "-1"], "--robot-wait")],
)
def test_bad_options_exit_2_naming_the_option(ros_domain: int, args: list[str], named: str) -> None:
    run = subprocess.run(_mission(*args), capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert named in run.stderr


@pytest.mark.parametrize("robot_args", [["--follower"]])
def test_an_external_follower_walks_the_leg_to_initial(robot: _Robot, tmp_path: Path) -> None:
    out = tmp_path / "m.json"
    run = subprocess.run(
        _mission("--follower", "external", "--json", str(out)),
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert run.returncode == 0, run.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "reached" and data["simulator"]["follower"] == "external"
    assert data["goal_distance_m"] < 0.05


@pytest.mark.parametrize("robot_args", [["--clock"]])
def test_the_figure_and_the_bag_following_the_robot_clock(robot: _Robot, tmp_path: Path) -> None:
    plot, bag, out = tmp_path / "m.png", tmp_path / "run", tmp_path / "m.json"
    run = subprocess.run(
        _mission("--plot", str(plot), "--record", str(bag), "--json", str(out)),
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert run.returncode == 0, run.stderr
    assert plot.stat().st_size > 0
    assert (bag / "metadata.yaml").is_file() and list(bag.glob("*.mcap"))
    assert "following its simulated time" in run.stderr
    data = json.loads(out.read_text())
    assert data["simulator"]["use_sim_time"] is True
