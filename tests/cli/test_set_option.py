"""``--set KEY=VALUE`` of mission, experiment and sweep: any scenario key, YAML values, checked
by the schema (exit 2 naming the key), recorded in every result JSON."""

import json

import pytest

from morphomove.cli import main

SHORT = """
world:
  size_m: [2.0, 1.0, 1.0]
  resolution_m: 0.1
start: [0.3, 0.5, 0.0]
goal: [1.3, 0.5, 0.0]
"""

PLAN_SWEEP = """
kind: plan
scenario: paper-barrier
grid:
  planner.objective: [paper, distance]
"""


@pytest.fixture
def short(tmp_path):
    path = tmp_path / "short.yaml"
    path.write_text(SHORT)
    return str(path)


def _exit_code(args):
    """``main(args)``, or the code of argparse's exit (a bad ``--set`` syntax)."""
    try:
        return main(args)
    except SystemExit as exc:
        return exc.code


def _mission(short, tmp_path, *sets):
    out = tmp_path / "m.json"
    args = ["mission", short, "--sim", "kinematic", "--disturbance", "none", "--json", str(out)]
    assert main([*args, *sets]) == 0
    return json.loads(out.read_text())


def test_mission_set_changes_the_run_and_the_json_records_it(short, tmp_path):
    plain = _mission(short, tmp_path)
    assert plain["overrides"] == {}
    doc = _mission(short, tmp_path, "--set", "controller.horizon=5", "--set", "planner.shortcut=no")
    assert doc["overrides"] == {"controller.horizon": 5, "planner.shortcut": False}
    assert doc["rmse_m"] != plain["rmse_m"]  # another MPC horizon tracks differently
    ideal = _mission(short, tmp_path, "--set", "simulator.sensor=ideal")
    assert ideal["sensor"] == "ideal" and plain["sensor"] == "mocap"


def test_mission_set_takes_yaml_lists_nulls_and_values_holding_equals(short, tmp_path):
    box = "world.obstacles=[{box: {min: [0.8, 0.0, 0.0], max: [0.9, 0.2, 0.2]}}]"
    doc = _mission(
        short,
        tmp_path,
        "--set",
        box,
        "--set",
        "controller.bound_m=null",
        "--set",
        "description=a=b",
    )
    assert doc["overrides"] == {
        "world.obstacles": [{"box": {"min": [0.8, 0.0, 0.0], "max": [0.9, 0.2, 0.2]}}],
        "controller.bound_m": None,
        "description": "a=b",
    }
    assert doc["status"] == "reached"


@pytest.mark.parametrize(
    ("sets", "message"),
    [
        (
            ["controller.horizn=5"],
            "--set controller.horizn=5: unknown key; did you mean 'horizon'?",
        ),
        (
            ["controller.horizon=abc"],
            "--set controller.horizon=abc: Input should be a valid integer",
        ),
        (["controller.horizon=500"], "--set controller.horizon=500: must be between 2 and 50"),
        (["simulator.sensor=sonar"], "--set simulator.sensor=sonar: unknown sensor 'sonar'"),
        (["start.x=1"], "--set start.x=1: 'start' is a value, not a section"),
        (["controller.horizon=4", "controller.horizon=5"], "--set controller.horizon: given twice"),
        (["controller.horizon"], "argument --set: expected KEY=VALUE"),
        (["controller.horizon=[1,"], "argument --set: the value of controller.horizon is not"),
    ],
)
def test_mission_set_refuses_a_bad_key_or_value_with_exit_2_naming_it(short, capsys, sets, message):
    args = ["mission", short, "--sim", "kinematic"]
    for text in sets:
        args += ["--set", text]
    assert _exit_code(args) == 2
    assert message in capsys.readouterr().err


def test_an_option_and_a_set_of_its_key_are_refused(short, capsys):
    args = [
        "mission",
        short,
        "--sim",
        "kinematic",
        "--horizon",
        "4",
        "--set",
        "controller.horizon=5",
    ]
    assert main(args) == 2
    assert "--set controller.horizon: controller.horizon is also set by --horizon" in (
        capsys.readouterr().err
    )


def _experiment(tmp_path, *sets):
    out = tmp_path / "e.json"
    args = ["experiment", "straight-line", "--controller", "mpc", "--jobs", "1"]
    assert main([*args, "--json", str(out), *sets]) == 0
    return json.loads(out.read_text())


def test_experiment_set_reaches_every_trial_and_the_json_records_it(tmp_path, capsys):
    plain = _experiment(tmp_path)
    doc = _experiment(tmp_path, "--set", "controller.horizon=5")
    assert plain["overrides"] == {} and doc["overrides"] == {"controller.horizon": 5}
    assert doc["final_error_m"] != plain["final_error_m"]  # another horizon, another walk


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["straight-line", "--set", "world.obstacles=[]"], "a walk trial does not read 'world'"),
        (["straight-line", "--set", "controller.horizn=5"], "--set controller.horizn=5: unknown"),
        (["straight-line", "--set", "simulator.disturbance=rough"], "use it"),
        (["straight-line", "--penalise", "all", "--set", "controller.penalise=all"], "--penalise"),
        (["flight-line", "--set", "controller.horizon=5"], "a flight trial does not read"),
    ],
)
def test_experiment_set_refuses_before_any_work(capsys, args, message):
    assert main(["experiment", *args, "--jobs", "1"]) == 2
    assert message in capsys.readouterr().err


def test_sweep_set_is_fixed_in_every_trial_and_in_the_summary(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(PLAN_SWEEP)
    out = tmp_path / "out"
    args = ["sweep", str(spec), "--out", str(out), "--jobs", "1"]
    assert main(args) == 0
    plain = json.loads((out / "summary.json").read_text())
    assert plain["overrides"] == {}
    assert main([*args, "--set", "planner.inflation_m=0.05"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["overrides"] == {"planner.inflation_m": 0.05}
    assert summary["fixed"] == {"planner.inflation_m": 0.05}
    assert "0 resumed, 2 run" in capsys.readouterr().out  # another --set: other spec hashes
    assert main([*args, "--set", "planner.objective=time"]) == 2
    assert "--set planner.objective=time: the sweep file sweeps planner.objective" in (
        capsys.readouterr().err
    )


def test_every_command_documents_set_in_its_help(capsys):
    for command in ("mission", "experiment", "sweep"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "--set KEY=VALUE" in capsys.readouterr().out
