"""``morphomove view``: where no display exists, a clear message and exit 1."""

from __future__ import annotations

import pytest

from morphomove.cli import main
from morphomove.cli.view import NO_DISPLAY


def test_view_without_a_display_says_so_and_exits_1(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", "detour"]) == 1
    captured = capsys.readouterr()
    assert captured.err.strip() == NO_DISPLAY
    assert "--video" in captured.err and captured.out == ""


def test_view_of_an_unknown_scenario_exits_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["view", "no-such-scenario"]) == 2
    assert "no-such-scenario" in capsys.readouterr().err


def test_view_with_a_display_launches_the_viewer_on_the_twin(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    mujoco_viewer = pytest.importorskip("mujoco.viewer")
    launched = []
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(mujoco_viewer, "launch", lambda m, d: launched.append((m, d)))
    assert main(["view", "paper-barrier"]) == 0
    ((model, data),) = launched
    assert model.nbody > 10 and abs(data.qpos[0] - 1.0) < 0.01  # standing at the start
