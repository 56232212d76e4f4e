import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.errors import GridTooLargeError
from morphomove.world.grid import build_grid, grid_shape


def test_shape_tolerates_float_division():
    assert grid_shape((8.0, 4.0, 3.0), 0.1) == (80, 40, 30)


def test_boundary_included_and_inflation():
    # box edge exactly on a cell centre (0.25) is covered
    g = build_grid((1.0, 1.0, 1.0), 0.1, [((0.25, 0.0, 0.0), (0.35, 1.0, 1.0))])
    assert g.occupied[2, 0, 0] and g.occupied[3, 0, 0] and not g.occupied[4, 0, 0]
    assert not g.occupied[1, 0, 0]
    gi = build_grid((1.0, 1.0, 1.0), 0.1, [((0.25, 0.0, 0.0), (0.35, 1.0, 1.0))], inflation_m=0.1)
    assert gi.occupied[1, 0, 0] and gi.occupied[4, 0, 0] and not gi.occupied[5, 0, 0]


def test_cell_conversions_round_trip():
    g = build_grid((2.0, 1.0, 1.0), 0.05, [])
    c = g.world_to_cell((1.0, 0.5, 0.0))
    assert c == (20, 10, 0)
    np.testing.assert_allclose(g.cell_to_world(c), [1.025, 0.525, 0.025])
    assert g.world_to_cell((2.0, 1.0, 1.0)) == (39, 19, 19)


def test_cell_limit_refused_before_allocation():
    with pytest.raises(GridTooLargeError, match="resolution"):
        build_grid((100.0, 100.0, 100.0), 0.01, [], max_cells=50_000_000)


_coord = st.floats(0.0, 2.0, allow_nan=False)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(_coord, _coord, _coord, _coord, _coord, _coord), max_size=4),
    st.sampled_from([0.1, 0.25, 0.3]),
    st.sampled_from([0.0, 0.05, 0.2]),
)
def test_occupancy_matches_the_cell_centre_rule(raw, res, infl):
    boxes = [
        ((min(a, d), min(b, e), min(c, f)), (max(a, d), max(b, e), max(c, f)))
        for a, b, c, d, e, f in raw
    ]
    g = build_grid((2.0, 1.5, 1.0), res, boxes, inflation_m=infl)
    idx = np.indices(g.shape).reshape(3, -1).T
    centres = g.cell_to_world(idx)
    want = np.zeros(len(idx), bool)
    for lo, hi in boxes:
        lo_a, hi_a = np.asarray(lo) - infl, np.asarray(hi) + infl
        # the rasteriser rounds with a 1e-9 cell tolerance; stay clear of exact ties
        near = np.any((np.abs(centres - lo_a) < 1e-6) | (np.abs(centres - hi_a) < 1e-6), axis=1)
        inside = np.all((centres >= lo_a) & (centres <= hi_a), axis=1)
        want |= inside
        if near.any():
            want[near] = g.occupied.reshape(-1)[near]
    want |= np.any(centres > np.asarray(g.size_m), axis=1)  # a partial last cell: occupied
    np.testing.assert_array_equal(g.occupied.reshape(-1), want)
    assert not g.occupied.flags.writeable


def test_ground_free_and_contains():
    g = build_grid((1.0, 1.0, 1.0), 0.1, [((0.0, 0.0, 0.0), (0.45, 1.0, 0.05))])
    assert g.ground_free.shape == (10, 10)
    assert not g.ground_free[:5].any() and g.ground_free[5:].all()
    assert g.free[:5, :, 1].all()  # the box is one cell high
    assert g.contains((1.0, 1.0, 1.0)) and not g.contains((1.0, 1.01, 0.0))
