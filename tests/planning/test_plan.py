"""Plan and Segment: frozen plans, and the one conversion of a cell route into segments."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import morphomove
from morphomove.planning.plan import Mode, Plan, Segment, cells_to_segments
from morphomove.world.scenario import load_scenario


def test_cells_to_segments_shares_junctions() -> None:
    cells = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [2, 0, 1], [2, 0, 0], [3, 0, 0]])
    segs = cells_to_segments(cells, 0.1)
    assert [s.mode.value for s in segs] == ["walk", "fly", "walk"]
    assert np.allclose(segs[0].points[-1], segs[1].points[0])
    assert np.allclose(segs[1].points[-1], segs[2].points[0])
    assert segs[1].points[0, 2] == 0.0 and segs[1].points[1, 2] == pytest.approx(0.15)


def test_from_cells_with_touch_and_go_merges_and_shares_junctions() -> None:
    cells = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 1], [3, 0, 0], [4, 0, 0]])
    plan = Plan.from_cells(cells, 1.0, 7, 0.1, touch_and_go=True)
    assert plan.modes == ["walk", "fly", "walk"]
    np.testing.assert_allclose(
        plan.segments[1].points, [[1.5, 0.5, 0], [2.5, 0.5, 1.5], [3.5, 0.5, 0]]
    )
    assert plan.segments[0].points[-1].tolist() == plan.segments[1].points[0].tolist()
    assert plan.expanded_nodes == 7 and plan.objective == "paper"
    assert plan.cells is not None and np.array_equal(plan.cells, cells)  # kept as given


def test_touch_and_go_becomes_a_zero_length_walk() -> None:
    cells = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 0], [2, 0, 1], [3, 0, 0]])
    plan = Plan.from_cells(cells, 1.0, 0, 0.0, touch_and_go=True)
    assert plan.modes == ["fly", "walk", "fly"]
    np.testing.assert_allclose(plan.segments[1].points, [[1.5, 0.5, 0.0], [1.5, 0.5, 0.0]])
    assert plan.segments[1].length_m == 0.0
    # the optimal search's convention: the landing ends one flight, the take-off starts the next
    assert [s.mode.value for s in cells_to_segments(cells, 1.0)] == ["fly", "fly"]


def test_one_cell_routes_are_one_point_segments() -> None:
    for touch in (False, True):
        (walk,) = cells_to_segments(np.array([[2, 1, 0]]), 0.5, touch)
        (fly,) = cells_to_segments(np.array([[2, 1, 3]]), 0.5, touch)
        assert walk.mode is Mode.WALK and walk.points.tolist() == [[1.25, 0.75, 0.0]]
        assert fly.mode is Mode.FLY and fly.points.tolist() == [[1.25, 0.75, 1.75]]


@st.composite
def routes(draw: st.DrawFn) -> np.ndarray:
    """Neighbour-move cell routes without repeated cells and without touch-and-go."""
    cell = [draw(st.integers(2, 5)), draw(st.integers(2, 5)), draw(st.integers(0, 2))]
    out = [tuple(cell)]
    for _ in range(draw(st.integers(0, 14))):
        step = draw(st.tuples(*[st.integers(-1, 1)] * 3))
        nxt = (cell[0] + step[0], cell[1] + step[1], max(0, cell[2] + step[2]))
        if nxt == tuple(cell):
            continue
        if len(out) >= 2 and cell[2] == 0 and out[-2][2] > 0 and nxt[2] > 0:
            continue  # a landing followed at once by a take-off (touch-and-go)
        cell = list(nxt)
        out.append(nxt)
    return np.array(out, dtype=np.int64)


@settings(max_examples=200, deadline=None)
@given(routes(), st.sampled_from([0.1, 0.25, 1.0]))
def test_both_conventions_agree_without_repeats_and_touch_and_go(cells, res) -> None:
    a = cells_to_segments(cells, res, touch_and_go=False)
    b = cells_to_segments(cells, res, touch_and_go=True)
    assert [s.mode for s in a] == [s.mode for s in b]
    for sa, sb in zip(a, b, strict=True):
        assert np.array_equal(sa.points, sb.points)


def test_plan_is_frozen_extras_and_cells_included() -> None:
    seg = Segment(Mode.WALK, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    given_extras = {"energy_j": 1.0}
    plan = Plan((seg,), 3, 0.5, "energy", given_extras, np.array([[0, 0, 0], [1, 0, 0]]))
    given_extras["energy_j"] = 2.0  # the plan holds its own copy
    assert plan.extras["energy_j"] == 1.0
    with pytest.raises(TypeError):
        plan.extras["time_s"] = 2.0  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.expanded_nodes = 4  # type: ignore[misc]
    assert plan.cells is not None
    with pytest.raises(ValueError):
        plan.cells[0, 0] = 5
    more = plan.with_extras({"time_s": 2.0, "energy_j": 3.0})
    assert dict(more.extras) == {"energy_j": 3.0, "time_s": 2.0}
    assert dict(plan.extras) == {"energy_j": 1.0}
    assert more.to_json()["time_s"] == 2.0 and np.array_equal(more.cells, plan.cells)
    assert Plan.from_json(plan.to_json()).cells is None


def test_plan_plots_itself() -> None:
    """A plan plots itself: the three axes of the plan figure (top, profile, 3D)."""
    sc = load_scenario("paper-barrier")
    fig = morphomove.plan(sc).plot(sc)
    top, prof, ax3 = fig.axes
    assert ax3.name == "3d" and prof.name == top.name == "rectilinear"
    assert top.get_legend_handles_labels()[1][:2] == ["walk", "fly"]
    assert prof.get_xlabel() == "distance along the route [m]"
