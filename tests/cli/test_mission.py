import json
import os
import subprocess
import sys

import pytest

from morphomove.cli import main
from morphomove.sim.kinematic import KinematicPlant
from morphomove.sim.plant import PlantFailure
from morphomove.sim.twin.render import GL_PACKAGES
from morphomove.status import ExitStatus

NO_PATH = """
world:
  size_m: [4.0, 2.0, 2.0]
  resolution_m: 0.1
  obstacles:
    - box: {min: [2.0, 0.0, 0.0], max: [2.2, 2.0, 2.0]}
start: [0.5, 1.0, 0.0]
goal: [3.5, 1.0, 0.0]
"""


@pytest.mark.slow
def test_default_mission_writes_json_and_plot(tmp_path, capsys):
    out, png = tmp_path / "m.json", tmp_path / "m.png"
    assert main(["mission", "--json", str(out), "--plot", str(png)]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached"
    assert doc["modes_executed"] == ["walk", "fly", "walk"]
    for key in ("rmse_m", "max_error_m", "final_error_m", "reference", "trajectory", "plan"):
        assert key in doc
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    captured = capsys.readouterr()
    assert "take_off" in captured.err and "goal_reached" in captured.err
    assert "status: reached" in captured.out


def test_a_fly_only_mission_writes_null_metrics_with_the_reason(tmp_path, capsys):
    out = tmp_path / "m.json"
    args = ["mission", "--sim", "kinematic", "--objective", "energy", "--json", str(out)]
    assert main(args) == 0
    doc = json.loads(out.read_text())
    assert doc["schema_version"] == 2 and doc["modes_executed"] == ["fly"]
    assert doc["rmse_m"] is None and doc["max_error_m"] is None and doc["final_error_m"] is None
    assert doc["metrics_reason"] == "no walk segment was executed"
    assert "walk tracking: none (no walk segment was executed)" in capsys.readouterr().out


def test_video_and_live_need_a_plant_that_renders(tmp_path, capsys):
    from morphomove.sim.registry import plant_declares

    assert plant_declares("twin").renders and not plant_declares("kinematic").renders
    for flag in (["--video", str(tmp_path / "m.mp4")], ["--live"]):
        assert main(["mission", "--sim", "kinematic", *flag]) == 2
        assert "a plant that renders, not 'kinematic'" in capsys.readouterr().err


def test_no_path_exits_3_and_writes_nothing(tmp_path, capsys):
    sc = tmp_path / "closed.yaml"
    sc.write_text(NO_PATH)
    out, png = tmp_path / "m.json", tmp_path / "m.png"
    assert main(["mission", str(sc), "--json", str(out), "--plot", str(png)]) == 3
    assert not out.exists() and not png.exists()
    assert "no path" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--seed", "-1"], "--seed"),
        (["--horizon", "1"], "--horizon"),
        (["--sim", "unity"], "--sim"),
        (["--sim", "kinematic", "--video", "v.mp4"], "--video"),
        (["--objective", "nope"], "--objective"),
    ],
)
def test_bad_options_exit_2_before_any_work(argv, named, tmp_path, capsys):
    out = tmp_path / "m.json"
    try:
        rc = main(["mission", *argv, "--json", str(out)])
    except SystemExit as exc:  # argparse types exit 2 themselves
        rc = exc.code
    assert rc == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_bad_input_exits_2(tmp_path, capsys):
    assert main(["mission", "no-such-scenario"]) == 2
    assert "no-such-scenario" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["mission", "--horizon", "0"])
    assert info.value.code == 2
    assert "--horizon" in capsys.readouterr().err


def test_failed_mission_exits_4_and_still_writes_json(tmp_path, monkeypatch, capsys):
    def crash(self, command, controller=None):
        raise PlantFailure(ExitStatus.COLLIDED, "forced crash")

    monkeypatch.setattr(KinematicPlant, "fly", crash)
    out = tmp_path / "m.json"
    assert main(["mission", "--sim", "kinematic", "--json", str(out)]) == 4
    assert json.loads(out.read_text())["status"] == "collided"
    assert "forced crash" in capsys.readouterr().err


def test_a_start_in_the_air_is_refused_for_missions(tmp_path, capsys):
    sc = tmp_path / "air.yaml"
    sc.write_text(
        "world:\n  size_m: [4.0, 2.0, 2.0]\n  resolution_m: 0.1\n"
        "start: [0.5, 1.0, 1.0]\ngoal: [3.5, 1.0, 0.0]\n"
    )
    out = tmp_path / "m.json"
    assert main(["mission", str(sc), "--sim", "kinematic", "--json", str(out)]) == 2
    assert "start" in capsys.readouterr().err
    assert not out.exists()
    assert main(["plan", str(sc)]) == 0  # planning from the air is fine: it lands first


def test_objective_option_picks_the_planner(tmp_path):
    out = tmp_path / "m.json"
    argv = ["mission", "paper-barrier", "--objective", "energy", "--sim", "kinematic"]
    assert main([*argv, "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached"
    assert doc["objective"] == "energy" and doc["plan"]["objective"] == "energy"


def test_the_command_and_the_python_api_default_to_the_same_plant(capsys):
    from morphomove.cli.mission import DEFAULT_SIM
    from morphomove.mission.setup import DEFAULT_PLANT

    assert DEFAULT_SIM == DEFAULT_PLANT == "twin"
    with pytest.raises(SystemExit) as info:
        main(["mission", "--help"])
    assert info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "default twin, the MuJoCo digital twin, as for run_mission()" in text


NO_GL_SNIPPET = """
import ctypes.util, sys
ctypes.util.find_library = lambda name: None  # this machine has no OpenGL library at all
from morphomove.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_video_without_an_opengl_backend_fails_clearly_before_the_mission(tmp_path, backend):
    out, video = tmp_path / "m.json", tmp_path / "v.mp4"
    args = ["mission", "detour", "--video", str(video), "--json", str(out)]
    proc = subprocess.run(
        [sys.executable, "-c", NO_GL_SNIPPET, *args],
        capture_output=True,
        text=True,
        env={**os.environ, "MUJOCO_GL": backend},
        timeout=300,
        check=False,
    )
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert "no OpenGL backend" in proc.stderr and GL_PACKAGES[backend] in proc.stderr
    assert "internal error" not in proc.stderr
    assert "walk_start" not in proc.stderr and "planning" not in proc.stderr  # nothing ran
    assert list(tmp_path.iterdir()) == []  # no JSON, no video, no temporary file


def test_video_without_an_encoder_fails_before_any_work(tmp_path, monkeypatch, capsys):
    import morphomove.mission.runner as runner

    def no_work(*args, **kwargs):
        raise AssertionError("the mission ran before the video was checked")

    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL") or "egl")  # restored after
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    monkeypatch.setattr(runner, "run_mission", no_work)
    out, video = tmp_path / "m.json", tmp_path / "v.mp4"
    assert main(["mission", "--video", str(video), "--json", str(out)]) == 2  # a missing extra
    err = capsys.readouterr().err
    assert "--video (an mp4 encoder" in err and "pip install 'morphomove[video]'" in err
    assert list(tmp_path.iterdir()) == []


def test_a_failing_json_replaces_no_earlier_output(tmp_path, monkeypatch, capsys):
    from morphomove.mission.results import MissionResult

    png, out = tmp_path / "m.png", tmp_path / "m.json"
    png.write_bytes(b"old figure")
    out.write_text("old json")
    monkeypatch.setattr(MissionResult, "to_json", lambda self: {"bad": float("nan")})
    argv = ["mission", "detour", "--sim", "kinematic", "--plot", str(png), "--json", str(out)]
    assert main(argv) == 1
    assert png.read_bytes() == b"old figure" and out.read_text() == "old json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json", "m.png"]
    assert "wrote" not in capsys.readouterr().out
