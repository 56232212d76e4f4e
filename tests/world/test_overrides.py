"""Dotted-key overrides (morphomove.world.overrides) and Scenario.with_overrides."""

import pickle

import pytest

from morphomove.errors import ScenarioError
from morphomove.world.overrides import (
    FrozenMapping,
    apply_overrides,
    attributed,
    checked_assignments,
    freeze,
    parse_assignment,
    shown_assignment,
    thaw,
)
from morphomove.world.scenario import load_scenario, parse_scenario

BASE = {
    "world": {"size_m": [2.0, 1.0, 1.0], "resolution_m": 0.1},
    "start": [0.3, 0.5, 0.0],
    "goal": [1.3, 0.5, 0.0],
}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("controller.horizon=5", ("controller.horizon", 5)),
        ("planner.inflation_m=0.1", ("planner.inflation_m", 0.1)),
        ("controller.r=1e-3", ("controller.r", 0.001)),  # YAML 1.2 float, not the text '1e-3'
        ("planner.shortcut=false", ("planner.shortcut", False)),
        ("controller.bound_m=null", ("controller.bound_m", None)),
        ("controller.bound_m=", ("controller.bound_m", None)),
        ("simulator.sensor=onboard", ("simulator.sensor", "onboard")),
        ("world.obstacles=[]", ("world.obstacles", ())),
        ("controller.q_diag=[1, 2.5]", ("controller.q_diag", (1, 2.5))),
        ("name=run=1", ("name", "run=1")),  # the key ends at the first '='
        (" start =[0, 1, 0]", ("start", (0, 1, 0))),
    ],
)
def test_an_assignment_is_a_dotted_key_and_a_yaml_value(text, expected):
    assert parse_assignment(text) == expected


def test_a_mapping_value_is_frozen_and_thaws_back_to_the_mapping():
    key, value = parse_assignment("world.obstacles=[{box: {min: [1, 0, 0], max: [1.2, 1, 1]}}]")
    assert key == "world.obstacles"
    hash(value)
    assert isinstance(value[0], FrozenMapping)
    assert thaw(value) == [{"box": {"min": [1, 0, 0], "max": [1.2, 1, 1]}}]
    assert pickle.loads(pickle.dumps(value)) == value
    assert thaw(freeze({"b": [1, {"c": None}], "a": 2})) == {"a": 2, "b": [1, {"c": None}]}


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("controller.horizon", "expected KEY=VALUE"),
        ("=5", "not a dotted scenario key"),
        ("controller..horizon=5", "not a dotted scenario key"),
        ("controller.horizon=[1, 2", "not valid"),
        ("robot={a: 1, a: 2}", "appears twice"),
    ],
)
def test_a_bad_assignment_is_a_scenario_error_on_set(text, problem):
    with pytest.raises(ScenarioError, match=problem) as info:
        parse_assignment(text)
    assert info.value.key == "--set"


def test_apply_overrides_sets_keys_in_order_on_a_copy():
    out = apply_overrides(BASE, {"controller.horizon": 5, "start": (0.4, 0.5, 0.0)})
    assert out["controller"] == {"horizon": 5} and out["start"] == [0.4, 0.5, 0.0]
    assert "controller" not in BASE
    assert apply_overrides(BASE, [("controller.r", 1), ("controller.r", 2)])["controller"] == {
        "r": 2
    }
    with pytest.raises(ScenarioError, match="'start' is a value, not a section") as info:
        apply_overrides(BASE, [("start.x", 1)])
    assert info.value.key == "start.x"


def test_a_key_given_twice_is_refused_not_last_wins():
    pairs = [("controller.horizon", 5), ("simulator.sensor", "ideal")]
    assert checked_assignments(pairs) == tuple(pairs)
    with pytest.raises(ScenarioError, match="given twice") as info:
        checked_assignments([*pairs, ("controller.horizon", 6)])
    assert info.value.key == "--set controller.horizon"
    with pytest.raises(ScenarioError, match=r"overlaps controller\.horizon"):
        checked_assignments([*pairs, ("controller", {"r": 1})])


def test_attributed_names_the_override_an_error_comes_from():
    def parse(overrides):
        return parse_scenario(apply_overrides(BASE, overrides))

    ok = attributed(parse, [("controller.horizon", 5)])
    assert ok.spec.controller.horizon == 5
    with pytest.raises(ScenarioError) as info:
        attributed(parse, [("simulator.sensor", "ideal"), ("controller.horizn", 5)])
    assert str(info.value) == "--set controller.horizn=5: unknown key; did you mean 'horizon'?"
    with pytest.raises(ScenarioError, match=r"controller\.horizon: .*integer") as info:
        attributed(parse, [("controller", freeze({"horizon": "abc"}))])
    assert info.value.key == '--set controller={"horizon": "abc"}'
    box = freeze([{"box": {"min": [0.2, 0.4, 0.0], "max": [0.4, 0.6, 1.0]}}])  # covers start
    with pytest.raises(ScenarioError, match="start") as info:
        attributed(parse, [("controller.horizon", 5), ("world.obstacles", box)])
    assert info.value.key.startswith("--set world.obstacles=")


def test_a_shown_assignment_is_cut_short():
    assert shown_assignment("simulator.sensor", "onboard") == "simulator.sensor=onboard"
    assert shown_assignment("planner.shortcut", False) == "planner.shortcut=false"
    long = shown_assignment("world.obstacles", freeze([{"box": {"min": [0] * 3}}] * 20))
    assert long.endswith("...") and len(long) == len("world.obstacles=") + 40


def test_with_overrides_takes_dotted_keys_beside_replace():
    scenario = load_scenario("paper-barrier")
    changed = scenario.with_overrides({"controller.horizon": 5, "planner.inflation_m": 0.05})
    assert changed.spec.controller.horizon == 5 and changed.spec.planner.inflation_m == 0.05
    assert scenario.spec.controller.horizon == 3  # a copy
    same = scenario.replace(horizon=5, inflation_m=0.05)
    assert changed.spec == same.spec and changed.params == same.params
    assert scenario.with_overrides({}).spec == scenario.spec
    pairs = scenario.with_overrides([("controller.flight", "mpc")])
    assert pairs.spec.controller.flight_controller == "mpc"
    with pytest.raises(ScenarioError, match="did you mean 'horizon'") as info:
        scenario.with_overrides({"controller.horizn": 5})
    assert info.value.key == "controller.horizn"
