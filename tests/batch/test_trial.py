import dataclasses
import pickle

import pytest

from morphomove.batch import walk as walk_module
from morphomove.batch.kinds import run_trial, trial_runner
from morphomove.batch.plan import run_plan_trial, warm_up_planners
from morphomove.batch.trial import TrialSpec, apply_overrides, freeze
from morphomove.batch.walk import run_walk_trial
from morphomove.errors import ScenarioError
from morphomove.mission.experiments import run_experiment


def test_a_walk_trial_is_the_experiment_with_its_seed():
    spec = TrialSpec("walk", seed=4, controller="mpc", keep_run=True)
    result = run_trial(spec)
    assert result.ok and result.outcome == "reached"
    direct = run_experiment("straight-line", "mpc", seed=4)
    assert result.metrics["rmse_m"] == direct.metrics.rmse_m
    assert result.run is not None and result.metrics["cycles"] == len(direct.log.substeps_m)
    assert run_trial(TrialSpec("walk", seed=4)).run is None  # only kept when asked


def test_overrides_reach_the_controller():
    base = run_trial(TrialSpec("walk", seed=1))
    literal = run_trial(TrialSpec("walk", seed=1, overrides=(("controller.penalise", "all"),)))
    assert literal.ok and literal.metrics["rmse_m"] != base.metrics["rmse_m"]


def test_the_walk_controller_is_built_once_per_process(monkeypatch):
    built = []
    original = walk_module.make_walk_controller

    def counting(*args):
        built.append(args[0])
        return original(*args)

    monkeypatch.setattr(walk_module, "_WALKERS", {})
    monkeypatch.setattr(walk_module, "make_walk_controller", counting)
    for seed in range(3):
        assert run_trial(TrialSpec("walk", seed=seed)).ok
    assert built == ["mpc"]


def test_a_failing_trial_is_a_result_with_its_message_and_exit_code():
    result = run_trial(TrialSpec("walk", sensor="sonar"))
    assert result.status == "failed" and not result.ok
    assert result.message.startswith("ScenarioError:") and "sonar" in result.message
    assert result.exit_code == 2
    odd = run_trial(TrialSpec("teleport"))
    assert odd.status == "failed" and "teleport" in odd.message


def test_spec_hash_names_what_changes_the_numbers():
    a = TrialSpec("walk", seed=1, overrides=(("controller.r", 0.5),))
    assert a.spec_hash == TrialSpec("walk", seed=1, overrides=(("controller.r", 0.5),)).spec_hash
    assert a.spec_hash == dataclasses.replace(a, keep_run=True).spec_hash
    assert a.spec_hash != TrialSpec("walk", seed=2, overrides=a.overrides).spec_hash
    assert a.spec_hash != TrialSpec("walk", seed=1, overrides=(("controller.r", 0.6),)).spec_hash
    assert len(a.spec_hash) == 16


def test_specs_and_results_cross_process_boundaries():
    spec = TrialSpec("walk", seed=2, overrides=(("controller.q_diag", freeze([1.0, 2.0])),))
    result = run_trial(spec)
    back = pickle.loads(pickle.dumps(result))
    assert back.spec == spec and back.metrics == result.metrics


WALLED_IN = """\
world:
  size_m: [1.0, 1.0, 0.5]
  resolution_m: 0.1
  obstacles:
    - box: {min: [0.5, 0.0, 0.0], max: [0.6, 1.0, 0.5]}
start: [0.2, 0.5, 0.0]
goal: [0.8, 0.5, 0.0]
"""


def test_plan_trials_report_the_plan_and_no_path(tmp_path):
    warm_up_planners()
    walled = tmp_path / "walled.yaml"
    walled.write_text(WALLED_IN)
    blocked = run_trial(TrialSpec("plan", scenario=str(walled)))
    assert blocked.ok and blocked.outcome == "no_path" and blocked.metrics == {}
    result = run_trial(TrialSpec("plan", scenario="paper-barrier"))
    assert result.ok and result.outcome == "ok" and result.metrics["energy_j"] > 0
    energy = run_trial(
        TrialSpec("plan", scenario="paper-barrier", overrides=(("planner.objective", "energy"),))
    )
    assert energy.metrics["energy_j"] <= result.metrics["energy_j"] * (1 + 1e-9)
    missing = run_trial(TrialSpec("plan", scenario="no-such-scenario.yaml"))
    assert missing.status == "failed" and missing.exit_code == 2


def test_overrides_create_sections_and_refuse_paths_through_values():
    data = apply_overrides({"start": [0, 0, 0]}, [("controller.horizon", 5)])
    assert data == {"start": [0, 0, 0], "controller": {"horizon": 5}}
    with pytest.raises(ScenarioError, match=r"start\.x"):
        apply_overrides({"start": [0, 0, 0]}, [("start.x.y", 1)])


def test_a_batch_of_one_kind_maps_that_kinds_function():
    assert trial_runner([TrialSpec("walk"), TrialSpec("walk", seed=1)]) is run_walk_trial
    assert trial_runner([TrialSpec("plan", scenario="paper-barrier")]) is run_plan_trial
    assert trial_runner([TrialSpec("walk"), TrialSpec("plan")]) is run_trial
