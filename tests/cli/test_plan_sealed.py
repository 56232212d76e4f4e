"""A sampling flight planner does not spend its budget on a start the obstacles seal off: the
voxel-grid reachability test answers "no path" (exit 3) before any sampling."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.cli import main
from morphomove.planning.flight.reach import covered_cells, sealed_off
from morphomove.world.spatial import BoxIndex

PEN = [  # four walls from the floor to the ceiling around (1.35, 1.35)
    ((0.5, 0.5, 0.0), (2.2, 0.6, 3.0)),
    ((0.5, 2.1, 0.0), (2.2, 2.2, 3.0)),
    ((0.5, 0.5, 0.0), (0.6, 2.2, 3.0)),
    ((2.1, 0.5, 0.0), (2.2, 2.2, 3.0)),
]
SIZE = (6.0, 6.0, 3.0)
START = np.array([1.35, 1.35, 0.05])
LANDABLE = np.ones((60, 60), dtype=bool)
LANDABLE[5:23, 5:23] = False  # the goal's side: outside the pen (0.1 m cells)


def _sealed(boxes, goal=(5.0, 5.0, 0.0), res=0.1):
    return sealed_off(BoxIndex.build(boxes), SIZE, res, START, np.array(goal), LANDABLE)


def test_a_pen_walled_to_the_ceiling_is_sealed_and_a_lower_one_is_not():
    assert _sealed(PEN)
    assert _sealed(PEN, goal=(5.0, 5.0, 1.0))  # a goal in the air, outside the pen
    assert not _sealed(PEN, goal=(1.0, 1.0, 1.0))  # inside the pen
    low = [(lo, (hi[0], hi[1], 2.9)) for lo, hi in PEN]  # 10 cm under the ceiling
    assert not _sealed(low)
    gap = [*PEN[:3], ((2.1, 0.5, 0.0), (2.2, 2.0, 3.0))]  # a 10 cm slot in one wall
    assert not _sealed(gap)


def test_only_cells_wholly_inside_one_box_count_as_blocked():
    thin = [((1.02, 0.0, 0.0), (1.08, 6.0, 3.0))]  # a wall thinner than a cell: never sealed
    assert not covered_cells(BoxIndex.build(thin), SIZE, 0.1).any()
    assert not _sealed([*PEN[:3], ((2.12, 0.5, 0.0), (2.18, 2.2, 3.0))])
    on_cells = covered_cells(BoxIndex.build([((1.0, 0.0, 0.0), (1.2, 6.0, 3.0))]), SIZE, 0.1)
    assert on_cells[10:12].all() and on_cells.sum() == 2 * 60 * 30


@pytest.mark.slow
def test_a_sealed_pen_with_a_ten_minute_rrt_star_budget_is_exit_3(tmp_path, capsys):
    pytest.importorskip("ompl")
    walls = "\n".join(f"    - box: {{min: {list(lo)}, max: {list(hi)}}}" for lo, hi in PEN)
    path = tmp_path / "pen.yaml"
    path.write_text(
        f"world:\n  size_m: [6.0, 6.0, 3.0]\n  resolution_m: 0.05\n  obstacles:\n{walls}\n"
        "start: [1.35, 1.35, 0.0]\ngoal: [5.0, 5.0, 0.0]\n"
        "planner: {inflation_m: 0.0, flight: rrtstar, flight_time_s: 600}\n"
    )
    assert main(["plan", str(path)]) == 3
    err = capsys.readouterr().err
    assert "seal the start off" in err and "Traceback" not in err
