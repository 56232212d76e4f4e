"""The scenario loader: every bad input is a ScenarioError naming the key (contract: exit 2)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from morphomove.errors import GridTooLargeError, ScenarioError
from morphomove.world.grid import build_grid
from morphomove.world.scenario import builtin_descriptions, builtin_names, load_scenario

GOOD = (Path(__file__).parent / "data" / "tiny.yaml").read_text(encoding="utf-8")
"""A small valid scenario (a 4 x 2 m world with one wall), shared by the loader tests."""

# (id, text, key named in the error (or None when there is none), words in the message)
BAD: list[tuple[str, str, str | None, str]] = [
    ("not-yaml", "world: [1, 2\n", None, "not valid YAML"),
    ("empty", "", None, "empty"),
    ("only-comment", "# nothing here\n", None, "empty"),
    ("not-a-mapping", "- 1\n- 2\n", None, "mapping"),
    ("unknown-top-key", GOOD + "colour: red\n", "colour", "unknown key"),
    (
        "unknown-nested-key",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 0.1\n  gravity: 9.8"),
        "world.gravity",
        "unknown key",
    ),
    (
        "misspelt-box",
        GOOD.replace("- box:", "- bx:"),
        "world.obstacles.0.bx",
        "unknown key",
    ),
    ("duplicate-key", GOOD + "goal: [3.0, 1.0, 0.0]\n", "goal", "twice"),
    ("missing-world", "start: [0, 0, 0]\ngoal: [1, 1, 0]\n", "world", "missing"),
    (
        "wrong-type",
        GOOD.replace("resolution_m: 0.1", "resolution_m: fine"),
        "world.resolution_m",
        "number",
    ),
    (
        "string-number",
        GOOD.replace("resolution_m: 0.1", "resolution_m: '0.1'"),
        "world.resolution_m",
        "number",
    ),
    ("bool-number", GOOD.replace("start: [0.5,", "start: [true,"), "start.0", "number"),
    (
        "too-short",
        GOOD.replace("size_m: [4.0, 2.0, 2.0]", "size_m: [4.0, 2.0]"),
        "world.size_m",
        "too few",
    ),
    (
        "too-long",
        GOOD.replace("goal: [3.5, 1.0, 0.0]", "goal: [3.5, 1.0, 0.0, 1.0]"),
        "goal",
        "at most 3",
    ),
    ("not-a-list", GOOD.replace("start: [0.5, 1.0, 0.0]", "start: 0.5"), "start", "list"),
    (
        "nan",
        GOOD.replace("resolution_m: 0.1", "resolution_m: .nan"),
        "world.resolution_m",
        "finite",
    ),
    (
        "inf",
        GOOD.replace("size_m: [4.0, 2.0, 2.0]", "size_m: [.inf, 2.0, 2.0]"),
        "world.size_m.0",
        "finite",
    ),
    ("neg-inf-start", GOOD.replace("start: [0.5,", "start: [-.inf,"), "start.0", "finite"),
    ("huge-is-inf", GOOD.replace("goal: [3.5,", "goal: [1e999,"), "goal.0", "finite"),
    (
        "zero-resolution",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 0"),
        "world.resolution_m",
        "greater than 0",
    ),
    (
        "neg-resolution",
        GOOD.replace("resolution_m: 0.1", "resolution_m: -0.1"),
        "world.resolution_m",
        "greater than 0",
    ),
    (
        "zero-size",
        GOOD.replace("size_m: [4.0, 2.0, 2.0]", "size_m: [4.0, 0.0, 2.0]"),
        "world.size_m.1",
        "greater than 0",
    ),
    (
        "neg-inflation",
        GOOD.replace("inflation_m: 0.0", "inflation_m: -0.1"),
        "planner.inflation_m",
        "greater than or equal",
    ),
    (
        "box-min-above-max",
        GOOD.replace("min: [1.5, 0.0, 0.0], max: [1.8,", "min: [1.9, 0.0, 0.0], max: [1.8,"),
        "world.obstacles.0.box",
        "min x = 1.9 is greater than max x = 1.8",
    ),
    (
        "box-missing-corner",
        GOOD.replace(", max: [1.8, 2.0, 1.0]", ""),
        "world.obstacles.0.box.max",
        "missing",
    ),
    ("start-outside", GOOD.replace("start: [0.5,", "start: [-0.5,"), "start", "outside the world"),
    (
        "goal-outside-z",
        GOOD.replace("goal: [3.5, 1.0, 0.0]", "goal: [3.5, 1.0, 2.5]"),
        "goal",
        "outside the world",
    ),
    (
        "goal-in-obstacle",
        GOOD.replace("goal: [3.5, 1.0, 0.0]", "goal: [1.6, 1.0, 0.5]"),
        "goal",
        "inside obstacle",
    ),
    (
        "start-in-inflated-obstacle",
        GOOD.replace("start: [0.5,", "start: [1.45,").replace(
            "inflation_m: 0.0", "inflation_m: 0.1"
        ),
        "start",
        "inflated by 0.1 m",
    ),
    (
        "grid-cell-limit",
        GOOD.replace("resolution_m: 0.1", "resolution_m: 0.1\n  max_cells: 1000"),
        "world.resolution_m",
        "limit of 1,000",
    ),
    # an unknown planner name is refused when the planner is looked up (planning.base), the
    # schema only wants a name (tests/planning/test_base.py)
    (
        "bad-objective",
        GOOD.replace("inflation_m: 0.0", "objective: 3"),
        "planner.objective",
        "valid string",
    ),
    ("bad-robot-key", GOOD + "robot: {wings: 2}\n", "robot.wings", "unknown robot parameter"),
    # controller values checked against the robot (a_max = 0.1830 m) at load, not mid-mission
    (
        "bound-above-a-max",
        GOOD + "controller: {bound_m: 1.0, step_length_m: 0.5}\n",
        "controller.bound_m",
        "a_max = 0.1830 m",
    ),
    (
        "step-above-a-max",
        GOOD + "controller: {step_length_m: 0.19}\n",
        "controller.step_length_m",
        "a_max (paper eq. amax) = 0.1830 m",
    ),
    (
        "step-above-bound",
        GOOD + "controller: {bound_m: 0.1, step_length_m: 0.12}\n",
        "controller.step_length_m",
        "controller.bound_m = 0.1000 m",
    ),
    (
        "step-above-a-max-of-a-shorter-robot",
        GOOD
        + "robot: {tibia_m: 0.2, walk_step_length_m: 0.05}\ncontroller: {step_length_m: 0.175}\n",
        "controller.step_length_m",
        "a_max (paper eq. amax) = 0.1709 m",
    ),
    (
        "goal-in-hidden-obstacle",
        GOOD.replace(
            "start: [0.5,",
            "  hidden_obstacles:\n    - box: {min: [3.3, 0.8, 0.0], max: [3.7, 1.2, 0.5]}\n"
            "start: [0.5,",
        ),
        "world.hidden_obstacles.0",
        "goal (3.5, 1, 0) lies inside hidden obstacle",
    ),
    (
        "start-cell-in-inflated-hidden-obstacle",  # the point is outside, its cell centre not
        GOOD.replace(
            "start: [0.5,",
            "  hidden_obstacles:\n    - box: {min: [3.0, 0.0, 0.0], max: [3.1, 0.1, 0.1]}\n"
            "    - box: {min: [0.6, 0.9, 0.0], max: [0.8, 1.1, 1.0]}\n"
            "start: [0.5,",
        ).replace("inflation_m: 0.0", "inflation_m: 0.05"),
        "world.hidden_obstacles.1",
        "start (0.5, 1, 0) lies inside hidden obstacle (inflated by 0.05 m) (or its cell",
    ),
    (
        "robot-step-above-bound",  # controller.step_length_m unset: the robot's 0.12 m counts
        GOOD + "controller: {bound_m: 0.1}\n",
        "controller.bound_m",
        "robot.walk_step_length_m = 0.12 m",
    ),
    (
        "step-disagrees-with-robot",  # one number, two sources: refused, not silently chosen
        GOOD + "robot: {walk_step_length_m: 0.1}\ncontroller: {step_length_m: 0.08}\n",
        "controller.step_length_m",
        "disagrees with robot.walk_step_length_m = 0.1 m",
    ),
    ("horizon-one", GOOD + "controller: {horizon: 1}\n", "controller.horizon", "two sub-steps"),
    ("unknown-solver", GOOD + "controller: {solver: nosuch}\n", "controller.solver", "daqp"),
]


def _write(tmp_path, text: str) -> str:
    path = tmp_path / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_good_scenario_loads(tmp_path):
    sc = load_scenario(_write(tmp_path, GOOD))
    assert sc.name == "tiny"
    assert sc.grid.shape == (40, 20, 20)
    assert sc.start == (0.5, 1.0, 0.0)
    assert sc.spec.planner.objective == "paper"


@pytest.mark.parametrize(("text", "key", "words"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_scenario_is_a_scenario_error_naming_the_key(tmp_path, text, key, words):
    with pytest.raises(ScenarioError) as info:
        load_scenario(_write(tmp_path, text))
    err = info.value
    assert err.exit_code == 2
    assert err.key == key
    if key is not None:
        assert str(err).startswith(f"{key}: ")
    assert words in str(err)


def test_nominal_step_length_has_one_source(tmp_path):
    # unset: the robot's walk_step_length_m, which the energy model and the follower read
    sc = load_scenario(_write(tmp_path, GOOD))
    assert sc.spec.controller.step_length_m is None
    assert sc.params.walk_step_length_m == 0.12
    sc = load_scenario(_write(tmp_path, GOOD + "robot: {walk_step_length_m: 0.1}\n"))
    assert sc.params.walk_step_length_m == 0.1
    # set: folded into the scenario's params (alone, or agreeing with the robot's value)
    for extra in (
        "controller: {step_length_m: 0.08}\n",
        "robot: {walk_step_length_m: 0.08}\ncontroller: {step_length_m: 0.08}\n",
    ):
        sc = load_scenario(_write(tmp_path, GOOD + extra))
        assert sc.params.walk_step_length_m == 0.08
        assert sc.spec.controller.step_length_m == 0.08


def test_cell_limit_is_checked_before_allocating(tmp_path, monkeypatch):
    import numpy as np

    calls = []
    real_zeros = np.zeros
    monkeypatch.setattr(np, "zeros", lambda *a, **k: calls.append(a) or real_zeros(*a, **k))
    text = GOOD.replace("resolution_m: 0.1", "resolution_m: 0.001")  # 8e9 cells
    with pytest.raises(GridTooLargeError, match="50,000,000"):
        load_scenario(_write(tmp_path, text))
    assert calls == []


def test_unreadable_file(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(str(path))
    if os.geteuid() != 0:  # root reads anything
        locked = tmp_path / "locked.yaml"
        locked.write_text(GOOD)
        locked.chmod(0)
        with pytest.raises(ScenarioError, match="cannot read"):
            load_scenario(str(locked))


def test_directory_and_unknown_name(tmp_path):
    with pytest.raises(ScenarioError, match="not a file"):
        load_scenario(str(tmp_path))
    with pytest.raises(ScenarioError, match=r"unknown built-in scenario .*: known are .*barrier"):
        load_scenario("no-such-scenario")


def test_builtins_load_and_describe_themselves():
    names = builtin_names()
    assert {"paper-barrier", "open-field", "detour", "pen", "two-walls"} <= set(names)
    desc = builtin_descriptions()
    for name in names:
        sc = load_scenario(name)
        assert sc.name == name
        assert desc[name] and "\n" not in desc[name]
        res = sc.spec.world.resolution_m
        assert 0.05 <= res <= 0.1
        # walls lower than the ceiling, so that flying over them is possible
        for _, hi in sc.boxes:
            assert hi[2] < sc.spec.world.size_m[2] - 2 * res


def test_builtin_yaml_matches_the_schema_keys():
    for name in builtin_names():
        sc = load_scenario(name)
        raw = yaml.safe_load(sc.spec.model_dump_json())
        assert set(raw) >= {"world", "start", "goal"}


def test_yaml_12_floats_without_a_dot_are_numbers(tmp_path):
    # PyYAML alone reads 1e-1 as the string "1e-1"; the loader follows YAML 1.2
    sc = load_scenario(_write(tmp_path, GOOD.replace("resolution_m: 0.1", "resolution_m: 1e-1")))
    assert sc.spec.world.resolution_m == pytest.approx(0.1)


def test_schema_solvers_are_the_mpc_solvers():
    from morphomove import roles
    from morphomove.control.mpc import SUPPORTED_SOLVERS

    assert tuple(roles.QP_SOLVERS.names()) == SUPPORTED_SOLVERS
    assert SUPPORTED_SOLVERS[0] == "daqp"  # the default comes first


def test_replace_changes_one_key_and_validates_again(tmp_path):
    from morphomove.world.scenario import SECTION_KEYS
    from morphomove.world.schema import ControllerSpec, PlannerSpec, ScenarioSpec, WorldSpec

    # every section key has one section, and none shadows a top-level key
    sizes = [len(m.model_fields) for m in (WorldSpec, PlannerSpec, ControllerSpec)]
    assert len(SECTION_KEYS) == sum(sizes)
    assert not set(SECTION_KEYS) & set(ScenarioSpec.model_fields)

    path = tmp_path / "tiny.yaml"
    path.write_text(GOOD)
    sc = load_scenario(path)
    inflated = sc.replace(inflation_m=0.2)
    assert inflated.spec.planner.inflation_m == 0.2 and sc.spec.planner.inflation_m == 0.0
    assert inflated.source == sc.source and inflated.spec.world == sc.spec.world
    assert inflated.grid.occupied.sum() > sc.grid.occupied.sum()
    assert sc.replace(shortcut=False).spec.planner.shortcut is False
    assert sc.replace(goal=(3.0, 1.0, 0.0)).goal == (3.0, 1.0, 0.0)
    assert sc.replace(horizon=5).spec.controller.horizon == 5
    with pytest.raises(ScenarioError) as info:  # the inflated wall covers the start
        sc.replace(inflation_m=1.05)
    assert info.value.key == "start"
    with pytest.raises(ScenarioError) as info:
        sc.replace(inflation_m=-1.0)
    assert info.value.key == "planner.inflation_m"
    with pytest.raises(TypeError, match="no scenario key"):
        sc.replace(colour="red")


def test_true_world_makes_the_hidden_obstacles_ordinary(tmp_path):
    path = tmp_path / "hidden.yaml"
    path.write_text(
        GOOD.replace(
            "  obstacles:\n",
            "  hidden_obstacles:\n    - box: {min: [2.5, 0.0, 0.0], max: [2.6, 2.0, 1.0]}\n"
            "  obstacles:\n",
        )
    )
    sc = load_scenario(path)
    assert len(sc.boxes) == 1 and len(sc.hidden_boxes) == 1
    truth = sc.true_world()
    assert truth.boxes == sc.boxes + sc.hidden_boxes and truth.hidden_boxes == ()
    assert truth.spec.planner == sc.spec.planner and truth.source == sc.source
    assert sc.true_world().true_world().boxes == truth.boxes


SAMPLED_BIG = GOOD.replace("resolution_m: 0.1", "resolution_m: 0.1\n  max_cells: 1000").replace(
    "planner:", "planner:\n  flight: rrt-connect"
)
"""The tiny world with a cell limit below its 3D grid's 16,000 cells and above its ground
layer's 800, planned by Algorithm 1 with sampled flights."""


def test_a_sampled_flight_scenario_loads_without_its_3d_grid(tmp_path, monkeypatch):
    import morphomove.world.scenario as scenario_module

    built = []
    monkeypatch.setattr(
        scenario_module, "build_grid", lambda *a, **k: built.append(a) or build_grid(*a, **k)
    )
    sc = load_scenario(_write(tmp_path, SAMPLED_BIG))
    assert not sc.needs_voxel_grid
    assert sc.ground.shape == (40, 20, 1)
    assert built == []  # only the ground layer was allocated
    with pytest.raises(GridTooLargeError, match=r"40 x 20 x 20 = 16,000 cells.*world.max_cells"):
        sc.grid  # noqa: B018 - the property raises
    with pytest.raises(GridTooLargeError, match="limit of 1,000"):  # astar needs the 3D grid
        sc.replace(flight="astar")


def test_the_ground_layer_limit_is_checked_for_a_sampled_flight(tmp_path):
    text = SAMPLED_BIG.replace("max_cells: 1000", "max_cells: 500")
    with pytest.raises(GridTooLargeError, match="ground layer would have 40 x 20 = 800"):
        load_scenario(_write(tmp_path, text))


def test_endpoint_checks_hold_without_the_3d_grid(tmp_path):
    # a hovering goal outside the wall whose cell's centre is inside it is refused as it is
    # with the full grid (the occupancy rule, worked out from the boxes above the ground)
    wall = "max: [1.86, 2.0, 1.0]"
    for text in (SAMPLED_BIG, GOOD):
        text = text.replace("max: [1.8, 2.0, 1.0]", wall)
        text = text.replace("goal: [3.5, 1.0, 0.0]", "goal: [1.87, 1.0, 0.55]")
        with pytest.raises(ScenarioError, match=r"falls in occupied cell \(18, 10, 5\)") as info:
            load_scenario(_write(tmp_path, text))
        assert info.value.key == "goal"
