"""The voxel occupancy grid built from a scenario's boxes (scenario contract).

Cell ``(i, j, k)`` has its centre at ``(i + 0.5, j + 0.5, k + 0.5) * resolution_m``. A cell is
occupied when its centre lies inside (boundary included) an obstacle box grown by
``inflation_m`` on every side. The ground layer is ``k = 0``: a ground cell is walkable when it
is free; flight moves through free cells with ``k >= 1``.

The number of cells along an axis is ``ceil(size / resolution)`` (with a 1e-9 tolerance, so
8.0 / 0.1 gives 80 cells, not 81): the last cell may stick out of the world by less than a cell.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import GridTooLargeError

_EPS = 1e-9

Box = tuple[tuple[float, float, float], tuple[float, float, float]]
"""An axis-aligned box ``((xmin, ymin, zmin), (xmax, ymax, zmax))`` [m]."""


def grid_shape(size_m: tuple[float, float, float], resolution_m: float) -> tuple[int, int, int]:
    """Cells per axis, ``ceil(size / resolution)`` with a small tolerance."""
    nx, ny, nz = (max(1, math.ceil(s / resolution_m - _EPS)) for s in size_m)
    return nx, ny, nz


@dataclass(frozen=True, eq=False)
class VoxelGrid:
    """Occupancy of the world in cubic cells.

    Attributes
    ----------
    occupied : (nx, ny, nz) bool array
        True where a (possibly inflated) obstacle covers the cell centre. Read-only.
    resolution_m : float
        Edge length of a cell [m].
    size_m : (3,) tuple
        The world's extent [m].
    """

    occupied: NDArray[np.bool_]
    resolution_m: float
    size_m: tuple[float, float, float]

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``."""
        nx, ny, nz = self.occupied.shape
        return int(nx), int(ny), int(nz)

    @property
    def free(self) -> NDArray[np.bool_]:
        """``(nx, ny, nz)`` bool array: True where the cell is free."""
        return ~self.occupied

    @property
    def ground_free(self) -> NDArray[np.bool_]:
        """``(nx, ny)`` bool array: walkable ground cells (layer ``k = 0`` free)."""
        return ~self.occupied[:, :, 0]

    def world_to_cell(self, point_m: Iterable[float]) -> tuple[int, int, int]:
        """The cell containing ``point_m`` (points on the far boundary go to the last cell)."""
        p = np.asarray(tuple(point_m), dtype=float)
        idx = np.floor(p / self.resolution_m + _EPS).astype(int)
        idx = np.clip(idx, 0, np.asarray(self.shape) - 1)
        return int(idx[0]), int(idx[1]), int(idx[2])

    def cell_to_world(self, cells: NDArray[np.integer] | Iterable[int]) -> NDArray[np.float64]:
        """Centres of cells: ``(..., 3)`` int array -> ``(..., 3)`` float array [m]."""
        c = np.asarray(cells, dtype=float)
        return (c + 0.5) * self.resolution_m

    def contains(self, point_m: Iterable[float]) -> bool:
        """True when the point lies inside the world ``[0, size]`` on every axis."""
        p = tuple(point_m)
        return all(0.0 <= v <= s for v, s in zip(p, self.size_m, strict=True))


def build_grid(
    size_m: tuple[float, float, float],
    resolution_m: float,
    boxes: Iterable[Box],
    inflation_m: float = 0.0,
    max_cells: int = 50_000_000,
) -> VoxelGrid:
    """Rasterise axis-aligned boxes onto the voxel grid (scenario contract).

    Raises
    ------
    GridTooLargeError
        When the grid would hold more than ``max_cells`` cells; nothing is allocated.
    """
    shape = grid_shape(size_m, resolution_m)
    n_cells = shape[0] * shape[1] * shape[2]
    if n_cells > max_cells:
        raise GridTooLargeError(
            f"the grid would have {shape[0]} x {shape[1]} x {shape[2]} = {n_cells:,} cells, more "
            f"than the limit of {max_cells:,}; use a coarser resolution or raise world.max_cells",
            "world.resolution_m",
        )
    occupied = rasterise_boxes(shape, resolution_m, boxes, inflation_m)
    occupied |= outside_cells(shape, resolution_m, size_m)
    occupied.setflags(write=False)
    return VoxelGrid(occupied=occupied, resolution_m=resolution_m, size_m=tuple(size_m))  # type: ignore[arg-type]


def outside_cells(
    shape: tuple[int, int, int], resolution_m: float, size_m: tuple[float, float, float]
) -> NDArray[np.bool_]:
    """``(nx, ny, nz)`` bool array: the cells whose centre lies outside the world ``[0, size]``.

    A size that is not a whole number of cells leaves a partial last cell on that axis
    (``ceil(size / resolution)`` cells); its centre lies beyond the world's edge, so a route
    through it would leave the world. :func:`build_grid` marks such cells occupied, so the
    grid's free cells are exactly those whose centre lies in the world.
    """
    out = np.zeros(shape, dtype=bool)
    for axis, (n, size) in enumerate(zip(shape, size_m, strict=True)):
        centres = (np.arange(n) + 0.5) * resolution_m
        beyond = centres > size + _EPS * resolution_m
        if beyond.any():
            index: list[slice | NDArray[np.bool_]] = [slice(None)] * 3
            index[axis] = beyond
            out[tuple(index)] = True
    return out


def rasterise_boxes(
    shape: tuple[int, int, int],
    resolution_m: float,
    boxes: Iterable[Box],
    inflation_m: float = 0.0,
) -> NDArray[np.bool_]:
    """``(nx, ny, nz)`` bool array: cells whose centre lies inside (boundary included) a box
    grown by ``inflation_m`` on every side — the scenario contract's occupancy rule, used by
    :func:`build_grid` and by replanning when hidden boxes are revealed."""
    occupied = np.zeros(shape, dtype=bool)
    res = resolution_m
    for lo, hi in boxes:
        # Cell i is covered when lo - infl <= (i + 0.5) res <= hi + infl.
        start = [max(0, math.ceil((a - inflation_m) / res - 0.5 - _EPS)) for a in lo]
        stop = [
            min(n, math.floor((b + inflation_m) / res - 0.5 + _EPS) + 1)
            for b, n in zip(hi, shape, strict=True)
        ]
        if all(s < e for s, e in zip(start, stop, strict=True)):
            occupied[start[0] : stop[0], start[1] : stop[1], start[2] : stop[2]] = True
    return occupied
