"""Algorithm 1 (paper Sec. IV-A): walk where possible, fly only where walking cannot get through."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from morphomove.errors import NoPathError
from morphomove.planning.algorithm1 import plan_bimodal_grid
from morphomove.planning.astar import astar_2d, astar_3d
from morphomove.planning.plan import Mode
from morphomove.planning.repair import plan_cells
from morphomove.planning.validate import validate_plan
from morphomove.world.grid import build_grid
from morphomove.world.scenario import builtin_names, load_scenario


def _paper(sc):
    return plan_bimodal_grid(sc.grid, sc.start, sc.goal)


EXPECTED_MODES = {
    "paper-barrier": ["walk", "fly", "walk"],
    "open-field": ["walk"],
    "detour": ["walk"],
    "pen": ["walk", "fly", "walk"],
    "two-walls": ["walk", "fly", "walk", "fly", "walk"],
    "hidden-wall": ["walk"],  # on its known map; the hidden wall is for the mission to find
}


def _transitions(plan):
    """(take-off points, landing points) of a plan."""
    segs = plan.segments
    ups = [b.points[0] for a, b in itertools.pairwise(segs) if a.mode is Mode.WALK]
    downs = [b.points[0] for a, b in itertools.pairwise(segs) if a.mode is Mode.FLY]
    return ups, downs


def test_every_builtin_is_covered():
    assert set(builtin_names()) == set(EXPECTED_MODES)


@pytest.mark.parametrize("name", sorted(EXPECTED_MODES))
def test_builtin_modes_and_validity(name):
    sc = load_scenario(name)
    plan = _paper(sc)
    assert plan.modes == EXPECTED_MODES[name]
    report = validate_plan(plan, sc.grid, sc.start, sc.goal)
    assert report.modes == tuple(EXPECTED_MODES[name])
    assert plan.expanded_nodes > 0
    assert plan.planning_time_s > 0
    assert plan.objective == "paper"


def test_paper_barrier_takes_off_at_the_wall_and_lands_right_behind_it():
    sc = load_scenario("paper-barrier")  # wall x 3.5..3.8, 1.2 m high, goal y = 2.0
    plan = _paper(sc)
    (up,), (down,) = _transitions(plan)
    res = sc.spec.world.resolution_m
    # take-off: the explored ground cell nearest the goal = the last cell before the wall
    np.testing.assert_allclose(up, [3.5 - res / 2, 2.0 + res / 2, 0.0], atol=1e-9)
    # landing: the first cell behind the wall ("lands as soon as the obstacle is cleared")
    np.testing.assert_allclose(down, [3.8 + res / 2, 2.0 + res / 2, 0.0], atol=1e-9)
    fly = plan.segments[1].points
    assert fly[:, 2].max() > 1.2
    # the descent is vertical: the last fly points share x, y with the landing point
    np.testing.assert_allclose(fly[-3:, :2], np.tile(down[:2], (3, 1)), atol=1e-9)


def test_two_walls_lands_between_the_walls():
    sc = load_scenario("two-walls")  # walls at x 3.0..3.3 and 6.5..6.8
    plan = _paper(sc)
    ups, downs = _transitions(plan)
    assert len(ups) == len(downs) == 2
    assert 3.3 < downs[0][0] < 6.5
    assert ups[0][0] < 3.0 and 3.3 < ups[1][0] < 6.5 and downs[1][0] > 6.8


def test_pen_flies_out_of_the_pen_and_walks_on():
    sc = load_scenario("pen")  # fence x, y in 0.8..2.2
    plan = _paper(sc)
    (up,), (down,) = _transitions(plan)
    assert all(0.9 < v < 2.1 for v in up[:2])
    assert not all(0.8 <= v <= 2.2 for v in down[:2])
    assert plan.segments[-1].mode is Mode.WALK
    assert plan.segments[-1].length_m > plan.segments[1].length_m


def test_deterministic():
    sc = load_scenario("two-walls")
    a, b = _paper(sc), _paper(sc)
    assert a.modes == b.modes and a.expanded_nodes == b.expanded_nodes
    for sa, sb in zip(a.segments, b.segments, strict=True):
        np.testing.assert_array_equal(sa.points, sb.points)


def _sealed_goal_grid():
    # goal at (3, 3, 0) enclosed by four walls up to the ceiling
    boxes = [
        ((2.5, 2.5, 0.0), (3.5, 2.6, 2.0)),
        ((2.5, 3.4, 0.0), (3.5, 3.5, 2.0)),
        ((2.5, 2.5, 0.0), (2.6, 3.5, 2.0)),
        ((3.4, 2.5, 0.0), (3.5, 3.5, 2.0)),
    ]
    return build_grid((4.0, 4.0, 2.0), 0.1, boxes)


def test_sealed_goal_is_no_path():
    grid = _sealed_goal_grid()
    with pytest.raises(NoPathError, match="not even by flying"):
        plan_bimodal_grid(grid, (0.5, 0.5, 0.0), (3.0, 3.0, 0.0))


def test_start_in_the_air_lands_below_then_walks():
    grid = build_grid((4.0, 2.0, 2.0), 0.1, [])
    plan = plan_bimodal_grid(grid, (1.0, 1.0, 1.0), (3.0, 1.0, 0.0))
    assert plan.modes == ["fly", "walk"]
    fly = plan.segments[0].points
    np.testing.assert_allclose(fly[:, :2], np.tile([1.05, 1.05], (len(fly), 1)))
    assert fly[-1, 2] == 0.0
    validate_plan(plan, grid, (1.0, 1.0, 1.0), (3.0, 1.0, 0.0))


def test_goal_in_the_air_walks_below_it_then_climbs():
    grid = build_grid((4.0, 2.0, 2.0), 0.1, [])
    goal = (3.0, 1.0, 1.0)
    plan = plan_bimodal_grid(grid, (0.5, 1.0, 0.0), goal)
    assert plan.modes == ["walk", "fly"]
    np.testing.assert_allclose(plan.segments[0].points[-1], [3.05, 1.05, 0.0])
    np.testing.assert_allclose(plan.points[-1], [3.05, 1.05, 1.05])
    validate_plan(plan, grid, (0.5, 1.0, 0.0), goal)


def test_goal_on_top_of_a_box():
    grid = build_grid((4.0, 2.0, 2.0), 0.1, [((2.5, 0.5, 0.0), (3.5, 1.5, 0.8))])
    goal = (3.0, 1.0, 0.85)
    plan = plan_bimodal_grid(grid, (0.5, 1.0, 0.0), goal)
    assert plan.modes == ["walk", "fly"]
    validate_plan(plan, grid, (0.5, 1.0, 0.0), goal)


def test_start_equals_goal_is_a_one_point_walk():
    grid = build_grid((2.0, 2.0, 1.0), 0.1, [])
    plan = plan_bimodal_grid(grid, (1.0, 1.0, 0.0), (1.01, 1.01, 0.0))
    assert plan.modes == ["walk"] and plan.length_m == 0.0
    validate_plan(plan, grid, (1.0, 1.0, 0.0), (1.0, 1.0, 0.0))


# ---------------------------------------------------------------- property test


@st.composite
def worlds(draw):
    nx = draw(st.integers(6, 16))
    ny = draw(st.integers(3, 12))
    nz = draw(st.integers(2, 6))
    res = draw(st.sampled_from([0.1, 0.25, 1.0]))
    boxes = []
    for _ in range(draw(st.integers(0, 6))):
        lo = [draw(st.integers(0, n - 1)) for n in (nx, ny, nz)]
        hi = [
            draw(st.integers(a, min(n - 1, a + 8))) for a, n in zip(lo, (nx, ny, nz), strict=False)
        ]
        if draw(st.booleans()):  # a wall from the ground up
            lo[2] = 0
        boxes.append((tuple(v * res for v in lo), tuple((v + 0.9) * res for v in hi)))
    grid = build_grid((nx * res, ny * res, nz * res), res, boxes)
    ground = np.argwhere(grid.ground_free)
    air = np.argwhere(grid.free)
    if len(ground) == 0:
        return None
    s = ground[draw(st.integers(0, len(ground) - 1))]
    in_air = draw(st.integers(0, 9)) == 0
    pool = air if in_air else ground
    g = pool[draw(st.integers(0, len(pool) - 1))]
    if len(g) == 2:
        g = np.append(g, 0)
    start = ((s[0] + 0.5) * res, (s[1] + 0.5) * res, 0.0)
    goal = tuple(float((v + 0.5) * res) for v in g)
    if g[2] == 0:
        goal = (goal[0], goal[1], 0.0)
    return grid, start, goal


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_plans_on_random_worlds_are_valid_and_walk_when_possible(world):
    if world is None:
        return
    grid, start, goal = world
    s, g = grid.world_to_cell(start), grid.world_to_cell(goal)
    reachable = astar_3d(grid.free, s, g).found  # any walk/fly route at all
    try:
        plan = plan_bimodal_grid(grid, start, goal)
    except NoPathError:
        assert not reachable  # complete: no plan only when there is no route
        return
    assert reachable
    validate_plan(plan, grid, start, goal)
    # the plan's cell route is the cells under its points (what a repair continues from)
    assert plan.cells is not None
    assert np.array_equal(plan.cells, plan_cells(plan.points, grid.resolution_m))
    if g[2] == 0 and astar_2d(grid.ground_free, s[:2], g[:2]).found:
        assert plan.modes == ["walk"]  # never flies when a ground path exists


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 0.6))
def test_failed_ground_search_closes_the_4_connected_region(seed, density):
    # the docstring's claim behind "explored ground": closed set of a failed A* = 4-component
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    free = rng.random((12, 9)) > density
    cells = np.argwhere(free)
    if len(cells) < 2:
        return
    s, g = (tuple(int(v) for v in c) for c in cells[rng.choice(len(cells), 2, replace=False)])
    res = astar_2d(free, s, g)
    labels, _ = ndimage.label(free)
    assert res.found == (labels[s] == labels[g])
    if not res.found:
        np.testing.assert_array_equal(res.closed, labels == labels[s])
