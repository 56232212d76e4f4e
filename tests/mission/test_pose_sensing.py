"""What the controllers and the mission see is the plant's estimate, what they record is the
truth; the sensor is chosen by the scenario's ``simulator:`` section or ``--sensor``."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest

from morphomove.cli import main
from morphomove.control.base import WalkSettings, make_walk_controller, walk_settings
from morphomove.control.commands import BodyPose
from morphomove.control.reference import PathReference
from morphomove.errors import ScenarioError
from morphomove.mission.experiments import run_experiment
from morphomove.mission.follower import follow_path
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.plant import Plant
from morphomove.sim.registry import make_plant
from morphomove.world.scenario import parse_scenario
from morphomove.world.schema import ControllerSpec

LINE = np.array([[0.0, 0.0], [1.2, 0.0]])
SETTINGS = walk_settings(ControllerSpec(), DEFAULT_PARAMS)
SCENARIO = {
    "world": {"size_m": [4.0, 2.0, 2.0], "resolution_m": 0.1},
    "start": [0.5, 1.0, 0.0],
    "goal": [2.0, 1.0, 0.0],
}


class Recording:
    """A walk controller that records what it is given, and the plant's belief and truth at
    that moment (read by the test, not by the controller)."""

    def __init__(self, plant: Plant) -> None:
        self._plant = plant
        self.inner = make_walk_controller("mpc", DEFAULT_PARAMS, SETTINGS.mpc)
        self.closed_loop = True
        self.args: list[Any] = []
        self.seen: list[tuple[BodyPose, BodyPose, BodyPose]] = []

    @property
    def solve_times_s(self) -> Any:
        return self.inner.solve_times_s

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        self.args += [path, pose, settings]
        self.inner.start(path, pose, settings)

    def command(self, pose: BodyPose, progress_m: float) -> Any:
        self.args += [pose, progress_m]
        self.seen.append((pose, self._plant.observe(), self._plant.truth()))
        return self.inner.command(pose, progress_m)


def _record(sensor: str) -> Recording:
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=1, sensor=sensor)
    plant.reset(np.zeros(3))
    walker = Recording(plant)
    follow_path(plant, LINE, walker, SETTINGS)
    assert len(walker.seen) > 3
    # the controller is given messages only, never the plant
    assert all(isinstance(a, PathReference | BodyPose | WalkSettings | float) for a in walker.args)
    return walker


def test_the_walk_controller_gets_the_estimate_not_the_truth() -> None:
    """Under motion capture the poses the walker receives are the plant's estimate, which
    differs from the truth by about the sensor's 0.3 mm."""
    walker = _record("mocap")
    offsets = []
    for given, believed, true in walker.seen:
        assert given == believed
        offsets.append(math.hypot(given.x_m - true.x_m, given.y_m - true.y_m))
    assert 0.0 < max(offsets) < 3e-3
    assert np.mean(offsets) > 2e-5  # not the truth by accident


def test_under_the_ideal_sensor_the_estimate_is_the_truth() -> None:
    for given, believed, true in _record("ideal").seen:
        assert given == believed == true


def test_the_walk_log_keeps_the_truth() -> None:
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=2, sensor="onboard")
    plant.reset(np.zeros(3))
    log = follow_path(
        plant, LINE, make_walk_controller("mpc", DEFAULT_PARAMS, SETTINGS.mpc), SETTINGS
    )
    assert log.poses[-1] == plant.truth() != plant.observe()
    assert log.goal_distance_m == pytest.approx(float(np.linalg.norm(LINE[-1] - plant.truth().xy)))


def _strip(doc: Any) -> Any:
    """A JSON document without its wall-clock times."""
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items() if not k.endswith("time_s") or k == "t_s"}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def test_a_mission_records_its_sensor_and_a_seed_repeats_it() -> None:
    sc = parse_scenario({**SCENARIO, "simulator": {"sensor": "onboard"}})
    first = run_mission(sc, MissionOptions(plant="kinematic", seed=3))
    again = run_mission(sc, MissionOptions(plant="kinematic", seed=3))
    assert first.to_json()["sensor"] == "onboard"
    assert _strip(first.to_json()) == _strip(again.to_json())
    # the argument overrides the scenario
    assert (
        run_mission(sc, MissionOptions(plant="kinematic", seed=3, sensor="ideal")).sensor == "ideal"
    )


def test_a_bad_sensor_names_its_key() -> None:
    with pytest.raises(ScenarioError) as info:  # the schema checks the sensor registry
        parse_scenario({**SCENARIO, "simulator": {"sensor": "gps"}})
    assert info.value.key == "simulator.sensor" and "mocap" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        run_mission(parse_scenario(SCENARIO), MissionOptions(plant="kinematic", sensor="gps"))
    assert info.value.key == "sensor"


def test_the_simulator_section_is_checked_like_the_others() -> None:
    with pytest.raises(ScenarioError, match=r"simulator\.sensr: unknown key; did you mean"):
        parse_scenario({**SCENARIO, "simulator": {"sensr": "mocap"}})
    with pytest.raises(ScenarioError, match=r"simulator\.disturbance"):
        parse_scenario({**SCENARIO, "simulator": {"disturbance": "stormy"}})
    spec = parse_scenario(SCENARIO).spec.simulator
    assert (spec.sensor, spec.disturbance) == ("mocap", "default")


def test_the_scenarios_disturbance_reaches_the_plant() -> None:
    ideal = {"sensor": "ideal"}
    calm = parse_scenario({**SCENARIO, "simulator": {**ideal, "disturbance": "none"}})
    windy = parse_scenario({**SCENARIO, "simulator": ideal})
    rows = [r.as_row() for r in run_mission(calm, MissionOptions(plant="kinematic", seed=0)).poses]
    assert rows == [
        r.as_row()
        for r in run_mission(windy, MissionOptions(plant="kinematic", disturbance="none")).poses
    ]
    assert rows != [
        r.as_row() for r in run_mission(windy, MissionOptions(plant="kinematic", seed=0)).poses
    ]


def test_cli_sensor_option(tmp_path, capsys) -> None:
    out = tmp_path / "e.json"
    argv = ["experiment", "straight-line", "--controller", "mpc", "--json", str(out)]
    assert main([*argv, "--sensor", "ideal"]) == 0
    assert json.loads(out.read_text())["sensor"] == "ideal"
    with pytest.raises(SystemExit) as info:
        main([*argv, "--sensor", "gps"])
    assert info.value.code == 2 and "--sensor" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "world:\n  size_m: [4.0, 2.0, 2.0]\n  resolution_m: 0.1\n"
        "start: [0.5, 1.0, 0.0]\ngoal: [2.0, 1.0, 0.0]\nsimulator:\n  sensor: gps\n"
    )
    assert main(["mission", str(bad), "--sim", "kinematic"]) == 2
    assert "simulator.sensor" in capsys.readouterr().err


def test_experiment_json_names_the_sensor() -> None:
    run = run_experiment("straight-line", "open-loop", seed=0, sensor="onboard")
    assert run.to_json()["sensor"] == "onboard"
    assert run_experiment("straight-line", "open-loop", seed=0).sensor == "mocap"
