"""Plan repair after revealed obstacles: valid, spliced, never better than a fresh optimum."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from morphomove.planning.costs import edge_costs, energy_model, path_move_costs
from morphomove.planning.optimal import ModalSearch
from morphomove.planning.repair import broken_stretch, repair_path
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.grid import build_grid, rasterise_boxes

RES = 0.1
COSTS = edge_costs(energy_model(DEFAULT_PARAMS), "energy")


def _valid(occ: np.ndarray, path: np.ndarray) -> bool:
    """Every cell of ``path`` free and every move a graph move on ``occ`` (nothing broken)."""
    return broken_stretch(occ, np.ascontiguousarray(path, dtype=np.int64), 0) == (-1, -1)


def test_move_costs_sum_to_search_cost() -> None:
    occ = np.zeros((20, 10, 4), dtype=bool)
    occ[10, :, :2] = True
    search = ModalSearch(occ.shape)
    res = search.search(occ, RES, (1, 5, 0), (18, 5, 0), COSTS)
    assert res.found
    assert path_move_costs(res.path, RES, COSTS).sum() == pytest.approx(res.cost, rel=1e-12)


def test_broken_stretch_finds_blocked_cells_and_corner_cuts() -> None:
    occ = np.zeros((8, 3, 1), dtype=bool)
    path = np.array([[i, 1, 0] for i in range(8)], dtype=np.int64)
    assert broken_stretch(occ, path, 0) == (-1, -1)
    occ[3, 1, 0] = occ[5, 1, 0] = True
    # the moves into 3, 4 (from occupied 3), 5 and 6 (from occupied 5) are broken
    assert broken_stretch(occ, path, 0) == (3, 6)
    diag = np.array([[0, 0, 0], [1, 1, 0]], dtype=np.int64)
    occ2 = np.zeros((2, 2, 1), dtype=bool)
    occ2[1, 0, 0] = True
    assert broken_stretch(occ2, diag, 0) == (1, 1)


def test_rasterise_matches_build_grid() -> None:
    box = ((0.32, 0.1, 0.0), (0.71, 0.45, 0.3))
    grid = build_grid((1.0, 1.0, 0.5), 0.1, [box], 0.05)
    assert np.array_equal(rasterise_boxes(grid.shape, 0.1, [box], 0.05), grid.occupied)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), frac=st.floats(0.1, 0.8))
def test_repair_is_valid_and_never_beats_the_fresh_optimum(seed: int, frac: float) -> None:
    rng = np.random.default_rng(seed)
    shape = (16, 12, 4)
    occ = rng.random(shape) < 0.1
    occ[1, 1, 0] = occ[14, 10, 0] = False
    search = ModalSearch(shape)
    first = search.search(occ, RES, (1, 1, 0), (14, 10, 0), COSTS)
    if not first.found:
        return
    idx = int(frac * (len(first.path) - 1) * 0.5)
    # reveal a box somewhere on the remaining path (not on the robot or the goal)
    m = int(rng.integers(idx + 1, len(first.path)))
    c = first.path[m]
    new = occ.copy()
    lo = np.maximum(c - rng.integers(0, 3, 3), 0)
    hi = np.minimum(c + rng.integers(1, 3, 3), shape)
    new[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] = True
    new[tuple(first.path[idx])] = False
    new[14, 10, 0] = False
    rep = repair_path(search, new, RES, first.path, idx, COSTS)
    fresh = search.search(new, RES, tuple(first.path[idx]), (14, 10, 0), COSTS)
    assert rep.found == fresh.found
    if not rep.found:
        return
    assert tuple(rep.path[0]) == tuple(first.path[idx])
    assert tuple(rep.path[-1]) == (14, 10, 0)
    assert _valid(new, rep.path)
    assert path_move_costs(rep.path, RES, COSTS).sum() >= fresh.cost * (1 - 1e-12)
    if rep.method == "intact":
        assert np.array_equal(rep.path, first.path[idx:])


def test_repair_far_cheaper_search_than_scratch_in_big_world() -> None:
    # count expansions (never wall-clock): the repair stays local
    shape = (120, 60, 20)
    occ = np.zeros(shape, dtype=bool)
    occ[80, :, :12] = True  # a barrier far ahead
    search = ModalSearch(shape)
    first = search.search(occ, RES, (5, 30, 0), (115, 30, 0), COSTS)
    new = occ.copy()
    new[20:24, 20:40, :] = True  # revealed just ahead of the robot at x = 1.5 m
    idx = 10
    rep = repair_path(search, new, RES, first.path, idx, COSTS)
    fresh = search.search(new, RES, tuple(first.path[idx]), (115, 30, 0), COSTS)
    assert rep.method == "repair" and _valid(new, rep.path)
    assert rep.expanded * 5 < fresh.expanded
