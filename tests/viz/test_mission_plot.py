import numpy as np

from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.planning.base import Planner, PlanningProblem
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.sim.registry import make_plant
from morphomove.viz.mission_plot import mission_figure, save_mission_plot
from morphomove.world.scenario import parse_scenario

SC = {
    "world": {
        "size_m": [4.0, 2.0, 2.0],
        "resolution_m": 0.1,
        "obstacles": [{"box": {"min": [1.9, 0.0, 0.0], "max": [2.1, 2.0, 0.6]}}],
    },
    "start": [0.5, 1.0, 0.0],
    "goal": [3.5, 1.0, 0.0],
}


def test_mission_figure(tmp_path):
    sc = parse_scenario(SC)
    plan = Plan(
        (
            Segment(Mode.WALK, np.array([[0.5, 1.0, 0.0], [1.5, 1.0, 0.0]])),
            Segment(
                Mode.FLY,
                np.array([[1.5, 1.0, 0.0], [1.5, 1.0, 1.0], [2.5, 1.0, 1.0], [2.5, 1.0, 0.0]]),
            ),
            Segment(Mode.WALK, np.array([[2.5, 1.0, 0.0], [3.5, 1.0, 0.0]])),
        ),
        0,
        0.0,
    )

    class Fixed(Planner):
        name = "fixed"

        def plan(self, problem: PlanningProblem) -> Plan:
            return plan

    res = run_mission(
        sc, MissionOptions(plant=make_plant("kinematic", sc.params, seed=0), planner=Fixed())
    )
    fig = mission_figure(res, sc)
    assert len(fig.axes) == 3
    assert len(res.plot().axes) == 3  # the result plots itself with the scenario it ran
    out = save_mission_plot(res, sc, tmp_path / "m.png")
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_a_failed_mission_marks_where_it_ended():
    from morphomove.mission.sensing import NullObstacleSensor

    sc = parse_scenario(
        {
            "world": {
                "size_m": [8.0, 6.0, 2.0],
                "resolution_m": 0.1,
                "hidden_obstacles": [{"box": {"min": [4.0, 1.0, 0.0], "max": [4.2, 5.0, 1.0]}}],
            },
            "start": [1.0, 3.0, 0.0],
            "goal": [7.0, 3.0, 0.0],
        }
    )
    res = run_mission(
        sc, MissionOptions(plant="kinematic", obstacle_sensor=NullObstacleSensor())
    )  # blind: collides
    assert res.status.value == "collided"
    labels = [ln.get_label() for ln in mission_figure(res, sc).axes[0].get_lines()]
    assert "collided" in labels
    ok_sc = parse_scenario(SC)
    ok = run_mission(ok_sc, MissionOptions(plant="kinematic"))
    assert ok.status.value == "reached"
    assert "collided" not in [
        ln.get_label() for ln in mission_figure(ok, ok_sc).axes[0].get_lines()
    ]
