"""Overrides given to whole batches (morphomove.batch.overrides) and a sweep's --set."""

import pytest

from morphomove.batch.kinds import kind_of
from morphomove.batch.overrides import add_overrides, check_key
from morphomove.batch.sweep import make_sweep, summary_document
from morphomove.batch.trial import TrialSpec
from morphomove.errors import ScenarioError


def test_check_key_names_a_section_the_kind_does_not_read():
    check_key("controller.horizon", kind_of("walk"))
    with pytest.raises(ScenarioError, match="does not read 'world'; it reads keys under robot"):
        check_key("world.obstacles", kind_of("walk"))
    with pytest.raises(ScenarioError, match="not a dotted scenario key"):
        check_key("controller..r", kind_of("walk"))


def test_add_overrides_appends_to_every_trial_and_changes_its_hash():
    specs = [
        TrialSpec(
            "walk",
            0,
            ctl,
            "kinematic",
            "straight-line",
            overrides=(("controller.penalise", "all"),),
        )
        for ctl in ("mpc", "open-loop")
    ]
    sets = (("controller.horizon", 5), ("simulator.sensor", "ideal"))
    out = add_overrides(specs, sets)
    assert [s.overrides for s in out] == [(("controller.penalise", "all"), *sets)] * 2
    assert [s.controller for s in out] == ["mpc", "open-loop"]
    assert {s.spec_hash for s in out}.isdisjoint(s.spec_hash for s in specs)
    assert add_overrides(specs, ()) == specs


@pytest.mark.parametrize(
    ("sets", "message"),
    [
        ((("controller.horizn", 5),), "--set controller.horizn=5: unknown key"),
        ((("controller.horizon", 500),), "--set controller.horizon=500: must be between 2"),
        ((("world.obstacles", ()),), "--set world.obstacles=[]: a walk trial does not read"),
    ],
)
def test_add_overrides_refuses_a_bad_key_or_value_naming_it(sets, message):
    spec = TrialSpec("walk", 0, "mpc", "kinematic", "straight-line")
    with pytest.raises(ScenarioError) as info:
        add_overrides([spec], sets)
    assert str(info.value).startswith(message)


def test_a_flight_trial_takes_only_simulator_keys():
    spec = TrialSpec("flight", 0, "cascaded", "twin", "flight-line")
    assert add_overrides([spec], (("simulator.sensor", "ideal"),))[0].overrides == (
        ("simulator.sensor", "ideal"),
    )
    with pytest.raises(ScenarioError, match="a flight trial does not read 'controller'"):
        add_overrides([spec], (("controller.horizon", 5),))


def test_sweep_set_is_fixed_in_every_trial_and_replaces_the_files_fixed_key():
    data = {
        "fixed": {"simulator.sensor": "mocap", "controller.r": 0.5},
        "grid": {"controller.horizon": [2, 3]},
    }
    sweep = make_sweep(data, overrides=(("simulator.sensor", "ideal"),))
    expected_fixed = (("controller.r", 0.5), ("simulator.sensor", "ideal"))
    assert sweep.fixed == expected_fixed and sweep.overrides == (("simulator.sensor", "ideal"),)
    for trial in sweep.trials:
        assert trial.spec.overrides[:2] == expected_fixed
    plain = make_sweep(data)
    assert {t.spec.spec_hash for t in sweep.trials}.isdisjoint(
        t.spec.spec_hash for t in plain.trials
    )
    doc = summary_document(sweep, [])
    assert doc["overrides"] == {"simulator.sensor": "ideal"}
    assert doc["fixed"] == {"controller.r": 0.5, "simulator.sensor": "ideal"}
    assert summary_document(plain, [])["overrides"] == {}


@pytest.mark.parametrize(
    ("sets", "message"),
    [
        ((("controller.horizon", 5),), "the sweep file sweeps controller.horizon"),
        ((("controller", (("r", 1.0),)),), "the sweep file sweeps controller.horizon"),
        ((("simulator.sensor", "sonar"),), "--set simulator.sensor=sonar: unknown sensor"),
        ((("planner.objective", "energy"),), "a walk trial does not read 'planner'"),
    ],
)
def test_sweep_set_refuses_a_swept_unread_or_bad_key(sets, message):
    with pytest.raises(ScenarioError, match=message) as info:
        make_sweep({"grid": {"controller.horizon": [2, 3]}}, overrides=sets)
    assert info.value.key.startswith(f"--set {sets[0][0]}")
