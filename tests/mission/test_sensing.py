"""Obstacle sensors: where along a route a hidden box comes into view, and what is revealed."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.mission.options import MissionOptions
from morphomove.mission.sensing import NullObstacleSensor, ObstacleSensor, RangeObstacleSensor
from morphomove.planning.plan import Mode, Segment

BOX = ((4.0, -1.0, 0.0), (4.2, 1.0, 1.0))
ROUTE = (Segment(Mode.WALK, np.array([[0.0, 0.0, 0.0], [8.0, 0.0, 0.0]])),)


def test_both_sensors_fill_the_role() -> None:
    assert isinstance(NullObstacleSensor(), ObstacleSensor)
    assert isinstance(RangeObstacleSensor([BOX], 1.5), ObstacleSensor)


def test_null_sensor_never_sees_anything() -> None:
    s = NullObstacleSensor()
    assert s.lookahead(ROUTE, np.zeros(3), 0.05) is None


@pytest.mark.parametrize("range_m", [0.5, 1.5, 2.5])
def test_range_sensor_sees_the_box_at_its_range_along_the_route(range_m: float) -> None:
    s = RangeObstacleSensor([BOX], range_m)
    sight = s.lookahead(ROUTE, np.zeros(3), 0.05)
    assert sight is not None and sight.segment == 0 and sight.obstacles == (0,)
    # the first sample within range: at most one step (0.05 m) past x = 4.0 - range
    assert 4.0 - range_m - 1e-9 <= sight.point_m[0] <= 4.0 - range_m + 0.05


def test_a_revealed_box_is_not_seen_again() -> None:
    s = RangeObstacleSensor([BOX], 1.5)
    sight = s.lookahead(ROUTE, np.zeros(3), 0.05)
    assert sight is not None and s.reveal(sight) == (0,)
    assert s.lookahead(ROUTE, np.zeros(3), 0.05) is None


def test_a_box_in_range_where_the_robot_stands_is_seen_before_moving() -> None:
    s = RangeObstacleSensor([BOX], 1.5)
    here = np.array([3.0, 0.0, 0.0])
    sight = s.lookahead(ROUTE, here, 0.05)
    assert sight is not None and sight.segment == -1
    assert np.allclose(sight.point_m, here)


def test_a_box_off_the_route_is_never_in_view() -> None:
    far = ((4.0, 5.0, 0.0), (4.2, 6.0, 1.0))
    assert RangeObstacleSensor([far], 1.5).lookahead(ROUTE, np.zeros(3), 0.05) is None


def _hidden_wall_scenario(flight: str):
    from morphomove.world.scenario import parse_scenario

    return parse_scenario(
        {
            "world": {
                "size_m": [6.0, 3.0, 2.5],
                "resolution_m": 0.1,
                "obstacles": [{"box": {"min": [2.0, 0.0, 0.0], "max": [2.2, 3.0, 1.0]}}],
                "hidden_obstacles": [{"box": {"min": [3.5, 0.0, 0.0], "max": [3.7, 3.0, 1.8]}}],
            },
            "start": [0.5, 1.5, 0.0],
            "goal": [5.5, 1.5, 0.0],
            "planner": {"inflation_m": 0.1, "flight": flight},
        }
    )


def test_known_map_carries_a_sampled_flight_planner_and_the_revealed_boxes_grown():
    from morphomove.mission.sensing import KnownMap

    known = KnownMap(_hidden_wall_scenario("rrt-connect"), 0.1)
    before = known.problem(np.array([0.5, 1.5, 0.0]))
    assert before.flight.planner == "rrt-connect" and before.index is not None
    assert before.revealed == ()
    known.reveal((0,))
    known.reveal((0,))  # seen again: kept once
    after = known.problem(np.array([1.0, 1.5, 0.0]))
    ((lo, hi),) = after.revealed
    np.testing.assert_allclose(lo, (3.4, -0.1, -0.1))
    np.testing.assert_allclose(hi, (3.8, 3.1, 1.9))


def test_known_map_with_astar_flights_has_no_index_nor_revealed_boxes():
    from morphomove.mission.sensing import KnownMap

    known = KnownMap(_hidden_wall_scenario("astar"), 0.1)
    known.reveal((0,))
    problem = known.problem(np.array([0.5, 1.5, 0.0]))
    assert problem.flight.planner == "astar" and problem.index is None and not problem.revealed


def test_a_mission_with_sampled_flights_repairs_over_a_hidden_wall_and_arrives():
    pytest.importorskip("ompl")
    from morphomove import run_mission

    result = run_mission(
        _hidden_wall_scenario("rrt-connect"), MissionOptions(plant="kinematic", seed=0)
    )
    assert result.status.value == "reached"
    assert [r.method for r in result.replans] == ["scratch"]  # re-planned with the new wall
    assert "fly" in result.modes_executed
