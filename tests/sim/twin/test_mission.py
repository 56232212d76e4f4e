"""Missions and experiments on the twin (through the plant registry), and the video recorder."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from morphomove.mission.experiments import run_experiment
from morphomove.mission.runner import run_mission
from morphomove.status import ExitStatus
from morphomove.world.scenario import builtin_names, load_scenario


@pytest.mark.slow
def test_default_mission_walks_flies_and_walks_to_the_goal_on_the_twin():
    sc = load_scenario("paper-barrier")
    result = run_mission(sc, "twin", seed=0)
    assert result.status is ExitStatus.REACHED, result.message
    assert result.modes_executed == ["walk", "fly", "walk"]
    m = result.metrics
    assert m is not None and m.max_error_m <= 0.05
    final = result.poses[-1]
    assert np.hypot(final.x_m - sc.goal[0], final.y_m - sc.goal[1]) <= 0.15
    # flew over the wall (feet above it) and landed behind it
    assert max(p.z_m for p in result.poses) > 1.2
    assert final.x_m > 3.8 and abs(final.z_m) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in builtin_names() if n != "paper-barrier"])
def test_every_builtin_scenario_reaches_its_goal_on_the_twin(name, tmp_path):
    from morphomove.cli import main

    out = tmp_path / "m.json"  # paper-barrier: the default-mission test above
    assert main(["mission", name, "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["status"] == "reached" and data["max_error_m"] <= 0.05
    goal = load_scenario(name).goal
    assert np.hypot(*(np.array(data["trajectory"][-1][1:3]) - goal[:2])) <= 0.05


@pytest.mark.slow
def test_straight_line_with_mpc_on_the_twin_meets_table_iii():
    mpc = run_experiment("straight-line", "mpc", sim="twin", seed=1)
    assert mpc.log.status is ExitStatus.REACHED
    assert mpc.metrics.rmse_m <= 0.0091 and mpc.metrics.max_error_m <= 0.0185
    # the same twin without feedback drifts by much more (the physics' own open-loop error)
    ol = run_experiment("straight-line", "open-loop", sim="twin", seed=1)
    assert ol.metrics.rmse_m > 5 * mpc.metrics.rmse_m


VIDEO_SNIPPET = """
import sys, numpy as np
from morphomove.sim.twin.render import prepare_gl
prepare_gl()
from morphomove.robot import DEFAULT_PARAMS
from morphomove.control.commands import WalkCommand
from morphomove.sim.twin.plant import TwinPlant
from morphomove.sim.twin.render import VideoRecorder
plant = TwinPlant(DEFAULT_PARAMS, seed=0)
rec = VideoRecorder(plant.model, sys.argv[1], width=320, height=180, speed=4.0)
plant.set_frame_hook(rec)
plant.reset(np.array([1.0, 2.0, 0.0]))
plant.walk(WalkCommand(np.array([0.1, 0.1]), 0))
print(rec.close(), rec.frames)
"""


@pytest.mark.slow
def test_video_recorder_writes_an_mp4(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "walk.mp4"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    proc = subprocess.run(
        [sys.executable, "-c", VIDEO_SNIPPET, str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    frames = int(proc.stdout.split()[-1])
    assert frames >= 20  # 4.6 s simulated at 4x and 25 fps
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000


def test_video_without_an_encoder_is_a_clear_error(monkeypatch):
    from morphomove.errors import SimulatorUnavailableError
    from morphomove.sim.twin import render

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    with pytest.raises(SimulatorUnavailableError, match="video"):
        render.VideoRecorder(None, "x.mp4")
