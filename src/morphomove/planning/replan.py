"""Keep a route while it is free, else plan again: the repair of a planner without a cost.

:func:`keep_or_replan` is the default :meth:`~morphomove.planning.base.Planner.repair`: the
rest of the route is kept while every cell and the box of every move is free on the updated
map (:func:`first_blocked_move`, the no-corner-cutting rule of :mod:`.astar`), otherwise the
planner plans again from the robot's cell (:func:`replan_from_cell`). :class:`RepairResult` is
what a repair did, shared with the local repair of :mod:`.repair`.

Pure numpy: the planner role (:mod:`.base`) imports it without loading a compiled kernel.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError
from morphomove.planning.plan import Plan
from morphomove.world.grid import VoxelGrid

__all__ = [
    "RepairResult",
    "first_blocked_move",
    "keep_or_replan",
    "plan_cells",
    "replan_from_cell",
]

_BOX = np.array([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)][1:], np.int64)
"""The corners of a move's unit box other than its origin, as factors of the move."""


def first_blocked_move(occ: NDArray[np.bool_], path: NDArray[np.int64], start: int) -> int:
    """First index ``m >= start`` of ``path`` that is occupied, or whose move from ``path[m-1]``
    is no neighbour move or spans an occupied cell (the no-corner-cutting rule of
    :mod:`.astar`, which Algorithm 1 uses in 2D and 3D alike); ``-1`` when the rest is free.

    Parameters
    ----------
    occ : (nx, ny, nz) bool array
    path : (N, 3) int array of cells
    start : int
    """
    path = np.asarray(path, dtype=np.int64)
    if occ[tuple(path[start])]:
        return start
    a = path[start:-1]
    d = path[start + 1 :] - a
    jump = np.any(np.abs(d) > 1, axis=1)
    d = np.where(jump[:, None], 0, d)  # a jump is blocked anyway; keep its box in the grid
    corners = a[:, None, :] + _BOX[None, :, :] * d[:, None, :]  # (M, 7, 3)
    blocked = jump | occ[corners[..., 0], corners[..., 1], corners[..., 2]].any(axis=1)
    hit = np.flatnonzero(blocked)
    return start + 1 + int(hit[0]) if len(hit) else -1


def plan_cells(plan_points_m: NDArray[np.float64], resolution_m: float) -> NDArray[np.int64]:
    """The cell route of a plan whose points are cell centres (walk points at z = 0).

    Parameters
    ----------
    plan_points_m : (M, 3) float array [m]
        :attr:`~morphomove.planning.plan.Plan.points` of a grid plan (Algorithm 1's).

    Returns
    -------
    (K, 3) int array, consecutive repeats (touch-and-go junctions) dropped.
    """
    pts = np.asarray(plan_points_m, dtype=float)
    cells = np.floor(pts / resolution_m + 1e-9).astype(np.int64)
    keep = np.ones(len(cells), dtype=bool)
    keep[1:] = np.any(cells[1:] != cells[:-1], axis=1)
    return np.ascontiguousarray(cells[keep])


@dataclass(frozen=True)
class RepairResult:
    """What :func:`repair_path` did.

    Attributes
    ----------
    path : (M, 3) int array
        The new path from the robot's cell to the goal (empty when none exists).
    found : bool
    method : str
        ``"intact"`` (nothing broken), ``"repair"`` (local search + splice) or ``"scratch"``
        (fallback full search).
    expanded : int
        States expanded by the searches.
    time_s : float
        Wall time [s].
    plan : Plan or None
        The new plan of a ``"scratch"`` :func:`keep_or_replan` (None otherwise).
    """

    path: NDArray[np.int64]
    found: bool
    method: str
    expanded: int
    time_s: float
    plan: Plan | None = None


def keep_or_replan(
    grid: VoxelGrid,
    path: NDArray[np.int64],
    position_index: int,
    replan: Callable[[tuple[float, float, float]], Plan],
) -> RepairResult:
    """Keep the rest of a route while it is free on the updated map, else plan again from the
    robot's cell: the repair of a planner without a cost to repair against (module docstring;
    :meth:`morphomove.planning.base.Planner.repair`).

    Parameters
    ----------
    grid : VoxelGrid
        The map as now known.
    path : (N, 3) int array
        The current cell route; the robot stands at ``path[position_index]``.
    position_index : int
    replan : callable
        ``replan(start_m) -> Plan`` plans from ``start_m`` (the robot's cell's point: its
        centre, at z = 0 on the ground) to the goal on ``grid``; raises ``NoPathError`` when
        there is no route.

    Returns
    -------
    RepairResult
        ``method`` ``"intact"`` (every cell and the box of every move of
        ``path[position_index:]`` free, :func:`first_blocked_move`) or ``"scratch"``
        (``plan``: the new plan; ``expanded``: its expansions, 0 when it found no route;
        ``path``: its :attr:`~morphomove.planning.plan.Plan.cells`, or the cells under its
        points).
    """
    t0 = time.perf_counter()
    occ = np.array(grid.occupied, dtype=bool, order="C")  # writable: one kernel type
    path = np.ascontiguousarray(path, dtype=np.int64)
    if first_blocked_move(occ, path, position_index) < 0:
        return RepairResult(
            path[position_index:].copy(), True, "intact", 0, time.perf_counter() - t0
        )
    return replan_from_cell(grid, path[position_index], replan, t0)


def replan_from_cell(
    grid: VoxelGrid,
    cell: NDArray[np.int64] | tuple[int, int, int],
    replan: Callable[[tuple[float, float, float]], Plan],
    t0: float | None = None,
) -> RepairResult:
    """The ``"scratch"`` part of :func:`keep_or_replan`: ``replan`` from ``cell``'s point (its
    centre, at z = 0 on the ground). ``t0``: the ``time.perf_counter()`` the repair began at
    (default: now)."""
    t0 = time.perf_counter() if t0 is None else t0
    here = np.asarray(cell, dtype=np.int64)
    here_m = grid.cell_to_world(here)
    if here[2] == 0:
        here_m[2] = 0.0
    try:
        plan = replan((float(here_m[0]), float(here_m[1]), float(here_m[2])))
    except NoPathError:
        return RepairResult(
            np.zeros((0, 3), dtype=np.int64), False, "scratch", 0, time.perf_counter() - t0
        )
    cells = plan_cells(plan.points, grid.resolution_m) if plan.cells is None else plan.cells
    return RepairResult(
        np.array(cells, dtype=np.int64),
        True,
        "scratch",
        plan.expanded_nodes,
        time.perf_counter() - t0,
        plan,
    )
