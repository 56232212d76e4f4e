"""``morphomove ros2 follower`` on the command line: bad options exit 2 naming the option,
no ``rclpy`` exits 2 with the pip command, and SIGINT / SIGTERM end a running follower with its
summary and the package's one-line message, never a traceback."""

from __future__ import annotations

import selectors
import signal
import subprocess
import sys
import time

import pytest

from morphomove.cli import EXIT_SIGINT, EXIT_SIGTERM, main


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--bound-fraction", "1.5"], "--bound-fraction"),
        (["--bound-fraction", "0"], "--bound-fraction"),
        (["--corner-switch-m", "-0.1"], "--corner-switch-m"),
        (["--horizon", "1"], "--horizon"),
        (["--controller", "nope"], "--controller"),
        (["--robot", "nope"], "--robot"),
        (["--marker-axes", "zyxw"], "--marker-axes"),
        (["--marker-yaw-deg", "nan"], "--marker-yaw-deg"),
    ],
)
def test_bad_options_are_usage_errors_naming_the_option(argv, option, capsys):
    with pytest.raises(SystemExit) as info:
        main(["ros2", "follower", *argv])
    assert info.value.code == 2
    assert option in capsys.readouterr().err


def test_a_bound_below_the_nominal_substep_exits_2(capsys):
    assert main(["ros2", "follower", "--bound-fraction", "0.1"]) == 2
    assert "--bound-fraction" in capsys.readouterr().err


def test_without_rclpy_it_exits_2_with_the_pip_command(monkeypatch, capsys):
    import morphomove.ros2 as ros2

    monkeypatch.setattr(ros2, "rclpy_available", lambda: False)
    assert main(["ros2", "follower"]) == 2
    assert "pip install" in capsys.readouterr().err


def _wait_for(proc: subprocess.Popen[str], text: str, timeout_s: float) -> str:
    """Read ``proc``'s stdout until a line holding ``text`` (bounded wait)."""
    assert proc.stdout is not None
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    seen = ""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and text not in seen:
        if sel.select(timeout=0.5):
            line = proc.stdout.readline()
            if not line:
                break
            seen += line
    return seen


@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGINT, EXIT_SIGINT), (signal.SIGTERM, EXIT_SIGTERM)]
)
def test_a_signal_ends_the_follower_cleanly(sig, code, ros_domain):
    proc = subprocess.Popen(
        [sys.executable, "-m", "morphomove", "ros2", "follower"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert "follower ready" in _wait_for(proc, "follower ready", 120)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == code
    assert "follower: 0 cycles sent" in out, (out, err)
    assert "Traceback" not in err
