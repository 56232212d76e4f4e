"""Scenario errors a person can act on: every schema problem at once, each with its YAML line,
unknown keys with a "did you mean", offending values shown short, the message bounded."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from morphomove.errors import ParameterError, ScenarioError
from morphomove.world.problems import MESSAGE_LIMIT_CHARS, SHOWN_VALUE_CHARS, shown
from morphomove.world.scenario import load_scenario, parse_scenario
from morphomove.world.schema import BoxSpec, ScenarioSpec, WorldSpec, allowed_keys, section_model

GOOD = (Path(__file__).parent / "data" / "tiny.yaml").read_text(encoding="utf-8")
"""A small valid scenario (a 4 x 2 m world with one wall), shared by the loader tests."""


def _error(tmp_path, text: str) -> ScenarioError:
    path = tmp_path / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    return info.value


def test_every_schema_problem_is_listed_with_its_line_and_a_suggestion(tmp_path):
    text = GOOD.replace("resolution_m: 0.1", "resolution_m: -0.1").replace(
        "inflation_m: 0.0", "inflaton_m: 0.0"
    )
    err = _error(tmp_path, text)
    lines = str(err).splitlines()
    assert lines == [
        "planner.inflaton_m: unknown key; did you mean 'inflation_m'? (line 10)",
        "  world.resolution_m: Input should be greater than 0 (got -0.1) (line 4)",
    ]
    assert err.key == "planner.inflaton_m"  # the first problem's
    assert err.exit_code == 2


def test_an_unknown_key_does_not_hide_the_checks_of_the_rest(tmp_path):
    """The unknown-key pass and the checks that need a valid file both run: a goal outside
    the world and a start in a wall were reported only on the run after the key was fixed."""
    text = GOOD.replace("inflation_m: 0.0", "inflaton_m: 0.0")
    text = text.replace("goal: [3.5, 1.0, 0.0]", "goal: [9.5, 1.0, 0.0]")
    lines = str(_error(tmp_path, text)).splitlines()
    assert lines[0].startswith("planner.inflaton_m: unknown key")
    assert any(
        ln.startswith("  goal: goal (9.5, 1, 0) is outside the world bounds") for ln in lines
    )
    # a valid file with the same two ends reports both ends at once
    both = GOOD.replace("goal: [3.5, 1.0, 0.0]", "goal: [9.5, 1.0, 0.0]")
    both = both.replace("start: [0.5, 1.0, 0.0]", "start: [0.5, 9.0, 0.0]")
    lines = str(_error(tmp_path, both)).splitlines()
    assert [ln.split(":")[0].strip() for ln in lines] == ["start", "goal"]


def test_a_misspelt_required_key_is_one_problem(tmp_path):
    err = _error(tmp_path, GOOD.replace("resolution_m:", "resolutoin_m:"))
    # not also "world.resolution_m: required key is missing": the suggestion says it
    assert str(err) == "world.resolutoin_m: unknown key; did you mean 'resolution_m'? (line 4)"
    assert err.key == "world.resolutoin_m"


def test_an_unknown_key_without_a_close_name_lists_the_allowed_ones(tmp_path):
    err = _error(tmp_path, GOOD + "colour: red\n")
    assert str(err) == (
        "colour: unknown key; expected one of name, description, world, start, goal, planner, "
        "robot, controller, simulator (line 11)"
    )


def test_a_missing_key_points_at_its_mapping(tmp_path):
    err = _error(tmp_path, GOOD.replace("    - box: {min: [1.5, 0.0, 0.0], ", "    - box: {"))
    assert str(err) == "world.obstacles.0.box.min: required key is missing (line 6)"


def test_checks_after_the_schema_name_the_line_too(tmp_path):
    err = _error(tmp_path, GOOD.replace("start: [0.5,", "start: [-0.5,"))
    assert err.key == "start"
    assert str(err).startswith("start: start (-0.5, 1, 0) is outside the world bounds")
    assert str(err).endswith("(line 7)")
    err = _error(tmp_path, GOOD + "controller: {bound_m: 1.0}\n")
    assert err.key == "controller.bound_m" and str(err).endswith("(line 11)")


def test_parse_scenario_without_lines_gives_no_line_numbers():
    with pytest.raises(ScenarioError) as info:
        parse_scenario({"world": {"size_m": [1, 1, 1], "resolutoin_m": 0.1}})
    text = str(info.value)
    assert "did you mean 'resolution_m'?" in text and "line" not in text
    assert "start: required key is missing" in text and "goal: required key is missing" in text


def test_robot_keys_get_a_suggestion_and_keep_their_error_class(tmp_path):
    err = _error(tmp_path, GOOD + "robot:\n  tibia: 0.2\n  femur_m: [1, 2]\n")
    assert isinstance(err, ParameterError)
    assert str(err).splitlines() == [
        "robot.tibia: unknown robot parameter; did you mean 'tibia_m'? (line 12)",
        "  robot.femur_m: must be a number, got [1, 2] (line 13)",
    ]
    err = _error(tmp_path, GOOD + "robot: {wings: 2, theta0_range_rad: [0.1]}\n")
    assert str(err).splitlines() == [
        "robot.wings: unknown robot parameter; see morphomove.robot.MorphoGearParams (line 11)",
        "  robot.theta0_range_rad: must be a list of 2 numbers, got [0.1] (line 11)",
    ]


def test_robot_and_schema_problems_are_reported_together(tmp_path):
    err = _error(tmp_path, GOOD.replace("resolution_m: 0.1", "resolution_m: 0") + "robot: {x: 1}\n")
    assert type(err) is ScenarioError
    assert [line.split(":")[0].strip() for line in str(err).splitlines()] == [
        "robot.x",
        "world.resolution_m",
    ]


def test_unknown_builtin_name_suggests_the_close_one():
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper-barier")
    assert "did you mean 'paper-barrier'?" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        load_scenario("zzzz")
    assert "did you mean" not in str(info.value)
    assert "unknown built-in scenario 'zzzz': known are " in str(info.value)


def test_shown_values_are_short():
    assert shown(-0.1) == "-0.1"
    assert shown([1, 2]) == "[1, 2]"
    for value in (list(range(100_000)), "x" * 10_000, {str(i): [i] * 50 for i in range(50)}):
        text = shown(value)
        assert len(text) <= SHOWN_VALUE_CHARS and "..." in text


def test_a_huge_list_gives_a_short_message(tmp_path):
    err = _error(tmp_path, GOOD.replace("[0.5, 1.0, 0.0]", "[" + ", ".join(["0"] * 100_000) + "]"))
    assert err.key == "start"
    assert "not 100000" in str(err) and "(got [0, 0, 0, 0, 0, 0, ...]) (line 7)" in str(err)
    assert len(str(err)) < 1024


def test_thousands_of_problems_are_counted_not_listed(tmp_path):
    many = "  obstacles: [" + ", ".join(["1"] * 100_000) + "]\n"
    err = _error(tmp_path, GOOD.replace("  obstacles:\n", many + "  other:\n"))
    text = str(err)
    assert len(text) <= MESSAGE_LIMIT_CHARS < 1024
    assert text.startswith("world.other: unknown key")
    assert "  world.obstacles.0: Input should be a mapping" in text
    assert text.splitlines()[-1].startswith("  (and ") and "more problems)" in text


def test_a_long_duplicate_key_is_shown_short(tmp_path):
    key = "k" * 500
    err = _error(tmp_path, GOOD + f"{key}: 1\n{key}: 2\n")
    assert "appears twice" in str(err) and len(str(err)) < 300


ALIAS_BOMB = "name:\n  a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
    f"  {n}: &{n} [{','.join(['*' + p] * 9)}]\n"
    for p, n in zip("abcdefgh", "bcdefghi", strict=True)
)  # 9 ** 9 leaves once expanded


@pytest.mark.parametrize(
    "text",
    [
        ALIAS_BOMB + GOOD.removeprefix("name: tiny\n"),
        ALIAS_BOMB.replace("name:", "robot:") + "  tibia_m: *i\n" + GOOD,
        ALIAS_BOMB.replace("name:", "description:") + GOOD.removeprefix("name: tiny\n"),
    ],
    ids=["name", "robot", "description"],
)
def test_an_alias_bomb_fails_fast_with_a_short_message(tmp_path, text):
    path = tmp_path / "bomb.yaml"
    path.write_text(text, encoding="utf-8")
    script = textwrap.dedent(
        f"""
        import json, time
        from morphomove.errors import ScenarioError
        from morphomove.world.scenario import load_scenario
        t0 = time.perf_counter()
        try:
            load_scenario({str(path)!r})
            message = ""
        except ScenarioError as exc:
            message = str(exc)
        print(json.dumps({{"s": time.perf_counter() - t0, "message": message}}))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, check=True
    )
    out = json.loads(done.stdout)
    assert out["s"] < 2.0
    assert 0 < len(out["message"]) < 1024


def test_section_models_and_their_keys():
    assert section_model(()) is ScenarioSpec
    assert section_model(("world",)) is WorldSpec
    assert section_model(("world", "obstacles", 3, "box")) is BoxSpec
    assert section_model(("robot",)) is None and section_model(("nope",)) is None
    assert allowed_keys(("world", "obstacles", 0, "box")) == ["min", "max"]
    assert "resolution_m" in allowed_keys(("world",)) and allowed_keys(("start",)) == []


def test_line_table_is_the_same_with_libyaml_and_pure_python():
    import yaml

    from morphomove.world.safe_yaml import node_lines

    if not hasattr(yaml, "CSafeLoader"):
        pytest.skip("PyYAML built without libyaml")
    tables = [
        node_lines(yaml.compose(GOOD, Loader=loader))
        for loader in (yaml.SafeLoader, yaml.CSafeLoader)
    ]
    assert tables[0] == tables[1]
    assert tables[0]["world.resolution_m"] == 4 and tables[0]["world.obstacles.0.box.max"] == 6


NAMED_KEYS = [
    ("planner", "objective", "energi", "unknown planner 'energi'", "did you mean 'energy'?"),
    ("planner", "flight", "rrt-conect", "unknown flight planner 'rrt-conect'", "'rrt-connect'?"),
    ("controller", "solver", "daq", "unknown QP solver 'daq'", "did you mean 'daqp'?"),
    ("controller", "flight", "cascade", "unknown flight controller 'cascade'", "'cascaded'?"),
    ("simulator", "sensor", "mocapp", "unknown sensor 'mocapp'", "did you mean 'mocap'?"),
    ("simulator", "disturbance", "rugh", "unknown disturbance profile 'rugh'", "'rough'?"),
]


@pytest.mark.parametrize(("section", "key", "value", "unknown", "hint"), NAMED_KEYS)
def test_a_name_is_checked_against_its_registry_with_its_line(
    tmp_path, section, key, value, unknown, hint
):
    from morphomove.world.scenario import load_scenario

    text = (
        "world:\n  size_m: [4.0, 2.0, 2.0]\n  resolution_m: 0.1\n"
        "start: [0.5, 1.0, 0.0]\ngoal: [3.5, 1.0, 0.0]\n"
        f"{section}:\n  {key}: {value}\n"
    )
    path = tmp_path / "named.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == f"{section}.{key}"
    message = str(info.value)
    assert unknown + ": known are " in message
    assert hint in message
    assert message.endswith("(line 7)")


def test_a_name_registered_before_loading_is_accepted():
    from morphomove import roles
    from morphomove.world.scenario import load_scenario

    base = load_scenario("paper-barrier")
    with pytest.raises(ScenarioError, match="unknown sensor 'laser'"):
        base.replace(simulator={"sensor": "laser"})
    with roles.SENSORS.registered("laser", "tests.nowhere:Laser", "a laser tracker"):
        scenario = base.replace(simulator={"sensor": "laser"})
    assert scenario.spec.simulator.sensor == "laser"
    assert "laser" not in roles.SENSORS
