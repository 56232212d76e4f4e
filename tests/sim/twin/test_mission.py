"""Missions and experiments on the twin (through the plant registry), and the video recorder."""

import json

import numpy as np
import pytest

from morphomove.mission.experiments import run_experiment
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.status import ExitStatus
from morphomove.world.scenario import builtin_names, load_scenario


@pytest.mark.slow
def test_default_mission_walks_flies_and_walks_to_the_goal_on_the_twin():
    sc = load_scenario("paper-barrier")
    result = run_mission(sc, MissionOptions(plant="twin", seed=0))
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
