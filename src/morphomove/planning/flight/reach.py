"""A cheap reachability test before a sampling planner runs: is the goal sealed off?

A sampling planner (RRT*, BIT*) cannot prove that no path exists; given a start in a pen walled
in to the ceiling it spends its whole budget (``planner.flight_time_s``) in silence.
:func:`sealed_off` answers first, on a voxel grid of the leg's cell edge, and only when the
answer is certain: a cell counts as blocked only when one grown obstacle covers the whole of
it (its part inside the world), every other cell is free, and cells touching by a face, an
edge or a corner are neighbours (26-connectivity). The free cells so taken hold every point a
flight could pass through, so when no free component holds both the start and the goal (or,
for a goal on the ground, any cell over a landable ground cell) no flight path exists at all.
When there might be one the answer is "not sealed", and the planner decides.

Cost: one pass over the obstacles and one labelling of the grid (:func:`scipy.ndimage.label`),
milliseconds for a room; a grid of more than :data:`MAX_REACH_CELLS` cells is not tested.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from morphomove.world.spatial import BoxIndex

MAX_REACH_CELLS = 20_000_000
"""Largest grid :func:`sealed_off` labels (a few tens of MB of labels); beyond it the test is
skipped and the planner decides."""

_EPS = 1e-9
"""Relative tolerance of a box edge on a cell edge [cells]."""


def covered_cells(
    index: BoxIndex, size_m: tuple[float, float, float], resolution_m: float
) -> NDArray[np.bool_]:
    """``(nx, ny, nz)`` bool array, ``n = ceil(size / resolution)``: the cells whose part
    inside the world ``[0, size]`` lies wholly inside one of the grown boxes of ``index``."""
    size = np.asarray(size_m, dtype=float)
    n = np.maximum(1, np.ceil(size / resolution_m - _EPS)).astype(np.int64)
    blocked = np.zeros(tuple(int(v) for v in n), dtype=bool)
    if index.n_boxes == 0:
        return blocked
    lo, hi = index.lo / resolution_m, index.hi / resolution_m
    top = size / resolution_m
    start = np.clip(np.ceil(lo - _EPS), 0, n).astype(np.int64)
    # cell i spans [i, min(i + 1, top)] in cells: covered when that end is <= hi
    stop = np.where(hi >= top - _EPS, n, np.floor(hi + _EPS))
    stop = np.clip(stop, 0, n).astype(np.int64)
    for x0, y0, z0, x1, y1, z1 in np.hstack([start, stop]).tolist():
        if x0 < x1 and y0 < y1 and z0 < z1:
            blocked[x0:x1, y0:y1, z0:z1] = True
    return blocked


def sealed_off(
    index: BoxIndex,
    size_m: tuple[float, float, float],
    resolution_m: float,
    start_m: NDArray[np.float64],
    goal_m: NDArray[np.float64],
    landable: NDArray[np.bool_],
) -> bool:
    """Whether no flight from ``start_m`` can reach ``goal_m`` (a goal with ``z > 0``) or land
    on a ``landable`` ground cell (otherwise), for certain (module docstring); False when it
    cannot tell (a start or goal outside the grid or in a blocked cell, a grid too large) and
    when no ground cell is landable at all (the planner's own error names that)."""
    size = tuple(float(v) for v in size_m)
    shape = np.maximum(1, np.ceil(np.asarray(size) / resolution_m - _EPS)).astype(np.int64)
    if int(np.prod(shape)) > MAX_REACH_CELLS:
        return False
    free = ~covered_cells(index, (size[0], size[1], size[2]), resolution_m)
    labels, _ = ndimage.label(free, structure=np.ones((3, 3, 3), dtype=bool))
    start_label = _label_at(labels, start_m, resolution_m)
    if start_label == 0:
        return False
    goal = np.asarray(goal_m, dtype=float)
    if goal[2] > 0.0:
        goal_label = _label_at(labels, goal, resolution_m)
        return goal_label != 0 and goal_label != start_label
    cols = np.asarray(landable, dtype=bool)
    if not cols.any():
        return False  # nowhere to land at all: the landing's own error says so
    nx, ny = min(cols.shape[0], labels.shape[0]), min(cols.shape[1], labels.shape[1])
    over = labels[:nx, :ny, :][cols[:nx, :ny]]
    return not bool((over == start_label).any())


def _label_at(labels: NDArray[np.int32], point_m: NDArray[np.float64], res: float) -> int:
    """The label of the cell holding ``point_m``, 0 outside the grid."""
    cell = np.floor(np.asarray(point_m, dtype=float) / res).astype(np.int64)
    cell = np.minimum(cell, np.asarray(labels.shape) - 1)  # a point on the far face
    if (cell < 0).any():
        return 0
    return int(labels[tuple(cell)])
