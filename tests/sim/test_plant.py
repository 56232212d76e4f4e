"""``PlantFailure``: the status is an attribute, the message is said once."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.cli import main
from morphomove.control.commands import WalkCommand
from morphomove.sim.kinematic import KinematicPlant
from morphomove.sim.plant import PlantFailure
from morphomove.status import ExitStatus


def test_message_has_no_status_prefix() -> None:
    exc = PlantFailure(ExitStatus.CONTROL_FAILED, "sub-step 0.4389 m exceeds a_max")
    assert exc.status is ExitStatus.CONTROL_FAILED
    assert str(exc) == "sub-step 0.4389 m exceeds a_max"


def test_mission_error_names_the_status_once(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def refuse(self: KinematicPlant, command: WalkCommand) -> list:
        raise PlantFailure(ExitStatus.CONTROL_FAILED, f"refused {np.size(command.substeps_m)}")

    monkeypatch.setattr(KinematicPlant, "walk", refuse)
    assert main(["mission", "open-field", "--sim", "kinematic"]) == 4
    captured = capsys.readouterr()
    text = captured.out + captured.err
    assert "control_failed: refused" in text
    assert "control_failed: control_failed" not in text
