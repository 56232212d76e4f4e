"""The move tables of the grid searches: directions, flat offsets, step lengths, boxes.

One table per connectivity and grid shape (:func:`moves`), shared by the A* kernels of
:mod:`.astar` and the optimal (cell, mode) search of :mod:`.modal`: the directions in a fixed
order (lexicographic over ``(dx, dy, dz)``), so both searches visit neighbours alike, and each
move's corner-cutting box as a mask over the direction bits of
:func:`~.astar_kernels.neighbour_bits`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

__all__ = ["H_DIAGONAL", "H_MANHATTAN", "Moves", "moves"]

H_MANHATTAN = 0
"""Heuristic kind of the face connectivities (4, 6): the Manhattan distance."""
H_DIAGONAL = 1
"""Heuristic kind of the full connectivities (8, 26): the exact diagonal distance."""


@dataclass(frozen=True, eq=False)
class Moves:
    """Per-direction tables for one connectivity on one grid shape."""

    ddx: NDArray[np.int64]
    ddy: NDArray[np.int64]
    ddz: NDArray[np.int64]
    dflat: NDArray[np.int64]
    unit_cost: NDArray[np.float64]  # step length in cells
    boxmask: NDArray[np.int64]  # (M,) bit j set: direction j's cell is in direction i's box
    kind: int


@cache
def moves(dim: int, connectivity: int, ny: int, nz: int) -> Moves:
    """The move table of a ``connectivity`` (8 or 4 in ``dim = 2``, 26 or 6 in 3D) on a grid of
    ``(., ny, nz)`` cells: directions in a fixed order (lexicographic over (dx, dy, dz)), their
    flat offsets, step lengths [cells], corner-cutting boxes (as masks over the directions'
    bits, :func:`~.astar_kernels.neighbour_bits`) and heuristic kind."""
    full = {2: 8, 3: 26}[dim]
    deltas = []
    for d in itertools.product((-1, 0, 1), repeat=dim):
        n = sum(abs(c) for c in d)
        if n == 0 or (connectivity != full and n > 1):
            continue
        deltas.append(tuple(d) + (0,) * (3 - dim))
    m = len(deltas)
    ddx = np.array([d[0] for d in deltas], np.int64)
    ddy = np.array([d[1] for d in deltas], np.int64)
    ddz = np.array([d[2] for d in deltas], np.int64)
    dflat = (ddx * ny + ddy) * nz + ddz
    unit = np.array([math.sqrt(sum(abs(c) for c in d)) for d in deltas], np.float64)
    # box of direction d: every cell (a*dx, b*dy, c*dz), a, b, c in {0, 1}, except the origin;
    # each of them is itself a neighbour direction, so the box is a bit mask over directions
    index = {d: i for i, d in enumerate(deltas)}
    boxmask = np.zeros(m, np.int64)
    for i, d in enumerate(deltas):
        for a, b, c in itertools.product((0, 1), repeat=3):
            cell = (a * d[0], b * d[1], c * d[2])
            if cell != (0, 0, 0):
                boxmask[i] |= 1 << index[cell]
    kind = H_DIAGONAL if connectivity == full else H_MANHATTAN
    return Moves(ddx, ddy, ddz, dflat, unit, boxmask, kind)
