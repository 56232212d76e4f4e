"""``morphomove ros2 robot``'s command line: bad input exits 2 naming the option, a missing
extra exits 2 with the pip command, ``--duration`` ends the run (0)."""

from __future__ import annotations

import pytest

from morphomove.cli import main
from morphomove.cli.ros2_robot import parse_pause


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--pause-mocap", "3"], "--pause-mocap"),
        (["--pause-mocap", "-1:2"], "--pause-mocap"),
        (["--duration", "0"], "--duration"),
        (["--marker-axes", "zyxw"], "--marker-axes"),
        (["--marker-yaw-deg", "nan"], "--marker-yaw-deg"),
        (["--realtime", "--lockstep"], "not allowed with"),
    ],
)
def test_bad_options_exit_2_naming_the_option(
    argv: list[str], fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["ros2", "robot", *argv])
    assert exc.value.code == 2
    assert fragment in capsys.readouterr().err


def test_pause_window_parses() -> None:
    assert parse_pause("2.5:1") == (2.5, 1.0)


def test_robot_and_set_of_the_same_key_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["ros2", "robot", "--robot", "lab", "--set", "simulator.robot=paper"])
    assert code == 2
    assert "simulator.robot is also set by --robot" in capsys.readouterr().err


def test_an_unknown_robot_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ros2", "robot", "--robot", "nope", "--duration", "0.1"]) == 2
    assert "simulator.robot" in capsys.readouterr().err


def test_without_the_extra_it_prints_the_pip_command(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import morphomove.ros2 as ros2

    monkeypatch.setattr(ros2, "rclpy_available", lambda: False)
    assert main(["ros2", "robot"]) == 2
    assert "morphomove[ros2]" in capsys.readouterr().err


def test_a_short_run_on_the_lab_robot_ends_with_the_duration(
    ros_domain: int, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["ros2", "robot", "--robot", "lab", "--lockstep", "--answer-timeout", "0.2"]
    code = main([*argv, "--duration", "0.5", "--pause-mocap", "0.1:0.2"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "robot lab" in err and "ended (duration) after 0.50 s" in err
    assert "mocap paused at" in err and "mocap resumed at" in err
    assert "no /tf or /tf_static" in err


def test_a_short_realtime_run_without_the_executor(
    ros_domain: int, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["ros2", "robot", "--no-gait-executor", "--duration", "0.3"]) == 0
    err = capsys.readouterr().err
    assert "realtime clock, gait executor off" in err and "ended (duration)" in err
