import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.control.base import make_walk_controller
from morphomove.control.commands import WalkCommand
from morphomove.errors import ScenarioError
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.results import EventKind
from morphomove.mission.runner import run_mission
from morphomove.mission.sensing import NullObstacleSensor
from morphomove.planning.base import Planner, PlanningProblem, planner_names
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.sim.plant import PlantFailure
from morphomove.sim.registry import make_plant
from morphomove.status import ExitStatus
from morphomove.world.scenario import load_scenario, parse_scenario

OPEN = {
    "world": {"size_m": [4.0, 2.0, 2.0], "resolution_m": 0.1},
    "start": [0.5, 1.0, 0.0],
    "goal": [3.5, 1.0, 0.0],
}


def _scenario(hidden: list, **planner: object) -> dict:
    """An 8 x 6 m corridor with ``hidden`` obstacles (the known map is empty)."""
    return {
        "world": {"size_m": [8.0, 6.0, 2.0], "resolution_m": 0.1, "hidden_obstacles": hidden},
        "start": [1.0, 3.0, 0.0],
        "goal": [7.0, 3.0, 0.0],
        "planner": dict(planner),
    }


WALL = {"box": {"min": [4.0, 1.0, 0.0], "max": [4.2, 5.0, 1.0]}}


def _hand_plan():
    return Plan(
        segments=(
            Segment(Mode.WALK, np.array([[0.5, 1.0, 0.0], [1.5, 1.0, 0.0]])),
            Segment(
                Mode.FLY,
                np.array([[1.5, 1.0, 0.0], [1.5, 1.0, 1.0], [2.5, 1.0, 1.0], [2.5, 1.0, 0.0]]),
            ),
            Segment(Mode.WALK, np.array([[2.5, 1.0, 0.0], [3.5, 1.2, 0.0]])),
        ),
        expanded_nodes=0,
        planning_time_s=0.0,
    )


class HandPlanner(Planner):
    """A toy planner: always the hand-made walk / fly / walk plan (its repair is the default)."""

    name = "hand"

    def plan(self, problem: PlanningProblem) -> Plan:
        return _hand_plan()


def test_execute_a_walk_fly_walk_plan():
    sc = parse_scenario(OPEN)
    plant = make_plant("kinematic", sc.params, seed=2)
    res = run_mission(sc, MissionOptions(plant=plant, planner=HandPlanner()))
    assert res.status is ExitStatus.REACHED
    assert res.trace.modes == ["walk", "fly", "walk"]
    kinds = [e.kind for e in res.events]
    assert kinds == [
        EventKind.WALK_START,
        EventKind.WALK_END,
        EventKind.TAKE_OFF,
        EventKind.LANDING,
        EventKind.WALK_START,
        EventKind.WALK_END,
        EventKind.GOAL_REACHED,
    ]
    traj = res.trace.trajectory
    assert np.all(np.diff(traj[:, 0]) >= 0)
    assert traj[:, 3].max() == pytest.approx(1.0)
    assert np.linalg.norm(traj[-1, 1:3] - [3.5, 1.0]) <= 0.05
    assert res.metrics.walk is not None and res.metrics.walk.max_error_m < 0.0185
    doc = res.to_json()
    assert doc["schema_version"] == 2 and doc["metrics_reason"] is None
    for key in (
        "status",
        "rmse_m",
        "max_error_m",
        "final_error_m",
        "reference",
        "trajectory",
        "plan",
        "modes_executed",
        "events",
    ):
        assert key in doc
    # the reference runs from the start through every segment to the goal
    assert doc["reference"][0] == [0.5, 1.0, 0.0] and doc["reference"][-1] == [3.5, 1.0, 0.0]


def test_plant_failure_ends_the_mission():
    sc = parse_scenario(OPEN)
    plant = make_plant("kinematic", sc.params, seed=0)

    def crash(command, controller=None):
        raise PlantFailure(ExitStatus.COLLIDED, "hit the wall")

    plant.fly = crash  # type: ignore[method-assign]
    res = run_mission(sc, MissionOptions(plant=plant, planner=HandPlanner()))
    assert res.status is ExitStatus.COLLIDED
    assert res.trace.modes == ["walk", "fly"]
    assert res.events[-1].kind is EventKind.FAILURE


def test_no_path_gives_no_path_status():
    walls = [
        {"box": {"min": [2.0, 0.0, 0.0], "max": [2.2, 2.0, 2.0]}},
    ]
    sc = parse_scenario({**OPEN, "world": {**OPEN["world"], "obstacles": walls}})
    res = run_mission(sc, MissionOptions(plant="kinematic"))
    assert res.status is ExitStatus.NO_PATH and res.plan.first is None


@pytest.mark.slow
def test_paper_mission_walks_flies_over_the_wall_and_walks_on():
    sc = load_scenario("paper-barrier")
    res = run_mission(sc, MissionOptions(plant="kinematic", seed=1))
    assert res.status is ExitStatus.REACHED
    assert res.trace.modes == ["walk", "fly", "walk"]
    traj = res.trace.trajectory
    inside = (traj[:, 1] >= 3.5) & (traj[:, 1] <= 3.8) & (traj[:, 3] <= 1.2)
    assert not inside.any()
    a = res.to_json()
    b = run_mission(sc, MissionOptions(plant="kinematic", seed=1)).to_json()
    for d in (a, b):  # wall times are the only thing allowed to differ
        d.pop("wall_time_s", None)
        for p in (d["plan"], d["executed_plan"], *d["plans"]):
            p.pop("planning_time_s")
    assert json.dumps(a) == json.dumps(b)


def test_mpc_mission_walks_around_the_hidden_wall_only_with_replanning() -> None:
    sc = parse_scenario(_scenario([WALL]))
    blind = run_mission(
        sc,
        MissionOptions(plant="kinematic", planner="energy", obstacle_sensor=NullObstacleSensor()),
    )
    assert blind.status is ExitStatus.COLLIDED
    ok = run_mission(sc, MissionOptions(plant="kinematic", planner="energy"))
    assert ok.status is ExitStatus.REACHED, ok.message
    assert [e.method for e in ok.plan.replans] == ["repair"]
    assert set(ok.trace.modes) == {"walk"}
    final = ok.trace.poses[-1]
    assert np.hypot(final.x_m - 7.0, final.y_m - 3.0) <= 0.05
    # never inside the wall (the follower's own drift included)
    xy = np.array([[p.x_m, p.y_m] for p in ok.trace.poses])
    inside = (xy[:, 0] >= 4.0) & (xy[:, 0] <= 4.2) & (xy[:, 1] >= 1.0) & (xy[:, 1] <= 5.0)
    assert not inside.any()
    doc = ok.to_json()
    assert len(doc["replans"]) == 1 and doc["replans"][0]["method"] == "repair"
    for key in ("rmse_m", "max_error_m", "final_error_m", "reference", "trajectory", "plan"):
        assert key in doc
    assert doc["executed_plan"]["modes"] == ok.trace.modes
    # the blind run's log ends where the body met the wall (the plant may stop it first)
    last = blind.trace.poses[-1]
    assert 3.5 <= last.x_m <= 4.2 and blind.metrics.walk is not None
    assert "hidden obstacle 0" in blind.message


def test_mpc_mission_takes_off_over_a_hidden_barrier_and_repairs_in_the_air() -> None:
    hidden = [
        {"box": {"min": [4.0, 0.0, 0.0], "max": [4.2, 6.0, 1.0]}},  # across the world
        {"box": {"min": [5.5, 2.5, 0.0], "max": [6.0, 3.5, 1.9]}},  # seen in flight
    ]
    r = run_mission(
        parse_scenario(_scenario(hidden)), MissionOptions(plant="kinematic", planner="energy")
    )
    assert r.status is ExitStatus.REACHED, r.message
    assert "fly" in r.trace.modes
    assert [e.revealed for e in r.plan.replans] == [(0,), (1,)]
    assert r.plan.replans[1].position_m[2] > 0.0  # the second repair happened in the air


def test_paper_objective_replans_with_algorithm1_and_keeps_walking() -> None:
    """``paper``: Algorithm 1 for the first plan and again from the robot after the sighting,
    so the robot walks around the wall's end (Algorithm 1 prefers walking). Its grid path is
    not shortcut and hugs the wall's corner, hence an inflation larger than the gait's zig-zag."""
    sc = parse_scenario(_scenario([WALL], inflation_m=0.15))
    blind = run_mission(
        sc, MissionOptions(plant="kinematic", planner="paper", obstacle_sensor=NullObstacleSensor())
    )
    assert blind.status is ExitStatus.COLLIDED
    ok = run_mission(sc, MissionOptions(plant="kinematic", planner="paper"))
    assert ok.status is ExitStatus.REACHED, ok.message
    assert ok.plan.objective == "paper" and ok.plan.rounds[0].objective == "paper"
    assert [e.method for e in ok.plan.replans] == ["scratch"]
    assert ok.plan.replans[0].expanded > 0
    assert set(ok.trace.modes) == {"walk"}
    # the scenario's objective is the default
    sc_paper = parse_scenario(_scenario([WALL], objective="paper"))
    assert run_mission(sc_paper, MissionOptions(plant="kinematic")).objective == "paper"


def test_sensor_range_must_exceed_the_inflation() -> None:
    sc = parse_scenario(_scenario([WALL], inflation_m=0.3, sensor_range_m=0.25))
    with pytest.raises(ScenarioError) as info:
        run_mission(sc, MissionOptions(plant="kinematic"))
    assert info.value.key == "planner.sensor_range_m"


@pytest.mark.slow
def test_twin_plans_hidden_obstacles_with_its_clearance() -> None:
    """On the twin the revealed wall is inflated by the plant's clearance like the known
    obstacles, and the wall is a physical geom: blind, the twin hits it."""
    from morphomove.world.scenario import load_scenario

    sc = load_scenario("hidden-wall")
    ok = run_mission(sc, MissionOptions(plant="twin"))
    assert ok.status is ExitStatus.REACHED, ok.message
    assert ok.plan.inflation_m > 0.5  # the twin's clearance, not the scenario's 0.1 m
    xy = np.array([[p.x_m, p.y_m] for p in ok.trace.poses])
    for lo, hi in ok.hidden_boxes:  # the body centre kept the clearance (less the zig-zag)
        d = np.hypot(
            np.maximum(0.0, np.maximum(lo[0] - xy[:, 0], xy[:, 0] - hi[0])),
            np.maximum(0.0, np.maximum(lo[1] - xy[:, 1], xy[:, 1] - hi[1])),
        )
        assert d.min() > ok.plan.inflation_m - 0.1


def test_plant_clearance_inflates_hidden_obstacles_and_falls_back_when_blocked(monkeypatch):
    """A plant's declared clearance inflates the revealed obstacles like the known ones; when no
    route exists with it, the scenario's own inflation is used (as the mission runner does)."""
    from morphomove.sim.kinematic import KinematicPlant
    from morphomove.sim.plant import PlantCapabilities

    monkeypatch.setattr(KinematicPlant, "capabilities", PlantCapabilities("kinematic", 0.3))
    r = run_mission(
        parse_scenario(_scenario([WALL])), MissionOptions(plant="kinematic", planner="energy")
    )
    assert r.status is ExitStatus.REACHED and r.plan.inflation_m == pytest.approx(0.3)
    xy = np.array([[p.x_m, p.y_m] for p in r.trace.poses])
    near_end = np.hypot(
        xy[:, 0] - np.clip(xy[:, 0], 4.0, 4.2), xy[:, 1] - np.clip(xy[:, 1], 1.0, 5.0)
    )
    assert near_end.min() > 0.2  # kept the clearance from the revealed wall (less the zig-zag)
    # a 0.5 m door in a full-height wall: closed for a 0.3 m clearance, open without it
    low = _scenario([{"box": {"min": [6.0, 5.2, 0.0], "max": [6.5, 5.8, 1.0]}}])
    low["world"]["obstacles"] = [
        {"box": {"min": [4.0, 0.0, 0.0], "max": [4.2, 2.75, 2.0]}},
        {"box": {"min": [4.0, 3.25, 0.0], "max": [4.2, 6.0, 2.0]}},
    ]
    r = run_mission(parse_scenario(low), MissionOptions(plant="kinematic", planner="energy"))
    assert r.plan.inflation_m == 0.0 and r.status is ExitStatus.REACHED, r.message


def test_run_mission_runs_the_replanning_mission_for_hidden_obstacles() -> None:
    r = run_mission(
        parse_scenario(_scenario([WALL])), MissionOptions(plant="kinematic", planner="energy")
    )
    assert r.status is ExitStatus.REACHED, r.message
    assert r.plan.first is not None and r.plan.first.modes == ["walk"]
    xy = np.array([[p.x_m, p.y_m] for p in r.trace.poses])
    assert xy[:, 1].max() > 5.0  # walked around the wall's end at y = 5


@pytest.mark.slow
@settings(max_examples=30, deadline=None)
@given(
    x=st.floats(3.0, 5.0),
    gap_lo=st.floats(0.5, 4.5),
    gap=st.floats(0.6, 1.5),
    door=st.booleans(),
    objective=st.sampled_from(["energy", "paper"]),
)
def test_replanning_mission_never_enters_a_hidden_wall(x, gap_lo, gap, door, objective) -> None:
    """A hidden wall across the world, with a door somewhere or none: with replanning the robot
    reaches the goal (through the door, or over the wall) and never enters the wall."""
    if door:
        hidden = [
            {"box": {"min": [x, 0.0, 0.0], "max": [x + 0.2, gap_lo, 1.0]}},
            {"box": {"min": [x, gap_lo + gap, 0.0], "max": [x + 0.2, 6.0, 1.0]}},
        ]
    else:
        hidden = [{"box": {"min": [x, 0.0, 0.0], "max": [x + 0.2, 6.0, 1.0]}}]
    sc = parse_scenario(_scenario(hidden, inflation_m=0.15, objective=objective))
    r = run_mission(sc, MissionOptions(plant="kinematic"))
    assert r.status is ExitStatus.REACHED, r.message
    assert r.plan.replans  # the wall lies across the route, so the robot comes within range
    if not door:
        assert r.plan.replans[0].method != "intact"
    if not door:
        assert "fly" in r.trace.modes
    elif objective == "paper":  # a ground route exists, and Algorithm 1 walks when it can
        assert set(r.trace.modes) == {"walk"}
    p = np.array([[q.x_m, q.y_m, q.z_m] for q in r.trace.poses])
    for lo, hi in r.hidden_boxes:
        inside = np.all((p >= np.asarray(lo)) & (p <= np.asarray(hi)), axis=1)
        assert not inside.any()


def test_obstacle_in_range_at_the_start_is_sensed_before_moving() -> None:
    near = {"box": {"min": [2.0, 0.0, 0.0], "max": [2.2, 4.6, 1.0]}}  # 1 m ahead, range 1.5
    r = run_mission(
        parse_scenario(_scenario([near], inflation_m=0.15)),
        MissionOptions(plant="kinematic", planner="energy"),
    )
    assert r.status is ExitStatus.REACHED, r.message
    first = r.plan.replans[0]
    assert first.step == 0 and first.t_s == 0.0 and first.method == "repair"
    assert first.position_m[:2] == pytest.approx((1.0, 3.0), abs=1e-6)


class Creep:
    """A toy walk controller: nominal sub-steps straight along +x, no feedback."""

    closed_loop = False

    def __init__(self, params, mpc_config) -> None:
        self.params = params
        self.solve_times_s: list[float] = []

    def start(self, path, pose, settings) -> None:
        self.left = round(path.length_m / (2 * settings.step_length_m * 0.7071))
        self.a = settings.step_length_m

    def command(self, pose, progress_m):
        if self.left <= 0:
            return None
        self.left -= 1
        return WalkCommand(np.array([self.a, self.a]), final=self.left == 0)


@pytest.fixture
def toy_roles():
    """The toy planner and walk controller registered for one test (the registries restored
    afterwards, so other tests see only the built-ins)."""
    from morphomove import roles

    with (
        roles.PLANNERS.registered("hand", HandPlanner()),
        roles.WALK_CONTROLLERS.registered("creep", Creep),
    ):
        yield


def test_a_registered_planner_and_walk_controller_run_a_mission_by_name(toy_roles):
    """A new planner and a new walk controller are one class and one register call each: the
    mission builds them by name, on a known map and on a map with a hidden obstacle."""
    assert "hand" in planner_names()
    assert isinstance(make_walk_controller("creep", parse_scenario(OPEN).params, None), Creep)
    sc = parse_scenario({**OPEN, "planner": {"objective": "hand"}})  # the schema accepts it
    res = run_mission(sc, MissionOptions(plant="kinematic", walker="creep"))
    assert res.plan.objective == "hand" and res.trace.modes == ["walk", "fly", "walk"]
    assert res.plan.first is not None and res.plan.first.modes == ["walk", "fly", "walk"]
    assert res.metrics.walk is not None  # walked by the toy controller
    hidden = {"box": {"min": [2.9, 0.0, 0.0], "max": [3.0, 0.6, 0.5]}}
    world = {**OPEN["world"], "hidden_obstacles": [hidden]}
    sc_h = parse_scenario({**OPEN, "world": world, "planner": {"objective": "hand"}})
    res_h = run_mission(sc_h, MissionOptions(plant="kinematic", walker="creep"))
    assert res_h.plan.replans and res_h.plan.replans[0].revealed == (0,)
    assert len(res_h.plan.rounds) == 2  # planned again (the default repair) after the sighting


def test_unknown_role_names_are_scenario_errors():
    sc = parse_scenario(OPEN)
    with pytest.raises(ScenarioError) as info:
        run_mission(sc, MissionOptions(plant="kinematic", planner="nonsense"))
    assert info.value.key == "planner.objective"
    with pytest.raises(ScenarioError) as info:
        run_mission(sc, MissionOptions(plant="kinematic", walker="nonsense"))
    assert info.value.key == "controller"
    with pytest.raises(ScenarioError) as info:
        run_mission(sc, MissionOptions(plant="nonsense"))
    assert info.value.key == "sim"


def test_start_at_the_goal_is_reached_at_once():
    sc = parse_scenario({**OPEN, "goal": OPEN["start"]})
    res = run_mission(sc, MissionOptions(plant="kinematic"))
    assert res.status is ExitStatus.REACHED and res.trace.modes == []
    assert [e.kind for e in res.events] == [EventKind.GOAL_REACHED]
    assert len(res.trace.poses) == 1 and res.plan.first is not None


def test_a_plant_failure_while_standing_up_ends_the_mission_with_its_status():
    """A plant that fails in reset (the twin touching an obstacle while settling) ends the
    mission with that status and a result, instead of escaping the runner."""
    box = {"box": {"min": [3.0, 1.8, 0.0], "max": [3.2, 2.0, 0.3]}}
    sc = parse_scenario({**OPEN, "world": {**OPEN["world"], "obstacles": [box]}})
    plant = make_plant("kinematic", sc.params, seed=0)

    def touching(position_m, yaw_rad=0.0):
        raise PlantFailure(ExitStatus.COLLIDED, "robot_prop_0 touched obstacle_0 while settling")

    plant.reset = touching  # type: ignore[method-assign]
    res = run_mission(sc, MissionOptions(plant=plant))
    assert res.status is ExitStatus.COLLIDED
    assert "world.obstacles.0" in res.message  # the scenario's key, not the geom's name
    assert res.events[-1].kind is EventKind.FAILURE and res.trace.modes == []
    assert res.to_json()["status"] == "collided"


def test_a_mission_that_runs_out_of_its_wall_clock_budget_ends_timed_out():
    sc = parse_scenario(OPEN)
    res = run_mission(sc, MissionOptions(plant="kinematic", max_wall_s=0.0))
    assert res.status is ExitStatus.TIMED_OUT and "wall-clock budget" in res.message
    assert res.to_json()["status"] == "timed_out"


def test_the_default_wall_clock_budget_grows_with_the_route():
    from morphomove.mission.setup import WALL_BUDGET_BASE_S, wall_budget_s

    assert wall_budget_s(0.0) == WALL_BUDGET_BASE_S
    assert wall_budget_s(10.0) > wall_budget_s(1.0) > WALL_BUDGET_BASE_S


def test_on_plan_sees_the_first_plan_before_it_is_executed():
    seen = []
    res = run_mission(
        parse_scenario(OPEN), MissionOptions(plant="kinematic"), MissionHooks(on_plan=seen.append)
    )
    assert len(seen) == 1 and seen[0].segments == res.plan.first.segments
