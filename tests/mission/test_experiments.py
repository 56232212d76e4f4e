import json

import pytest

from morphomove.batch.tables import paper_table
from morphomove.errors import ScenarioError
from morphomove.mission.experiments import (
    comparison_json,
    experiment_path,
    run_experiment,
)
from morphomove.status import ExitStatus


def test_same_seed_gives_identical_json():
    a = comparison_json([run_experiment("straight-line", c, seed=4) for c in ("mpc", "open-loop")])
    b = comparison_json([run_experiment("straight-line", c, seed=4) for c in ("mpc", "open-loop")])
    assert json.dumps(a) == json.dumps(b)
    c = comparison_json([run_experiment("straight-line", "mpc", seed=5)])
    assert json.dumps(a) != json.dumps(c)
    for key in ("status", "rmse_m", "max_error_m", "final_error_m", "reference", "trajectory"):
        assert key in a
    assert len(a["trajectory"][0]) == 5
    assert a["runs"]["open-loop"]["controller"] == "open-loop"
    assert "improvement_percent" in a


def test_complex_xy_is_followed_with_mpc():
    run = run_experiment("complex-xy", "mpc", seed=0)
    assert run.log.status is ExitStatus.REACHED
    assert run.metrics.max_error_m < 0.03
    assert len(experiment_path("complex-xy")) >= 5


def test_paper_table_two_seeds():
    lines = []
    t = paper_table(seeds=2, progress=lines.append)
    assert len(lines) == 4
    text = t.format()
    assert "9.77" in text and "0.91" in text and "With MPC" in text
    assert t.rmse_m["mpc"].mean < t.rmse_m["open-loop"].mean
    doc = t.to_json()
    assert doc["seeds"] == [0, 1] and len(doc["per_seed"]) == 4


def test_unknown_experiment():
    with pytest.raises(ScenarioError, match="complex-xy"):
        run_experiment("zigzag", "mpc")


def test_the_experiments_are_the_registrys():
    from morphomove import roles
    from morphomove.mission.experiment_role import FLIGHT_EXPERIMENT_NAMES, get_experiment
    from morphomove.mission.experiments import FLIGHT_EXPERIMENTS, experiment_names

    names = experiment_names()
    assert names[:4] == ["straight-line", "complex-xy", "paper-table", "ablation"]
    assert names == roles.EXPERIMENTS.names() and "flight-table" in names
    assert FLIGHT_EXPERIMENT_NAMES == FLIGHT_EXPERIMENTS
    assert all(roles.EXPERIMENTS.describe(n) for n in names[:8])  # one line each
    assert get_experiment("flight-reach").needs_flight
    assert not get_experiment("paper-table").needs_flight
