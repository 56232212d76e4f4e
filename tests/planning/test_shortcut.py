"""Line-of-sight shortcutting: exact supercover checks and plans that stay valid and cheaper."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.planning.base import PlanningProblem
from morphomove.planning.costs import estimate_plan
from morphomove.planning.optimal import OptimalPlanner
from morphomove.planning.plan import Mode
from morphomove.planning.shortcut import line_free, shortcut_points
from morphomove.planning.validate import validate_plan
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.grid import VoxelGrid
from morphomove.world.random_worlds import random_scenario
from morphomove.world.scenario import load_scenario, parse_scenario


def _plan_modal(grid, start_m, goal_m, params, objective, shortcut=True):
    return OptimalPlanner(objective).plan(PlanningProblem(grid, start_m, goal_m, params, shortcut))


def _touches(occ: np.ndarray, p0: np.ndarray, p1: np.ndarray, grow: float) -> bool:
    """Reference: does the segment touch any occupied closed cell grown by ``grow``?"""
    d = p1 - p0
    for c in np.argwhere(occ):
        lo, hi = c - grow, c + 1 + grow
        t0, t1 = 0.0, 1.0
        hit = True
        for a in range(3):
            if abs(d[a]) < 1e-15:
                if not lo[a] <= p0[a] <= hi[a]:
                    hit = False
                    break
                continue
            ta, tb = sorted(((lo[a] - p0[a]) / d[a], (hi[a] - p0[a]) / d[a]))
            t0, t1 = max(t0, ta), min(t1, tb)
        if hit and t0 <= t1:
            return True
    return False


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), density=st.floats(0.05, 0.4))
def test_line_free_is_safe_and_complete(seed: int, density: float) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random((6, 6, 4)) < density
    cells = rng.integers(0, [6, 6, 4], size=(2, 3))
    p0, p1 = cells[0] + 0.5, cells[1] + 0.5
    occ[tuple(cells[0])] = occ[tuple(cells[1])] = False
    free = line_free(occ, p0.astype(float), p1.astype(float), 0)
    if free:  # safety: never through or touching an occupied cell
        assert not _touches(occ, p0, p1, 0.0)
    if not _touches(occ, p0, p1, 1e-3):  # completeness away from ties
        assert free


def test_line_free_rejects_corner_cut() -> None:
    occ = np.zeros((2, 2, 1), dtype=bool)
    occ[1, 0, 0] = True
    # diagonal from (0, 0) to (1, 1) passes the shared corner of the occupied cell (1, 0)
    assert not line_free(occ, np.array([0.5, 0.5, 0.5]), np.array([1.5, 1.5, 0.5]), 0)
    occ[1, 0, 0] = False
    assert line_free(occ, np.array([0.5, 0.5, 0.5]), np.array([1.5, 1.5, 0.5]), 0)


def test_open_field_walk_becomes_a_straight_line() -> None:
    occ = np.zeros((30, 20, 3), dtype=bool)
    occ.setflags(write=False)
    grid = VoxelGrid(occ, 0.1, (3.0, 2.0, 0.3))
    plan = _plan_modal(grid, (0.05, 0.05, 0.0), (2.95, 1.05, 0.0), DEFAULT_PARAMS, "distance")
    assert plan.modes == ["walk"]
    assert len(plan.segments[0].points) == 2
    assert plan.length_m == pytest.approx(np.hypot(2.9, 1.0))


@pytest.mark.parametrize("kind", ["wall", "gaps", "pen", "barrier", "clutter"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shortcut_plans_stay_valid_and_never_cost_more(kind: str, seed: int) -> None:
    d = random_scenario(np.random.default_rng(100 + seed), kind, resolution_m=0.2)
    sc = parse_scenario(d)
    for objective in ("energy", "time", "distance"):
        raw = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, objective, shortcut=False)
        short = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, objective, shortcut=True)
        validate_plan(short, sc.grid, sc.start, sc.goal)
        a, b = estimate_plan(raw, sc.params), estimate_plan(short, sc.params)
        assert b.energy_j <= a.energy_j * (1 + 1e-12)
        assert b.time_s <= a.time_s * (1 + 1e-12)
        assert b.length_m <= a.length_m * (1 + 1e-12)
        assert short.modes == raw.modes
        for s_raw, s_short in zip(raw.segments, short.segments, strict=True):
            assert np.allclose(s_raw.points[[0, -1]], s_short.points[[0, -1]])
            assert len(s_short.points) <= len(s_raw.points)


def test_fly_shortcut_keeps_vertical_takeoff_and_landing() -> None:
    sc = load_scenario("paper-barrier")
    plan = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, "energy")
    fly = next(s for s in plan.segments if s.mode is Mode.FLY)
    assert fly.points[0, 2] == 0.0 and fly.points[-1, 2] == 0.0
    assert np.allclose(fly.points[0, :2], fly.points[1, :2])  # straight up
    assert np.allclose(fly.points[-1, :2], fly.points[-2, :2])  # straight down


def test_short_polylines_unchanged() -> None:
    occ = np.zeros((3, 3, 2), dtype=bool)
    occ.setflags(write=False)
    grid = VoxelGrid(occ, 0.1, (0.3, 0.3, 0.2))
    pts = np.array([[0.05, 0.05, 0.0], [0.15, 0.15, 0.0]])
    assert np.array_equal(shortcut_points(pts, grid, Mode.WALK), pts)
