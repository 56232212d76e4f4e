"""Trial kinds as objects: what each kind says about its trials, a kind registered from outside
the package in one call, and the one runner's resume store."""

from __future__ import annotations

import pytest

from morphomove.batch.backends import in_process, run_trials
from morphomove.batch.cache import TrialCache
from morphomove.batch.kinds import KindSetup, kind_of, label_of, register_trial_kind, trial_kinds
from morphomove.batch.sweep import make_sweep, run_sweep
from morphomove.batch.trial import Outcome, TrialResult, TrialSpec, guarded
from morphomove.errors import ScenarioError

CALLS: list[int] = []


def _square(spec: TrialSpec) -> Outcome:
    CALLS.append(spec.seed)
    return "ok", {"value": (spec.seed % 1000) ** 2}, None


def run_square_trial(spec: TrialSpec) -> TrialResult:
    """A kind of trial made outside the package: one bare function."""
    return guarded(spec, _square)


@pytest.fixture
def square_kind():
    """The kind, registered once (a registration is idempotent; it stays for the session)."""
    register_trial_kind("test-square", run_square_trial, "a seed squared")
    CALLS.clear()
    return "test-square"


def test_the_built_in_kinds_say_what_their_trials_read():
    assert trial_kinds()[:4] == ["walk", "plan", "flight", "compare"]
    walk, plan, flight = kind_of("walk"), kind_of("plan"), kind_of("flight")
    assert (walk.metric, plan.metric, flight.metric) == ("rmse_m", "energy_j", "rmse_m")
    assert walk.seeded and not plan.seeded and flight.seeded
    assert "controller" in walk.sections and "world" in plan.sections
    assert flight.sections == ("simulator",)
    assert walk.check(KindSetup()).controllers == ("mpc",)
    assert flight.check(KindSetup()).sim == "twin"  # the first plant that declares flight
    spec = TrialSpec("walk", 3, "mpc", overrides=(("controller.r", 0.2),))
    assert label_of(spec) == "straight-line mpc seed 3 controller.r=0.2"


def test_a_flight_sweep_asks_the_plant_whether_it_flies():
    sweep = make_sweep({"kind": "flight", "controllers": ["cascaded"], "seeds": 2})
    assert len(sweep.trials) == 2 and sweep.metric == "rmse_m"
    assert {t.spec.kind for t in sweep.trials} == {"flight"}
    with pytest.raises(ScenarioError, match="does not fly") as info:
        make_sweep({"kind": "flight", "sim": "kinematic"})
    assert info.value.key == "sim"
    with pytest.raises(ScenarioError, match="did you mean 'walk'") as bad:
        make_sweep({"kind": "wlak"})
    assert bad.value.key == "kind"


def test_a_kind_registered_in_one_call_runs_as_a_sweep(square_kind, tmp_path):
    sweep = make_sweep({"kind": square_kind, "seeds": 3, "seed": 5})
    assert [t.spec.kind for t in sweep.trials] == [square_kind] * 3
    done = run_sweep(sweep, tmp_path / "out", in_process())
    assert done.ran == 3 and done.failed == 0
    assert done.summary["schema_version"] == 2 and done.summary["kind"] == square_kind
    with pytest.raises(ScenarioError, match="does not read"):
        make_sweep({"kind": square_kind, "grid": {"controller.r": [1.0]}})


def test_the_runner_resumes_from_its_store(square_kind, tmp_path):
    specs = [TrialSpec(square_kind, seed) for seed in range(4)]
    cache = TrialCache(tmp_path / "kept")
    first = run_trials(specs[:2], in_process(), cache=cache)
    assert CALLS == [0, 1] and len(cache) == 2
    seen: list[int] = []
    again = run_trials(specs, in_process(), lambda i, r: seen.append(i), cache)
    assert CALLS == [0, 1, 2, 3]  # only the two missing trials ran
    assert seen == [0, 1, 2, 3]  # every result reported, in order
    assert [r.metrics["value"] for r in again] == [0, 1, 4, 9]
    assert [r.metrics for r in again[:2]] == [r.metrics for r in first]


def test_a_failed_trial_is_not_kept(tmp_path):
    cache = TrialCache(tmp_path / "kept")
    bad = TrialSpec("plan", scenario="no-such-scenario")
    (result,) = run_trials([bad], in_process(), None, cache)
    assert not result.ok and len(cache) == 0
    (tmp_path / "file").write_text("x")
    with pytest.raises(ScenarioError) as info:
        TrialCache(tmp_path / "file")
    assert info.value.key == "--resume"
