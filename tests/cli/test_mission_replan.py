"""``morphomove mission`` on a scenario with hidden obstacles: the replanning mission."""

import json

import pytest

from morphomove.cli import main
from morphomove.mission.options import MissionOptions

CONTRACT = ("status", "rmse_m", "max_error_m", "final_error_m", "reference", "trajectory", "plan")


def test_hidden_wall_is_a_builtin(capsys):
    assert main(["scenarios"]) == 0
    assert "hidden-wall" in capsys.readouterr().out


def test_hidden_wall_reached_thanks_to_replanning(tmp_path, capsys):
    out, png = tmp_path / "m.json", tmp_path / "m.png"
    code = main(
        ["mission", "hidden-wall", "--sim", "kinematic", "--json", str(out), "--plot", str(png)]
    )
    assert code == 0
    doc = json.loads(out.read_text())
    for key in (*CONTRACT, "modes_executed", "replans", "executed_plan", "plans"):
        assert key in doc
    assert doc["status"] == "reached" and doc["objective"] == "energy"
    assert doc["replans"] and doc["replans"][0]["method"] == "repair"
    assert doc["replans"][0]["revealed"] == [0]
    assert len(doc["plans"]) == len(doc["replans"]) + 1
    assert doc["plan"]["modes"] == ["walk"] and doc["plan"]["length_m"] == pytest.approx(8.0)
    assert doc["executed_plan"]["length_m"] > 8.5  # the detour through the gap
    assert len(doc["hidden_obstacles"]) == 2
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    err = capsys.readouterr().err
    assert "revealed" in err and "local repair" in err and "states expanded" in err


def test_no_replan_meets_the_hidden_wall(tmp_path, capsys):
    out = tmp_path / "m.json"
    code = main(["mission", "hidden-wall", "--sim", "kinematic", "--no-replan", "--json", str(out)])
    assert code == 4
    doc = json.loads(out.read_text())
    assert doc["status"] == "collided" and doc["replans"] == [] and doc["replan"] is False
    x_last = doc["trajectory"][-1][1]
    assert 4.5 <= x_last <= 5.2  # the log ends at the hidden wall
    assert "hidden obstacle 0" in capsys.readouterr().err


HIDDEN_PAPER = """
world:
  size_m: [10.0, 8.0, 3.0]
  resolution_m: 0.05
  hidden_obstacles:
    - box: {min: [5.0, 0.0, 0.0], max: [5.2, 4.6, 1.0]}
    - box: {min: [5.0, 6.4, 0.0], max: [5.2, 8.0, 1.0]}
start: [1.0, 3.0, 0.0]
goal: [9.0, 3.0, 0.0]
planner: {inflation_m: 0.15, objective: paper, sensor_range_m: 2.0}
"""


def test_paper_objective_replans_with_algorithm1(tmp_path, capsys):
    sc, out = tmp_path / "p.yaml", tmp_path / "p.json"
    sc.write_text(HIDDEN_PAPER)
    assert main(["mission", str(sc), "--sim", "kinematic", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["objective"] == "paper" and doc["plan"]["objective"] == "paper"
    assert "scratch" in [e["method"] for e in doc["replans"]]
    assert set(doc["modes_executed"]) == {"walk"}
    assert "planning again from here" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("planner", "hidden", "key"),
    [
        ("{sensor_range_m: 0.1, inflation_m: 0.2}", "[5.0, 0.0, 0.0]", "planner.sensor_range_m"),
        ("{sensor_range_m: -1.0}", "[5.0, 0.0, 0.0]", "planner.sensor_range_m"),
        ("{}", "[0.5, 2.5, 0.0]", "world.hidden_obstacles.0"),
    ],
)
def test_bad_replanning_input_exits_2(tmp_path, capsys, planner, hidden, key):
    sc = tmp_path / "bad.yaml"
    sc.write_text(
        "world:\n  size_m: [10.0, 8.0, 3.0]\n  resolution_m: 0.1\n  hidden_obstacles:\n"
        f"    - box: {{min: {hidden}, max: [5.2, 4.6, 1.0]}}\n"
        f"start: [1.0, 3.0, 0.0]\ngoal: [9.0, 3.0, 0.0]\nplanner: {planner}\n"
    )
    assert main(["mission", str(sc), "--sim", "kinematic"]) == 2
    assert key in capsys.readouterr().err


@pytest.mark.slow
def test_twin_reaches_the_goal_with_replanning(tmp_path, capsys):
    out = tmp_path / "t.json"
    assert main(["mission", "hidden-wall", "--sim", "twin", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached" and doc["sim"] == "twin"
    assert doc["inflation_m"] > 0.5 and doc["replans"]
    assert "plant's clearance" in capsys.readouterr().err


def test_figure_marks_hidden_obstacles_first_plan_and_sightings():
    import matplotlib.pyplot as plt

    from morphomove.mission.runner import run_mission
    from morphomove.viz.mission_plot import mission_figure
    from morphomove.world.scenario import load_scenario

    sc = load_scenario("hidden-wall")
    r = run_mission(sc, MissionOptions(plant="kinematic"))
    fig = mission_figure(r, sc)
    try:
        top = fig.axes[0]
        hidden = [p for p in top.patches if p.get_linestyle() == "--"]
        assert len(hidden) == 2 and not any(p.get_fill() for p in hidden)
        labels = [line.get_label() for line in top.get_lines()]
        assert "first plan" in labels and "sighting" in labels
        (mark,) = [line for line in top.get_lines() if line.get_label() == "sighting"]
        assert mark.get_xdata()[0] == pytest.approx(r.replans[0].position_m[0])
    finally:
        plt.close(fig)


def test_no_route_on_the_known_map_exits_3_and_writes_nothing(tmp_path, capsys):
    sc, out = tmp_path / "closed.yaml", tmp_path / "c.json"
    sc.write_text(
        "world:\n  size_m: [4.0, 2.0, 2.0]\n  resolution_m: 0.1\n  obstacles:\n"
        "    - box: {min: [2.0, 0.0, 0.0], max: [2.2, 2.0, 2.0]}\n  hidden_obstacles:\n"
        "    - box: {min: [3.0, 0.0, 0.0], max: [3.2, 0.5, 1.0]}\n"
        "start: [0.5, 1.0, 0.0]\ngoal: [3.5, 1.0, 0.0]\n"
    )
    assert main(["mission", str(sc), "--sim", "kinematic", "--json", str(out)]) == 3
    assert not out.exists()  # as `plan`: no route, no output (a JSON needs a plan)
    assert "no path" in capsys.readouterr().err
