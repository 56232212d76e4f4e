"""``morphomove plan``: exit codes 0, 2 and 3, the JSON contract, all-or-nothing output files."""

from __future__ import annotations

import json

import pytest

from morphomove.cli import main
from morphomove.planning.plan import Plan
from morphomove.planning.validate import validate_plan
from morphomove.world.scenario import load_scenario

SEALED = """\
world:
  size_m: [4.0, 4.0, 2.0]
  resolution_m: 0.1
  obstacles:   # four walls up to the ceiling around the goal
    - box: {min: [2.5, 2.5, 0.0], max: [3.5, 2.6, 2.0]}
    - box: {min: [2.5, 3.4, 0.0], max: [3.5, 3.5, 2.0]}
    - box: {min: [2.5, 2.5, 0.0], max: [2.6, 3.5, 2.0]}
    - box: {min: [3.4, 2.5, 0.0], max: [3.5, 3.5, 2.0]}
start: [0.5, 0.5, 0.0]
goal: [3.0, 3.0, 0.0]
"""


def test_plan_builtin_writes_the_json_contract(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["plan", "paper-barrier", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "walk" in text and "fly" in text and "planning time" in text and "expanded" in text
    data = json.loads(out.read_text())
    assert data["status"] == "ok"
    assert isinstance(data["length_m"], float) and data["length_m"] > 6.0
    assert isinstance(data["expanded_nodes"], int) and data["expanded_nodes"] > 0
    assert isinstance(data["planning_time_s"], float)
    assert [s["mode"] for s in data["segments"]] == ["walk", "fly", "walk"]
    for a, b in zip(data["segments"], data["segments"][1:], strict=False):
        assert a["points"][-1] == b["points"][0]  # shared junctions
    for s in data["segments"]:
        if s["mode"] == "walk":
            assert all(p[2] == 0.0 for p in s["points"])
    sc = load_scenario("paper-barrier")
    validate_plan(Plan.from_json(data), sc.grid, sc.start, sc.goal)


def test_plan_objective_option(tmp_path):
    assert main(["plan", "detour", "--objective", "paper"]) == 0
    with pytest.raises(SystemExit) as info:  # argparse: not a registered objective
        main(["plan", "detour", "--objective", "teleport"])
    assert info.value.code == 2


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (
            "world: {size_m: [1, 1, 1], resolution_m: .nan}\nstart: [0, 0, 0]\ngoal: [1, 1, 0]\n",
            "world.resolution_m",
        ),
        (
            "world: {size_m: [4, 2, 2], resolution_m: 0.1, wind: 3}\nstart: [0, 0, 0]\n"
            "goal: [1, 1, 0]\n",
            "world.wind",
        ),
        (
            "world: {size_m: [4, 2, 2], resolution_m: 0.1}\nstart: [9, 0, 0]\ngoal: [1, 1, 0]\n",
            "start",
        ),
        (
            "world: {size_m: [4, 2, 2], resolution_m: 0.001}\nstart: [0, 0, 0]\ngoal: [1, 1, 0]\n",
            "world.resolution_m",
        ),
        (
            "world: {size_m: [4, 2, 2], resolution_m: 0.1, obstacles: [{box: {min: [1, 0, 0], "
            "max: [0, 1, 1]}}]}\nstart: [0, 0, 0]\ngoal: [1, 1, 0]\n",
            "world.obstacles.0.box",
        ),
        ("", None),
        ("world: [1, 2\n", None),
    ],
    ids=["nan", "unknown-key", "start-outside", "cell-limit", "box-order", "empty", "not-yaml"],
)
def test_bad_scenario_exit_2_names_the_key_and_writes_nothing(tmp_path, capsys, text, key):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out_json, out_png = tmp_path / "p.json", tmp_path / "p.png"
    code = main(["plan", str(path), "--json", str(out_json), "--plot", str(out_png)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("morphomove plan: error: ")
    if key is not None:
        assert f"error: {key}: " in err
    assert "Traceback" not in err
    assert not out_json.exists() and not out_png.exists()
    assert list(tmp_path.iterdir()) == [path]  # no temporary leftovers either


def test_no_path_even_by_flying_is_exit_3(tmp_path, capsys):
    path = tmp_path / "sealed.yaml"
    path.write_text(SEALED)
    out = tmp_path / "p.json"
    assert main(["plan", str(path), "--json", str(out)]) == 3
    err = capsys.readouterr().err
    assert "no path" in err and "not even by flying" in err
    assert not out.exists()


def test_unregistered_objective_in_the_file_is_exit_2(tmp_path, capsys):
    path = tmp_path / "teleport.yaml"
    path.write_text(
        SEALED.replace("goal: [3.0, 3.0, 0.0]", "goal: [1.0, 1.0, 0.0]")
        + "planner: {objective: teleport}\n"
    )
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert "planner.objective: unknown planner 'teleport'" in err
    assert "known are distance, energy, paper, time" in err


def test_plot_option_writes_a_png(tmp_path, capsys):
    out = tmp_path / "plan.png"
    assert main(["plan", "pen", "--plot", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert f"wrote {out}" in capsys.readouterr().out


def test_plan_path_keeps_heavy_modules_out():
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from morphomove.cli import main\n"
        "assert main(['plan', 'detour']) == 0\n"
        "heavy = [m for m in ('matplotlib', 'casadi', 'mujoco') if m in sys.modules]\n"
        "print('HEAVY', heavy)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "HEAVY []" in res.stdout


def _bad_inputs():
    """The loader's table of bad scenarios (tests/world/test_scenario.py), reused for the CLI."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[1] / "world" / "test_scenario.py"
    spec = importlib.util.spec_from_file_location("_scenario_cases", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.BAD


BAD_INPUTS = _bad_inputs()


@pytest.mark.parametrize(
    ("text", "key", "words"), [b[1:] for b in BAD_INPUTS], ids=[b[0] for b in BAD_INPUTS]
)
def test_every_bad_input_through_the_cli(tmp_path, capsys, text, key, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = tmp_path / "p.json"
    assert main(["plan", str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    prefix = "morphomove plan: error: " + (f"{key}: " if key else "")
    assert err.startswith(prefix) and words in err and "Traceback" not in err
    assert not out.exists()


def _plan_json(tmp_path, *options: str) -> dict:
    out = tmp_path / "p.json"
    assert main(["plan", "paper-barrier", *options, "--json", str(out)]) == 0
    return json.loads(out.read_text())


def test_plan_json_records_the_inflation(tmp_path):
    assert _plan_json(tmp_path)["inflation_m"] == 0.0  # paper-barrier's planner.inflation_m


def test_plan_sim_plans_the_route_the_mission_takes(tmp_path, capsys):
    plain = _plan_json(tmp_path)
    kinematic = _plan_json(tmp_path, "--sim", "kinematic")
    assert kinematic["inflation_m"] == 0.11 != plain["inflation_m"]  # the plant's clearance
    assert kinematic["segments"] != plain["segments"]
    assert "inflated by the plant's clearance, 0.11 m" in capsys.readouterr().err
    out = tmp_path / "m.json"
    assert main(["mission", "paper-barrier", "--sim", "kinematic", "--json", str(out)]) == 0
    mission = json.loads(out.read_text())
    assert mission["inflation_m"] == kinematic["inflation_m"]
    assert mission["plan"]["segments"] == kinematic["segments"]


def test_plan_clearance_option(tmp_path, capsys):
    doc = _plan_json(tmp_path, "--clearance-m", "0.3")
    assert doc["inflation_m"] == 0.3
    assert "0.30 m" in capsys.readouterr().err
    # a clearance at or below the scenario's own inflation changes nothing
    assert (
        _plan_json(tmp_path, "--clearance-m", "0")["segments"] == _plan_json(tmp_path)["segments"]
    )


@pytest.mark.slow
def test_plan_sim_twin_uses_the_twins_clearance(tmp_path):
    pytest.importorskip("mujoco")
    assert _plan_json(tmp_path, "--sim", "twin")["inflation_m"] == 0.665


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--clearance-m", "-0.1"], "--clearance-m"),
        (["--clearance-m", "nan"], "--clearance-m"),
        (["--clearance-m", "wide"], "--clearance-m"),
        (["--sim", "unity"], "--sim"),
        (["--sim", "kinematic", "--clearance-m", "0.2"], "not allowed with"),
    ],
)
def test_bad_clearance_options_exit_2(argv, named, tmp_path, capsys):
    out = tmp_path / "p.json"
    with pytest.raises(SystemExit) as info:
        main(["plan", "paper-barrier", *argv, "--json", str(out)])
    assert info.value.code == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_several_problems_through_the_cli(tmp_path, capsys):
    path = tmp_path / "two.yaml"
    path.write_text(
        "world:\n  size_m: [4, 2, 2]\n  resolution_m: -0.1\n"
        "start: [0, 0, 0]\ngoal: [1, 1, 0]\nplanner: {objectve: energy}\n"
    )
    assert main(["plan", str(path)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "morphomove plan: error: planner.objectve: unknown key; did you mean 'objective'? (line 6)",
        "  world.resolution_m: Input should be greater than 0 (got -0.1) (line 3)",
    ]


def test_a_failing_json_replaces_no_earlier_output(tmp_path, capsys, monkeypatch):
    png, out = tmp_path / "p.png", tmp_path / "p.json"
    png.write_bytes(b"old figure")
    out.write_text("old json")
    monkeypatch.setattr(Plan, "to_json", lambda self: {"bad": float("nan")})  # invalid JSON
    assert main(["plan", "pen", "--plot", str(png), "--json", str(out)]) == 1
    assert png.read_bytes() == b"old figure" and out.read_text() == "old json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json", "p.png"]  # no temp left
    assert "wrote" not in capsys.readouterr().out


def test_plan_says_when_the_planning_kernels_compile(monkeypatch, capsys):
    import morphomove.progress as progress

    monkeypatch.setattr(progress, "planning_kernels_cached", lambda package_dir=None: False)
    assert main(["plan", "detour"]) == 0
    assert "compiling the planning kernels (first run only" in capsys.readouterr().err
