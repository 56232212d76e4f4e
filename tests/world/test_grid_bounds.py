"""The grid covers exactly the world: a partial last cell (size not a whole number of cells)
is occupied, so no plan leaves ``[0, size]``."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.planning.base import plan
from morphomove.planning.validate import validate_plan
from morphomove.world.grid import build_grid, outside_cells
from morphomove.world.scenario import load_scenario


def test_outside_cells_are_the_partial_last_ones() -> None:
    out = outside_cells((134, 3, 2), 0.03, (4.0, 0.09, 0.06))  # 4.0 / 0.03 = 133.3 cells
    assert out[133].all() and not out[:133].any()
    assert not outside_cells((80, 40, 30), 0.05, (4.0, 2.0, 1.5)).any()  # whole cells only


def test_a_grid_of_whole_cells_is_unchanged() -> None:
    g = build_grid((4.0, 2.0, 1.5), 0.05, [])
    assert not np.asarray(g.occupied).any()


@pytest.mark.parametrize("resolution_m", [0.03, 0.07, 0.09])
@pytest.mark.parametrize("objective", ["paper", "energy"])
def test_plans_stay_inside_the_world_at_resolutions_that_do_not_divide_it(
    resolution_m: float, objective: str
) -> None:
    """paper-barrier's wall spans the whole width: the only way round it used to be through
    the partial last row of cells, beyond y = 4 m."""
    sc = load_scenario("paper-barrier").replace(resolution_m=resolution_m)
    p = plan(sc, objective)
    validate_plan(p, sc.grid, sc.start, sc.goal)
    pts = np.concatenate([s.points for s in p.segments])
    assert (pts >= 0).all() and (pts <= np.asarray(sc.spec.world.size_m) + 1e-9).all()
    assert "fly" in p.modes  # the wall has to be flown over
