"""``--flight-controller`` and ``controller.flight``: the flight experiments on the command
line, and a bad flight controller named on exit 2 before any work."""

from __future__ import annotations

import json

import pytest
import yaml

from morphomove.cli import main
from morphomove.cli.experiment import FLIGHT_NAMES
from morphomove.errors import ScenarioError
from morphomove.mission.flight_experiments import FLIGHT_EXPERIMENTS
from morphomove.world.scenario import parse_scenario
from morphomove.world.schema import ControllerSpec

TINY = (
    "world:\n  size_m: [4.0, 2.0, 2.0]\n  resolution_m: 0.1\n"
    "start: [0.5, 1.0, 0.0]\ngoal: [3.5, 1.0, 0.0]\n"
)


def _rc(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse types exit 2 themselves
        return int(exc.code or 0)


def test_the_parser_knows_every_flight_experiment():
    assert FLIGHT_NAMES == FLIGHT_EXPERIMENTS


def test_a_flight_experiment_writes_the_contract_and_a_figure(tmp_path, capsys):
    out, png = tmp_path / "f.json", tmp_path / "f.png"
    argv = ["experiment", "flight-reach", "--sim", "twin", "--flight-controller", "cascaded"]
    assert main([*argv, "--seed", "1", "--json", str(out), "--plot", str(png)]) == 0
    doc = json.loads(out.read_text())
    for key in ("status", "rmse_m", "max_error_m", "reference", "trajectory"):
        assert key in doc
    assert doc["experiment"] == "flight-reach" and doc["controller"] == "cascaded"
    assert doc["seed"] == 1 and doc["rotor_out_of_limits"] == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = capsys.readouterr().out
    assert "flight-reach cascaded" in text and "during the reach" in text


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["experiment", "flight-line", "--sim", "twin", "--flight-controller", "pid"],
         "--flight-controller"),
        (["experiment", "flight-line", "--sim", "kinematic"], "--sim"),
        (["experiment", "straight-line", "--flight-controller", "cascaded"],
         "--flight-controller"),
        (["experiment", "flight-line", "--sim", "twin", "--controller", "mpc"], "--controller"),
        (["mission", "--sim", "kinematic", "--flight-controller", "pid"], "--flight-controller"),
        (["experiment", "flight-table", "--sim", "twin", "--plot", "t.png"], "--plot"),
    ],
)  # fmt: skip
def test_bad_flight_options_exit_2_naming_the_option(argv, named, tmp_path, capsys):
    out = tmp_path / "x.json"
    assert _rc([*argv, "--json", str(out)]) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_the_scenario_names_the_flight_controller(tmp_path, capsys):
    assert ControllerSpec().flight_controller == "cascaded"
    good = yaml.safe_load(TINY + "controller: {flight: cascaded}\n")
    sc = parse_scenario(good)
    assert sc.spec.controller.flight_controller == "cascaded"
    # the attribute is not planner.flight's name: replace() keeps the two apart
    assert sc.replace(flight_controller="mpc").spec.controller.flight_controller == "mpc"
    assert sc.replace(flight="rrt-connect").spec.planner.flight == "rrt-connect"
    assert sc.replace(flight="rrt-connect").spec.controller.flight_controller == "cascaded"
    # one spelling in a file: the attribute's name is not a second key
    with pytest.raises(ScenarioError, match=r"unknown key; expected one of .*flight") as bad_key:
        parse_scenario(yaml.safe_load(TINY + "controller: {flight_controller: mpc}\n"))
    assert bad_key.value.key == "controller.flight_controller"
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY + "controller: {flight: pid}\n")
    out = tmp_path / "m.json"
    assert main(["mission", str(bad), "--sim", "kinematic", "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "controller.flight" in err and "pid" in err and "cascaded" in err
    assert not out.exists()
    empty = tmp_path / "empty.yaml"
    empty.write_text(TINY + "controller: {flight: ''}\n")
    assert main(["mission", str(empty), "--sim", "kinematic"]) == 2
    assert "controller.flight" in capsys.readouterr().err
