"""A mission with hidden obstacles: it reaches its goal only thanks to replanning."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.errors import ScenarioError
from morphomove.mission.replanning import run_replanning_mission
from morphomove.planning.validate import validate_plan
from morphomove.status import ExitStatus
from morphomove.world.grid import VoxelGrid, rasterise_boxes
from morphomove.world.scenario import parse_scenario


def _scenario(hidden: list, **planner: object) -> dict:
    return {
        "world": {
            "size_m": [8.0, 6.0, 2.0],
            "resolution_m": 0.1,
            "hidden_obstacles": hidden,
        },
        "start": [1.0, 3.0, 0.0],
        "goal": [7.0, 3.0, 0.0],
        "planner": dict(planner),
    }


WALL = {"box": {"min": [4.0, 1.0, 0.0], "max": [4.2, 5.0, 1.0]}}


def test_hidden_wall_reached_only_with_replanning() -> None:
    sc = parse_scenario(_scenario([WALL]))
    blind = run_replanning_mission(sc, "energy", replan=False)
    assert blind.status is ExitStatus.COLLIDED
    assert blind.initial_plan.modes == ["walk"]  # the first plan walks straight into the wall
    ok = run_replanning_mission(sc, "energy", replan=True)
    assert ok.status is ExitStatus.REACHED
    assert any(e.method == "repair" for e in ok.events)
    # the travelled route is valid on the true map (hidden wall included)
    truth = np.array(sc.grid.occupied) | rasterise_boxes(
        sc.grid.shape, 0.1, [((4.0, 1.0, 0.0), (4.2, 5.0, 1.0))]
    )
    truth.setflags(write=False)
    grid = VoxelGrid(truth, 0.1, sc.grid.size_m)
    validate_plan(ok.travelled, grid, sc.start, sc.goal)
    assert ok.to_json()["status"] == "reached" and ok.to_json()["replans"] >= 1


def test_sensor_range_decides_when_the_wall_is_seen() -> None:
    near = run_replanning_mission(parse_scenario(_scenario([WALL], sensor_range_m=0.5)))
    far = run_replanning_mission(parse_scenario(_scenario([WALL], sensor_range_m=2.5)))
    assert near.status is far.status is ExitStatus.REACHED
    assert far.events[0].step < near.events[0].step


def test_hidden_obstacle_off_the_route_needs_no_repair() -> None:
    off = {"box": {"min": [4.0, 5.2, 0.0], "max": [4.5, 5.8, 1.0]}}
    r = run_replanning_mission(parse_scenario(_scenario([off], sensor_range_m=3.0)))
    assert r.status is ExitStatus.REACHED
    assert [e.method for e in r.events] == ["intact"]


def test_hidden_obstacle_on_start_names_the_key() -> None:
    bad = {"box": {"min": [0.5, 2.5, 0.0], "max": [1.5, 3.5, 1.0]}}
    with pytest.raises(ScenarioError) as info:
        run_replanning_mission(parse_scenario(_scenario([bad])))
    assert info.value.key == "world.hidden_obstacles.0"


def test_mpc_mission_walks_around_the_hidden_wall_only_with_replanning() -> None:
    from morphomove.mission.replanning import run_replanning_mpc_mission

    sc = parse_scenario(_scenario([WALL]))
    blind = run_replanning_mpc_mission(sc, "energy", replan=False)
    assert blind.status is ExitStatus.COLLIDED
    ok = run_replanning_mpc_mission(sc, "energy", replan=True)
    assert ok.status is ExitStatus.REACHED, ok.message
    assert [e.method for e in ok.events] == ["repair"]
    assert set(ok.modes_executed) == {"walk"}
    final = ok.poses[-1]
    assert np.hypot(final.x_m - 7.0, final.y_m - 3.0) <= 0.05
    # never inside the wall (the follower's own drift included)
    xy = np.array([[p.x_m, p.y_m] for p in ok.poses])
    inside = (xy[:, 0] >= 4.0) & (xy[:, 0] <= 4.2) & (xy[:, 1] >= 1.0) & (xy[:, 1] <= 5.0)
    assert not inside.any()
    doc = ok.to_json()
    assert len(doc["replans"]) == 1 and doc["replans"][0]["method"] == "repair"
    for key in ("rmse_m", "max_error_m", "final_error_m", "reference", "trajectory", "plan"):
        assert key in doc
    assert doc["executed_plan"]["modes"] == ok.modes_executed
    # the blind run's log ends where the body met the wall (the plant may stop it first)
    last = blind.poses[-1]
    assert 3.5 <= last.x_m <= 4.2 and blind.mission.metrics is not None
    assert "hidden obstacle 0" in blind.message


def test_mpc_mission_takes_off_over_a_hidden_barrier_and_repairs_in_the_air() -> None:
    from morphomove.mission.replanning import run_replanning_mpc_mission

    hidden = [
        {"box": {"min": [4.0, 0.0, 0.0], "max": [4.2, 6.0, 1.0]}},  # across the world
        {"box": {"min": [5.5, 2.5, 0.0], "max": [6.0, 3.5, 1.9]}},  # seen in flight
    ]
    r = run_replanning_mpc_mission(parse_scenario(_scenario(hidden)), "energy")
    assert r.status is ExitStatus.REACHED, r.message
    assert "fly" in r.modes_executed
    assert [e.revealed for e in r.events] == [(0,), (1,)]
    assert r.events[1].position_m[2] > 0.0  # the second repair happened in the air


def test_paper_objective_replans_with_algorithm1_and_keeps_walking() -> None:
    """``paper``: Algorithm 1 for the first plan and again from the robot after the sighting,
    so the robot walks around the wall's end (Algorithm 1 prefers walking). Its grid path is
    not shortcut and hugs the wall's corner, hence an inflation larger than the gait's zig-zag."""
    from morphomove.mission.replanning import run_replanning_mpc_mission

    sc = parse_scenario(_scenario([WALL], inflation_m=0.15))
    blind = run_replanning_mpc_mission(sc, "paper", replan=False)
    assert blind.status is ExitStatus.COLLIDED
    ok = run_replanning_mpc_mission(sc, "paper")
    assert ok.status is ExitStatus.REACHED, ok.message
    assert ok.objective == "paper" and ok.plans[0].objective == "paper"
    assert [e.method for e in ok.replans] == ["scratch"]
    assert ok.replans[0].expanded > 0
    assert set(ok.modes_executed) == {"walk"}
    # the scenario's objective is the default
    sc_paper = parse_scenario(_scenario([WALL], objective="paper"))
    assert run_replanning_mpc_mission(sc_paper).objective == "paper"


def test_sensor_range_must_exceed_the_inflation() -> None:
    from morphomove.mission.replanning import run_replanning_mpc_mission

    sc = parse_scenario(_scenario([WALL], inflation_m=0.3, sensor_range_m=0.25))
    with pytest.raises(ScenarioError) as info:
        run_replanning_mpc_mission(sc)
    assert info.value.key == "planner.sensor_range_m"


@pytest.mark.slow
def test_twin_plans_hidden_obstacles_with_its_clearance() -> None:
    """On the twin the revealed wall is inflated by the plant's clearance like the known
    obstacles, and the wall is a physical geom: blind, the twin hits it."""
    from morphomove.mission.replanning import run_replanning_mpc_mission
    from morphomove.world.scenario import load_scenario

    sc = load_scenario("hidden-wall")
    ok = run_replanning_mpc_mission(sc, sim="twin")
    assert ok.status is ExitStatus.REACHED, ok.message
    assert ok.inflation_m > 0.5  # the twin's clearance, not the scenario's 0.1 m
    xy = np.array([[p.x_m, p.y_m] for p in ok.poses])
    for lo, hi in ok.hidden_boxes:  # the body centre kept the clearance (less the zig-zag)
        d = np.hypot(
            np.maximum(0.0, np.maximum(lo[0] - xy[:, 0], xy[:, 0] - hi[0])),
            np.maximum(0.0, np.maximum(lo[1] - xy[:, 1], xy[:, 1] - hi[1])),
        )
        assert d.min() > ok.inflation_m - 0.1


def test_plant_clearance_inflates_hidden_obstacles_and_falls_back_when_blocked(monkeypatch):
    """A plant's declared clearance inflates the revealed obstacles like the known ones; when no
    route exists with it, the scenario's own inflation is used (as the mission runner does)."""
    from morphomove.mission.replanning import run_replanning_mpc_mission
    from morphomove.sim.kinematic import KinematicPlant
    from morphomove.sim.plant import PlantCapabilities

    monkeypatch.setattr(KinematicPlant, "capabilities", PlantCapabilities("kinematic", 0.3))
    r = run_replanning_mpc_mission(parse_scenario(_scenario([WALL])), "energy")
    assert r.status is ExitStatus.REACHED and r.inflation_m == pytest.approx(0.3)
    xy = np.array([[p.x_m, p.y_m] for p in r.poses])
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
    r = run_replanning_mpc_mission(parse_scenario(low), "energy")
    assert r.inflation_m == 0.0 and r.status is ExitStatus.REACHED, r.message


def test_grid_level_mission_refuses_the_paper_objective() -> None:
    with pytest.raises(ScenarioError) as info:
        run_replanning_mission(parse_scenario(_scenario([WALL])), "paper")
    assert info.value.key == "planner.objective"


def test_run_mission_runs_the_replanning_mission_for_hidden_obstacles() -> None:
    from morphomove.mission.runner import run_mission

    r = run_mission(parse_scenario(_scenario([WALL])), "kinematic", objective="energy")
    assert r.status is ExitStatus.REACHED, r.message
    assert r.plan is not None and r.plan.modes == ["walk"]
    xy = np.array([[p.x_m, p.y_m] for p in r.poses])
    assert xy[:, 1].max() > 5.0  # walked around the wall's end at y = 5


def _blocked_reference(occ: np.ndarray, path: np.ndarray, start: int) -> int:
    """Plain-Python reading of the no-corner-cutting rule: every cell of the box spanned by a
    move must be free, and a move goes to a neighbour."""
    if occ[tuple(path[start])]:
        return start
    for m in range(start + 1, len(path)):
        a, b = path[m - 1], path[m]
        if np.abs(b - a).max() > 1:
            return m
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        if occ[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1, lo[2] : hi[2] + 1].any():
            return m
    return -1


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_first_blocked_move_matches_the_box_rule(seed: int) -> None:
    from morphomove.planning.repair import first_blocked_move

    rng = np.random.default_rng(seed)
    occ = rng.random((6, 6, 4)) < 0.15
    steps = rng.integers(-1, 2, size=(12, 3))
    if rng.random() < 0.2:
        steps[rng.integers(12)] = [2, 0, 0]  # a jump
    path = np.clip(np.cumsum(np.vstack([[[2, 2, 1]], steps]), axis=0), 0, [5, 5, 3])
    path = np.ascontiguousarray(path, dtype=np.int64)
    start = int(rng.integers(len(path)))
    assert first_blocked_move(occ, path, start) == _blocked_reference(occ, path, start)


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
    from morphomove.mission.replanning import run_replanning_mpc_mission

    if door:
        hidden = [
            {"box": {"min": [x, 0.0, 0.0], "max": [x + 0.2, gap_lo, 1.0]}},
            {"box": {"min": [x, gap_lo + gap, 0.0], "max": [x + 0.2, 6.0, 1.0]}},
        ]
    else:
        hidden = [{"box": {"min": [x, 0.0, 0.0], "max": [x + 0.2, 6.0, 1.0]}}]
    sc = parse_scenario(_scenario(hidden, inflation_m=0.15, objective=objective))
    r = run_replanning_mpc_mission(sc)
    assert r.status is ExitStatus.REACHED, r.message
    assert r.replans  # the wall lies across the route, so the robot comes within range
    if not door:
        assert r.replans[0].method != "intact"
    if not door:
        assert "fly" in r.modes_executed
    elif objective == "paper":  # a ground route exists, and Algorithm 1 walks when it can
        assert set(r.modes_executed) == {"walk"}
    p = np.array([[q.x_m, q.y_m, q.z_m] for q in r.poses])
    for lo, hi in r.hidden_boxes:
        inside = np.all((p >= np.asarray(lo)) & (p <= np.asarray(hi)), axis=1)
        assert not inside.any()


def test_obstacle_in_range_at_the_start_is_sensed_before_moving() -> None:
    from morphomove.mission.replanning import run_replanning_mpc_mission

    near = {"box": {"min": [2.0, 0.0, 0.0], "max": [2.2, 4.6, 1.0]}}  # 1 m ahead, range 1.5
    r = run_replanning_mpc_mission(parse_scenario(_scenario([near], inflation_m=0.15)), "energy")
    assert r.status is ExitStatus.REACHED, r.message
    first = r.replans[0]
    assert first.step == 0 and first.t_s == 0.0 and first.method == "repair"
    assert first.position_m[:2] == pytest.approx((1.0, 3.0), abs=1e-6)
