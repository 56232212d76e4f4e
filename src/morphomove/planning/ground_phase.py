"""The ground phase of the paper's Algorithm 1 (lines 1-18), shared by both of its variants.

From the robot's ground cell: a 2D A* (8-connected, no corner cutting) to the goal's ground
cell; when there is no walk, the explored ground cell nearest (Euclidean, the paper's ``dist``)
to the goal is the take-off point, and a second 2D A* the walk there. Used by the voxel-grid
planner (:func:`~.algorithm1.plan_bimodal_grid`) and the one with sampled flights
(:func:`~.sampled.plan_bimodal_sampled`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from morphomove.planning.astar import astar_2d

__all__ = ["Cell", "GroundRound", "ground_components", "ground_phase", "nearest_to"]

Cell = tuple[int, int, int]


def ground_components(ground_free: NDArray[np.bool_]) -> NDArray[np.int32]:
    """``(nx, ny)`` int array: 4-connected component label of each free ground cell, 0 if not."""
    labels, _ = ndimage.label(ground_free)
    return np.asarray(labels, dtype=np.int32)


def nearest_to(mask: NDArray[np.bool_], goal: Cell) -> tuple[int, int]:
    """The cell of the 2D ``mask`` nearest (Euclidean, in cells) to ``goal``; first in C order."""
    ii, jj = np.nonzero(mask)
    d2 = (ii - goal[0]) ** 2 + (jj - goal[1]) ** 2 + goal[2] ** 2
    n = int(np.argmin(d2))
    return int(ii[n]), int(jj[n])


@dataclass(frozen=True, eq=False)
class GroundRound:
    """One ground phase of Algorithm 1: the walks (2D cell paths, in order), the take-off cell
    (the goal's ground cell when it was reached), the expansions, and whether the walk reached
    the goal's ground cell."""

    walks: list[NDArray[np.int64]]
    takeoff: tuple[int, int]
    expanded: int
    reached: bool


def ground_phase(
    ground: NDArray[np.bool_],
    labels: NDArray[np.int32],
    here: tuple[int, int],
    goal: Cell,
    res: float,
) -> GroundRound:
    """Algorithm 1's ground phase from ground cell ``here`` (lines 1-18): a 2D A* to the goal's
    ground cell; when it fails, the explored cell nearest the goal (of the closed set, or of the
    region when the goal's cell is not walkable) and the walk there."""
    g2 = (goal[0], goal[1])
    expanded = 0
    if ground[g2]:
        r2 = astar_2d(ground, here, g2, 8, res)
        expanded += r2.expanded
        if r2.found:
            return GroundRound([r2.path], g2, expanded, True)
        takeoff = nearest_to(r2.closed, goal)  # lines 11-18
    else:
        takeoff = nearest_to(labels == labels[here], goal)
    walks = []
    if takeoff != here:
        r2 = astar_2d(ground, here, takeoff, 8, res)
        expanded += r2.expanded
        walks.append(r2.path)
    return GroundRound(walks, takeoff, expanded, False)
