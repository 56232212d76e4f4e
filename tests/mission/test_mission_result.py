"""The grouped mission result, its options, and metrics that are absent with a reason."""

import json

import numpy as np
import pytest

from morphomove.mission.metrics import (
    NO_GAIT_CYCLE,
    NO_ROUTE,
    NO_WALK,
    MissionMetrics,
    mission_metrics,
    tracking_metrics,
)
from morphomove.mission.options import DEFAULT_PLANT, MissionHooks, MissionOptions
from morphomove.mission.results import SCHEMA_VERSION, MissionResult, RunConfig, no_route_result
from morphomove.mission.runner import run_mission
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.status import ExitStatus
from morphomove.world.scenario import load_scenario, parse_scenario

OPEN = {
    "world": {"size_m": [4.0, 2.0, 2.0], "resolution_m": 0.1},
    "start": [0.5, 1.0, 0.0],
    "goal": [3.5, 1.0, 0.0],
}
KINEMATIC = MissionOptions(plant="kinematic")


@pytest.fixture(scope="module")
def fly_only() -> MissionResult:
    """paper-barrier under the energy objective: one flight from start to goal, no walk."""
    return run_mission(
        load_scenario("paper-barrier"), MissionOptions(plant="kinematic", planner="energy")
    )


@pytest.fixture(scope="module")
def walk() -> MissionResult:
    return run_mission(parse_scenario(OPEN), KINEMATIC)


def test_a_fly_only_mission_has_no_tracking_metrics_but_a_reason(fly_only) -> None:
    assert fly_only.status is ExitStatus.REACHED and fly_only.trace.modes == ["fly"]
    m = fly_only.metrics
    assert m.walk is None and m.reason == NO_WALK
    assert m.rmse_m is None and m.max_error_m is None and m.final_error_m is None
    assert m.samples == 0 and m.goal_distance_m is not None and m.goal_distance_m < 0.05


def test_the_json_says_null_and_why_never_zero(fly_only) -> None:
    doc = json.loads(json.dumps(fly_only.to_json()))
    assert doc["schema_version"] == SCHEMA_VERSION == 2
    for key in ("rmse_m", "max_error_m", "final_error_m", "substep_rmse_m", "along_track_final_m"):
        assert doc[key] is None, key
    assert doc["metrics_reason"] == NO_WALK and doc["samples"] == 0


def test_a_walking_mission_reports_its_metrics_and_no_reason(walk) -> None:
    doc = walk.to_json()
    assert doc["metrics_reason"] is None and doc["samples"] > 0
    assert doc["rmse_m"] == walk.metrics.rmse_m == walk.metrics.walk.rmse_m > 0.0
    assert doc["goal_distance_m"] == walk.metrics.goal_distance_m


def test_the_flat_names_are_aliases_of_the_groups(walk) -> None:
    assert walk.poses is walk.trace.poses and walk.segments is walk.trace.segments
    assert walk.modes_executed is walk.trace.modes
    assert walk.plans is walk.plan.rounds and walk.plan.first is walk.plan.rounds[0]
    assert walk.executed is walk.plan.executed and walk.replans == walk.plan.replans == ()
    assert (walk.objective, walk.replan) == (walk.plan.objective, walk.plan.replan)
    assert (walk.inflation_m, walk.hidden_boxes) == (walk.plan.inflation_m, ())
    assert (walk.sim, walk.seed, walk.sensor) == ("kinematic", 0, walk.config.sensor)
    assert walk.disturbance == walk.config.disturbance
    assert walk.flight_controller == walk.config.flight_controller
    assert walk.wall_time_s == walk.config.wall_time_s > 0.0
    with pytest.raises(AttributeError):
        walk.poses = []  # read-only


def test_mission_metrics_need_a_reason_exactly_when_absent() -> None:
    with pytest.raises(ValueError, match="reason"):
        MissionMetrics()
    ref = np.array([[0.0, 0.0], [1.0, 0.0]])
    walked = tracking_metrics(ref, ref, ref)
    with pytest.raises(ValueError, match="reason"):
        MissionMetrics(walked, 0.0, NO_WALK)
    assert MissionMetrics(walked, 0.0).rmse_m == 0.0


def test_a_walk_without_a_gait_cycle_gives_no_metrics() -> None:
    m = mission_metrics([np.zeros(0)], [np.zeros(3)], 0.4)
    assert m.walk is None and m.reason == NO_GAIT_CYCLE and m.goal_distance_m == 0.4
    assert mission_metrics([], [], 0.4).reason == NO_WALK


def test_a_mission_without_a_route_has_no_metrics_at_all() -> None:
    result = no_route_result(RunConfig(sim="kinematic"), "no route")
    doc = result.to_json()
    assert result.plan.first is None and result.trace.poses == []
    assert doc["metrics_reason"] == NO_ROUTE and doc["goal_distance_m"] is None
    assert doc["plan"] is None and doc["status"] == "no_path"


def test_run_mission_takes_one_options_object() -> None:
    sc = parse_scenario(OPEN)
    with pytest.raises(TypeError, match="MissionOptions"):
        run_mission(sc, "kinematic")  # type: ignore[arg-type]
    lines: list[str] = []
    run_mission(sc, KINEMATIC, MissionHooks(progress=lines.append))
    assert any(line.startswith("planned ") for line in lines)
    assert MissionOptions().plant == DEFAULT_PLANT == "twin"


def test_mission_options_refuse_impossible_limits() -> None:
    with pytest.raises(ValueError, match="max_rounds"):
        MissionOptions(max_rounds=0)
    with pytest.raises(ValueError, match="max_wall_s"):
        MissionOptions(max_wall_s=-1.0)


def test_a_result_from_the_flat_fields_of_earlier_versions() -> None:
    ref = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    plan = Plan((Segment(Mode.WALK, ref),), 0, 0.0, "mpc")
    walked = tracking_metrics(ref[:, :2], ref[:, :2], ref)
    result = MissionResult.from_flat(
        ExitStatus.REACHED, plan, [], [], ["walk"], metrics=walked, sim="twin", plans=(plan,)
    )
    assert result.plan.first is plan and result.plan.rounds == (plan,)
    assert result.metrics.walk is walked and result.metrics.goal_distance_m == 0.0
    assert result.config.sim == "twin" and result.trace.modes == ["walk"]
    bare = MissionResult.from_flat(ExitStatus.REACHED, None, [], [], [])
    assert bare.metrics.reason == NO_WALK
