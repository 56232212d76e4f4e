"""Every number of a scenario has a physical range, and no YAML input crashes or hangs the loader.

Each case below once crashed (a traceback: OverflowError, MemoryError, RecursionError,
UnicodeEncodeError, NaN in the JSON) or hung (an MPC of a million stages); now it is a
:class:`ScenarioError` (exit 2) naming the key, with a short message, returned at once.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from morphomove.errors import ScenarioError
from morphomove.world import safe_yaml
from morphomove.world.safe_yaml import LOADERS, MAX_DEPTH
from morphomove.world.scenario import builtin_names, load_scenario, parse_scenario

GOOD = (Path(__file__).parent / "data" / "tiny.yaml").read_text(encoding="utf-8")
"""A small valid scenario (a 4 x 2 m world with one wall), shared by the loader tests."""

HIDDEN = "  hidden_obstacles:\n    - box: {min: [2.5, 0.0, 0.0], max: [2.6, 2.0, 1.0]}\n"

# (id, scenario text, the key the error names, words in the message)
CASES: list[tuple[str, str, str, str]] = [
    (
        "huge-inflation",
        GOOD.replace("inflation_m: 0.0", "inflation_m: 1e308"),
        "planner.inflation_m",
        "between 0 and 10 m",
    ),
    (
        "huge-box-corner",
        GOOD.replace("max: [1.8, 2.0, 1.0]", "max: [1e308, 2.0, 1.0]"),
        "world.obstacles.0.box.max.0",
        "between -1e+06 and 1e+06 m",
    ),
    (
        "denormal-resolution",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 5e-324"),
        "world.resolution_m",
        "between 0.001 and 10 m",
    ),
    (
        "huge-hidden-box",
        GOOD.replace("start:", HIDDEN.replace("2.6,", "1e308,") + "start:"),
        "world.hidden_obstacles.0.box.max.0",
        "between -1e+06 and 1e+06 m",
    ),
    ("huge-mass", GOOD + "robot: {mass_kg: 1e308}\n", "robot.mass_kg", "between 6 and 100 kg"),
    (
        "400-digit-rotor-count",
        GOOD + "robot: {rotor_count: " + "9" * 400 + "}\n",
        "robot.rotor_count",
        "between 4 and 12",
    ),
    (
        "huge-propeller",
        GOOD + "robot: {propeller_diameter_m: 1e200}\n",
        "robot.propeller_diameter_m",
        "between 0.05 and 2 m",
    ),
    (
        "huge-substep-time",
        GOOD + "robot: {walk_substep_time_s: 1e300}\n",
        "robot.walk_substep_time_s",
        "between 0.01 and 60 s",
    ),
    ("tiny-mass", GOOD + "robot: {mass_kg: 0.001}\n", "robot.mass_kg", "between 6 and 100 kg"),
    ("many-rotors", GOOD + "robot: {rotor_count: 20000}\n", "robot.rotor_count", "4 and 12"),
    (
        "tiny-walk-step",
        GOOD + "robot: {walk_step_length_m: 1e-300}\n",
        "robot.walk_step_length_m",
        "between 0.001 and 2 m",
    ),
    (
        "tiny-controller-step",
        GOOD + "controller: {step_length_m: 1e-6}\n",
        "controller.step_length_m",
        "between 0.001 and 10 m",
    ),
    (
        "million-horizon",
        GOOD + "controller: {horizon: 1000000}\n",
        "controller.horizon",
        "between 2 and 50 sub-steps",
    ),
    (
        "slow-horizon",
        GOOD + "controller: {horizon: 500}\n",
        "controller.horizon",
        "between 2 and 50 sub-steps",
    ),
    (
        "huge-max-cells",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 0.1\n  max_cells: 100000000000000"),
        "world.max_cells",
        "between 1 and 2e+08 cells",
    ),
    (
        "float-max-cells",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 0.1\n  max_cells: 1e14"),
        "world.max_cells",
        "integer",
    ),
    (
        "huge-sensor-range",
        GOOD.replace("inflation_m: 0.0", "inflation_m: 0.0\n  sensor_range_m: 1e9"),
        "planner.sensor_range_m",
        "between 0.01 and 100 m",
    ),
    (
        "huge-weight",
        GOOD + "controller: {q_diag: [1e300, 3.0]}\n",
        "controller.q_diag.0",
        "between 1e-06 and 1e+06",
    ),
    ("tiny-r", GOOD + "controller: {r: 1e-300}\n", "controller.r", "between 1e-06 and 1e+06"),
    (
        "huge-tolerance",
        GOOD + "controller: {goal_tolerance_m: 1e9}\n",
        "controller.goal_tolerance_m",
        "between 0.001 and 1 m",
    ),
    (
        "huge-world",
        GOOD.replace("size_m: [4.0, 2.0, 2.0]", "size_m: [4.0, 1e300, 2.0]"),
        "world.size_m.1",
        "between 0.01 and 10000 m",
    ),
    (
        "huge-start",
        GOOD.replace("start: [0.5,", "start: [1e300,"),
        "start.0",
        "between -1e+06 and 1e+06 m",
    ),
    (
        "unhashable-robot-key",
        GOOD + "robot:\n  ? [a, b]\n  : 1\n",
        "robot",
        "a key must be a plain value, not a list",
    ),
    (
        "nested-300-deep",
        GOOD + "description: " + "[" * 300 + "]" * 300 + "\n",
        "description" + ".0" * (MAX_DEPTH - 1),
        f"nest deeper than {MAX_DEPTH} levels (line 11)",
    ),
    (
        "nested-2000-deep",  # beyond libyaml's own limit of 1000 levels
        GOOD + "description: " + "[" * 2000 + "]" * 2000 + "\n",
        "description" + ".0" * (MAX_DEPTH - 1),
        f"nest deeper than {MAX_DEPTH} levels (line 11)",
    ),
    (
        "block-nested-1200-deep",
        GOOD + "description:\n" + "".join(" " * n + "a:\n" for n in range(1, 1201)) + "  " * 601,
        "description" + ".a" * (MAX_DEPTH - 1),
        f"nest deeper than {MAX_DEPTH} levels (line {11 + MAX_DEPTH})",
    ),
    (
        "recursive-alias",
        GOOD + "description: &a [*a]\n",
        "description.0",
        "contains it",
    ),
    (
        "alias-bomb-in-a-number",
        GOOD.replace("inflation_m: 0.0", "inflation_m: *i").replace(
            "planner:",
            "x: &a [1,1,1,1,1,1,1,1,1]\n"
            + "".join(
                f"{n}: &{n} [{','.join(['*' + p] * 9)}]\n"
                for p, n in zip("abcdefgh", "bcdefghi", strict=True)
            )
            + "planner:",
        ),
        "planner.inflation_m",
        "more than the limit of 1,000,000",
    ),
]


def _load_error(tmp_path, text: str) -> tuple[ScenarioError, float]:
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    return info.value, time.perf_counter() - t0


@pytest.fixture(params=sorted(LOADERS))
def loader(request, monkeypatch):
    """Run the test with each YAML loader (libyaml's and the pure-Python one)."""
    monkeypatch.setattr(safe_yaml, "LOADER", LOADERS[request.param])
    return request.param


@pytest.mark.parametrize(
    ("text", "key", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_out_of_range_or_hostile_input_is_a_short_scenario_error(
    tmp_path, loader, text, key, words
):
    err, seconds = _load_error(tmp_path, text)
    assert err.exit_code == 2
    assert err.key == key, str(err)
    assert words in str(err)
    assert str(err).startswith(f"{key}: ")
    assert len(str(err).encode("utf-8")) < 1024
    assert seconds < 2.0


def test_the_range_names_the_unit_and_the_value():
    with pytest.raises(ScenarioError) as info:
        parse_scenario(yaml.load(GOOD + "robot: {mass_kg: 1e308}\n", Loader=LOADERS["python"]))
    assert str(info.value).startswith("robot.mass_kg: must be between 6 and 100 kg (")
    assert "got 1e+308" in str(info.value)


def test_a_top_level_unhashable_key_is_refused(tmp_path, loader):
    err, _ = _load_error(tmp_path, GOOD + "? [a, b]\n: 1\n")
    assert "a key must be a plain value, not a list (line 11)" in str(err)


def test_a_lone_surrogate_is_refused_naming_the_key(tmp_path, monkeypatch):
    """The pure-Python loader reads ``"\\ud800"`` into a string no encoder can print: refused
    at load, naming the key. libyaml refuses the escape itself, as invalid YAML."""
    text = GOOD.replace("name: tiny", 'name: "tiny\\ud800"')
    monkeypatch.setattr(safe_yaml, "LOADER", LOADERS["python"])
    err, _ = _load_error(tmp_path, text)
    assert err.key == "name"
    assert "not valid Unicode" in str(err) and "(line 1)" in str(err)
    str(err).encode("utf-8")  # the message itself is printable
    key_err, _ = _load_error(tmp_path, GOOD + 'robot: {"mass\\udfff": 1}\n')
    assert key_err.key == "robot.mass\\udfff"
    str(key_err).encode("utf-8")
    if "libyaml" in LOADERS:
        monkeypatch.setattr(safe_yaml, "LOADER", LOADERS["libyaml"])
        err, _ = _load_error(tmp_path, text)
        assert "not valid YAML" in str(err) and "(line 1, column" in str(err)


def test_an_integer_too_long_to_read_is_a_scenario_error(tmp_path, loader):
    err, _ = _load_error(tmp_path, GOOD + "robot: {rotor_count: " + "9" * 5000 + "}\n")
    assert "cannot read a value" in str(err) and len(str(err)) < 1024


def test_an_impossible_date_is_a_scenario_error(tmp_path, loader):
    err, _ = _load_error(tmp_path, GOOD.replace("name: tiny", "name: 2001-13-45"))
    assert "cannot read a value" in str(err)


def test_an_empty_tagged_number_is_a_scenario_error(tmp_path, loader):
    """PyYAML's constructor fails on ``!!float ""`` with an IndexError (was: internal error)."""
    for tagged in ('!!float ""', '!!int ""'):
        err, _ = _load_error(tmp_path, GOOD.replace("inflation_m: 0.0", f"inflation_m: {tagged}"))
        assert "cannot read a value" in str(err)


def test_syntax_errors_keep_pyyamls_reason_and_position(tmp_path, loader):
    err, _ = _load_error(tmp_path, "world:\n  size_m: [1, 2, 3]\n  a: b: c\n")
    assert str(err).endswith(
        "is not valid YAML: mapping values are not allowed here (line 3, column 7)"
    ) or str(err).endswith(
        "is not valid YAML: mapping values are not allowed in this context (line 3, column 7)"
    )


MERGE = """\
world:
  size_m: [4.0, 2.0, 2.0]
  resolution_m: 0.1
  obstacles:
    - box: &wall {min: [1.5, 0.0, 0.0], max: [1.8, 2.0, 1.0]}
    - box: {<<: *wall, min: [1.6, 0.0, 0.0]}
start: [0.5, 1.0, 0.0]
goal: [3.5, 1.0, 0.0]
controller:
  <<: [{horizon: 4, r: 0.3}, {horizon: 5, q_diag: [2.0, 2.0]}]
  r: 0.5
"""


def test_merge_keys_take_the_missing_keys_and_the_own_keys_win(tmp_path, loader):
    path = tmp_path / "merge.yaml"
    path.write_text(MERGE, encoding="utf-8")
    sc = load_scenario(str(path))
    assert sc.boxes[1] == ((1.6, 0.0, 0.0), (1.8, 2.0, 1.0))  # max merged, min its own
    ctl = sc.spec.controller
    assert (ctl.horizon, ctl.r, ctl.q_diag) == (4, 0.5, (2.0, 2.0))  # the first merged wins


def test_a_merge_of_a_non_mapping_is_invalid_yaml(tmp_path, loader):
    err, _ = _load_error(tmp_path, GOOD + "controller: {<<: [1, 2]}\n")
    assert "expected a mapping for merging" in str(err)


def test_duplicate_keys_are_still_refused_beside_a_merge(tmp_path, loader):
    err, _ = _load_error(tmp_path, MERGE + "  r: 0.6\n")
    assert "appears twice" in str(err)


def test_nesting_at_the_limit_loads_as_far_as_the_schema(tmp_path, loader):
    """64 levels are read (the schema then refuses the value); 65 are not."""
    ok = GOOD + "description: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1) + "\n"
    err, _ = _load_error(tmp_path, ok)
    assert "nest deeper" not in str(err) and err.key == "description"


def test_every_builtin_loads_with_both_loaders(loader):
    for name in builtin_names():
        scenario = load_scenario(name)
        assert scenario.name == name
        assert scenario.spec.world.resolution_m > 0


def test_text_without_a_utf8_form_is_refused_in_a_scenario_built_in_code():
    data = yaml.load(GOOD, Loader=LOADERS["python"])
    for key in ("name", "description"):
        with pytest.raises(ScenarioError) as info:
            parse_scenario({**data, key: "wall\ud800"})
        assert info.value.key == key and "not valid Unicode" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        parse_scenario({**data, "planner": {"objective": "\udc80"}})
    assert info.value.key == "planner.objective"


def test_the_node_limit_counts_what_aliases_add_not_what_the_file_writes(
    monkeypatch, tmp_path: Path
) -> None:
    """A big world written out in full loads; the same growth through aliases is refused."""
    monkeypatch.setattr(safe_yaml, "MAX_NODES", 1000)
    boxes = "".join(
        f"    - box: {{min: [{1 + 0.01 * i:.2f}, 3.0, 0.0], "
        f"max: [{1.005 + 0.01 * i:.3f}, 3.1, 0.5]}}\n"
        for i in range(200)
    )  # 200 boxes: about 2,600 nodes written
    text = (
        "world:\n  size_m: [8.0, 4.0, 2.0]\n  resolution_m: 0.1\n  obstacles:\n"
        + boxes
        + "start: [0.5, 0.5, 0.0]\ngoal: [7.5, 0.5, 0.0]\n"
    )
    big = tmp_path / "big.yaml"
    big.write_text(text)
    assert len(load_scenario(big).boxes) == 200
    bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
    bomb += "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nname: x\n"  # 1,000+ added
    bombed = tmp_path / "bomb.yaml"
    bombed.write_text(bomb)
    with pytest.raises(ScenarioError, match="more than the limit of 1,000"):
        load_scenario(bombed)
