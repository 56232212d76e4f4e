"""A mission with hidden obstacles: it reaches its goal only thanks to replanning."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.errors import ScenarioError
from morphomove.mission.grid_mission import run_grid_mission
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
    blind = run_grid_mission(sc, "energy", replan=False)
    assert blind.status is ExitStatus.COLLIDED
    assert blind.initial_plan.modes == ["walk"]  # the first plan walks straight into the wall
    ok = run_grid_mission(sc, "energy", replan=True)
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
    near = run_grid_mission(parse_scenario(_scenario([WALL], sensor_range_m=0.5)))
    far = run_grid_mission(parse_scenario(_scenario([WALL], sensor_range_m=2.5)))
    assert near.status is far.status is ExitStatus.REACHED
    assert far.events[0].step < near.events[0].step


def test_hidden_obstacle_off_the_route_needs_no_repair() -> None:
    off = {"box": {"min": [4.0, 5.2, 0.0], "max": [4.5, 5.8, 1.0]}}
    r = run_grid_mission(parse_scenario(_scenario([off], sensor_range_m=3.0)))
    assert r.status is ExitStatus.REACHED
    assert [e.method for e in r.events] == ["intact"]


def test_hidden_obstacle_on_start_names_the_key() -> None:
    bad = {"box": {"min": [0.5, 2.5, 0.0], "max": [1.5, 3.5, 1.0]}}
    with pytest.raises(ScenarioError) as info:
        run_grid_mission(parse_scenario(_scenario([bad])))
    assert info.value.key == "world.hidden_obstacles.0"


def test_grid_level_mission_refuses_the_paper_objective() -> None:
    with pytest.raises(ScenarioError) as info:
        run_grid_mission(parse_scenario(_scenario([WALL])), "paper")
    assert info.value.key == "planner.objective"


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
