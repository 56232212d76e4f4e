"""Software in the loop between processes: ``morphomove ros2 robot --lockstep`` in one process
and ``morphomove ros2 mission`` in another execute the default mission as ``morphomove mission``
does in one process, with the same seed.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

SEED = "0"


def _morphomove(*args: str) -> list[str]:
    return [sys.executable, "-m", "morphomove", *args]


def test_the_default_mission_over_ros2_matches_the_in_process_one(
    ros_domain: int, tmp_path: Path
) -> None:
    local_json, live_json = tmp_path / "local.json", tmp_path / "live.json"
    local = subprocess.run(
        _morphomove("mission", "--seed", SEED, "--json", str(local_json)),
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert local.returncode in (0, 4), local.stderr
    robot = subprocess.Popen(
        _morphomove("ros2", "robot", "--seed", SEED, "--lockstep"),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        live = subprocess.run(
            _morphomove(
                "ros2", "mission", "--seed", SEED, "--use-sim-time", "--json", str(live_json)
            ),
            capture_output=True,
            text=True,
            timeout=3600,
        )
    finally:
        robot.terminate()
        try:
            robot.wait(timeout=30)
        except subprocess.TimeoutExpired:
            robot.kill()
            robot.wait()
    assert live.returncode == local.returncode, live.stderr
    a, b = json.loads(local_json.read_text()), json.loads(live_json.read_text())
    assert b["status"] == a["status"]
    assert b["modes_executed"] == a["modes_executed"]
    legs = [[s["mode"] for s in d["executed_plan"]["segments"]] for d in (a, b)]
    assert legs[0] == legs[1]
    assert abs(b["goal_distance_m"] - a["goal_distance_m"]) <= 0.02
    assert abs(b["rmse_m"] - a["rmse_m"]) <= 0.002
