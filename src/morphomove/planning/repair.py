"""Incremental repair of a (cell, mode) path when obstacles are revealed.

The paper plans once (Section IV); its authors' later code replans from scratch whenever the map
changes. Here a revealed obstacle is handled by a *local repair*, simpler than D* Lite / LPA*
and measured against a replan from scratch (``benchmarks/bench_modal.py``, cases ``repair`` vs
``replan-scratch``):

1. Find the stretch of the remaining path that the new map breaks: cells now occupied, or moves
   whose unit box (the no-corner-cutting rule of :mod:`.optimal`) now holds an occupied cell.
2. Search with the optimal A* of :mod:`.optimal` from the robot's cell towards a *window end*,
   the old path's cell :data:`REJOIN_WINDOW_M` past the broken stretch, where every intact
   cell of the old path in between is a terminal whose cost on to the window end is known (the
   old path's own). The first terminal popped gives the cheapest splice (exact terminal keys,
   admissible heuristic); the unchanged suffix behind it is kept.

The search is aimed at a nearby cell with a consistent heuristic, so it expands a neighbourhood
of the obstacle instead of everything a replan to a far goal must look at. The repaired path is
valid and optimal among the routes that rejoin the old path within the window, but not
necessarily optimal to the goal (a scratch replan could find a different route altogether):
that is the price of locality. :func:`repair_path` falls back to a full search when no local
route exists.

The paper's own planner has no cost to repair against: Algorithm 1 is a procedure (walk where
possible, fly from the explored ground cell nearest the goal, land as soon as possible), not
the minimum of an objective. :func:`keep_or_replan` (the default
:meth:`~morphomove.planning.base.Planner.repair`) therefore keeps an Algorithm 1 route while it
stays free and otherwise re-runs Algorithm 1 from scratch from the robot's cell on the updated
map, so a ``paper`` mission always follows what Algorithm 1 plans for what the robot knows.
With sampling-based flights (``planner.flight``) the same rule runs on the exact boxes: the
revealed obstacles join the box index and the grid (:func:`with_revealed`), the rest of the
old plan is kept while it is free on them (:func:`route_is_free`, :func:`rest_of_route`), and
otherwise Algorithm 1 runs again with its flight legs planned by the same OMPL planner
(:meth:`morphomove.planning.algorithm1.Algorithm1Planner.repair`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.errors import InvalidPlanError
from morphomove.planning.costs import EdgeCosts, path_move_costs
from morphomove.planning.plan import Plan, Segment
from morphomove.planning.replan import (
    RepairResult,
    first_blocked_move,
    keep_or_replan,
    plan_cells,
    replan_from_cell,
)
from morphomove.planning.validate import validate_plan
from morphomove.world.grid import Box, VoxelGrid, rasterise_boxes
from morphomove.world.spatial import BoxIndex

if TYPE_CHECKING:
    from morphomove.planning.modal import ModalSearch

__all__ = [
    "REJOIN_WINDOW_M",
    "RepairResult",
    "broken_stretch",
    "first_blocked_move",
    "keep_or_replan",
    "plan_cells",
    "repair_path",
    "replan_from_cell",
    "rest_of_route",
    "route_is_free",
    "with_revealed",
]

REJOIN_WINDOW_M = 3.0
"""How far past the broken stretch the repair may rejoin the old path [m] (at least twice the
broken stretch)."""


@numba.njit(cache=True)
def _move_ok(occ: NDArray[np.bool_], a: NDArray[np.int64], b: NDArray[np.int64]) -> bool:
    """Is the graph move ``a -> b`` (cells) allowed on ``occ`` (the rules of :mod:`.optimal`)?"""
    if occ[b[0], b[1], b[2]] or occ[a[0], a[1], a[2]]:
        return False
    di = b[0] - a[0]
    dj = b[1] - a[1]
    dk = b[2] - a[2]
    if abs(di) > 1 or abs(dj) > 1 or abs(dk) > 1:
        return False  # not a graph move (e.g. a robot that drifted off its path)
    if a[2] == 0 and b[2] == 0 and di == 0 and dj == 0:
        return True
    if (a[2] == 0) != (b[2] == 0) and (di != 0 or dj != 0):
        return False  # mode switches are vertical only
    if a[2] == 0 and b[2] == 0:
        if di != 0 and dj != 0:
            return not (occ[a[0] + di, a[1], 0] or occ[a[0], a[1] + dj, 0])
        return True
    if di == 0 and dj == 0 and (a[2] == 0 or b[2] == 0):
        return True  # take-off / landing: both cells free
    for x in range(2):
        if x == 1 and di == 0:
            continue
        for y in range(2):
            if y == 1 and dj == 0:
                continue
            for z in range(2):
                if z == 1 and dk == 0:
                    continue
                if occ[a[0] + x * di, a[1] + y * dj, a[2] + z * dk]:
                    return False
    return True


@numba.njit(cache=True)
def broken_stretch(occ: NDArray[np.bool_], path: NDArray[np.int64], start: int) -> tuple[int, int]:
    """First and last index ``m >= start`` such that ``path[m]`` is occupied or the move into
    it (from ``path[m - 1]``, occupied or not) is not allowed any more; ``(-1, -1)`` when the
    path from ``start`` is intact."""
    first = -1
    last = -1
    n = path.shape[0]
    if occ[path[start, 0], path[start, 1], path[start, 2]]:
        first = start
        last = start
    for m in range(start + 1, n):
        if not _move_ok(occ, path[m - 1], path[m]):
            if first < 0:
                first = m
            last = m
    return first, last


def repair_path(
    search: ModalSearch,
    occupied: NDArray[np.bool_],
    resolution_m: float,
    path: NDArray[np.int64],
    position_index: int,
    costs: EdgeCosts,
) -> RepairResult:
    """Repair ``path[position_index:]`` on the updated map ``occupied`` (module docstring).

    Parameters
    ----------
    search : ModalSearch
        Reused work arrays (shape of ``occupied``).
    occupied : (nx, ny, nz) bool array
        The map as now known.
    path : (N, 3) int array
        The current path; the robot stands at ``path[position_index]``.
    costs : EdgeCosts
        The objective.
    """
    t0 = time.perf_counter()
    occ = np.ascontiguousarray(occupied)
    path = np.ascontiguousarray(path, dtype=np.int64)
    here = tuple(int(v) for v in path[position_index])
    goal = tuple(int(v) for v in path[-1])
    first, last = broken_stretch(occ, path, position_index)
    if first < 0:
        return RepairResult(
            path[position_index:].copy(), True, "intact", 0, time.perf_counter() - t0
        )
    # splice candidates: the intact suffix from the broken stretch on, up to a window end
    c0 = last if not occ[tuple(path[last])] else last + 1
    expanded = 0
    if c0 < len(path):
        window = max(round(REJOIN_WINDOW_M / resolution_m), 2 * (last - first + 1))
        end = min(len(path) - 1, c0 + window)
        cand = path[c0 : end + 1]
        step = path_move_costs(cand, resolution_m, costs)
        to_go = np.concatenate([np.cumsum(step[::-1])[::-1], [0.0]])
        target = tuple(int(v) for v in path[end])
        local = search.search(occ, resolution_m, here, target, costs, cand, to_go)  # type: ignore[arg-type]
        expanded += local.expanded
        if local.found:
            last_cell = local.path[-1]
            q = c0 + int(np.flatnonzero((cand == last_cell).all(axis=1))[0])
            new = np.concatenate([local.path, path[q + 1 :]], axis=0)
            return RepairResult(new, True, "repair", expanded, time.perf_counter() - t0)
    full = search.search(occ, resolution_m, here, goal, costs)  # type: ignore[arg-type]
    expanded += full.expanded
    return RepairResult(full.path, full.found, "scratch", expanded, time.perf_counter() - t0)


def with_revealed(
    grid: VoxelGrid, index: BoxIndex, revealed: Sequence[Box]
) -> tuple[VoxelGrid, BoxIndex]:
    """The map and the box index of a sampling-based plan with the ``revealed`` boxes added.

    Parameters
    ----------
    grid : VoxelGrid
        The map as known (full grid or ground layer alone), obstacles already inflated.
    index : BoxIndex
        The boxes known when the plan was made, grown by the planning inflation.
    revealed : sequence of Box
        Obstacles revealed since, already grown by the planning inflation (as ``index``'s).

    Returns
    -------
    (VoxelGrid, BoxIndex)
        ``grid`` with the revealed boxes rasterised onto it (the occupancy rule of
        :func:`~morphomove.world.grid.rasterise_boxes`, on each of its layers) and the index
        of all the boxes, same column size; both unchanged when nothing is revealed.
    """
    if not revealed:
        return grid, index
    occ = grid.occupied | rasterise_boxes(grid.shape, grid.resolution_m, revealed, 0.0)
    occ.setflags(write=False)
    boxes = [*index.boxes(), *revealed]
    return (
        VoxelGrid(occ, grid.resolution_m, grid.size_m),
        BoxIndex.build(boxes, 0.0, index.bucket_m),
    )


def route_is_free(plan: Plan, grid: VoxelGrid, index: BoxIndex) -> bool:
    """Is every segment of ``plan`` still free on the updated map: walks on ``grid``'s ground
    layer, flights exactly against ``index`` (the checks of
    :func:`~morphomove.planning.validate.validate_plan` from the plan's own ends)."""
    first = plan.segments[0].points[0]
    last = plan.segments[-1].points[-1]
    try:
        validate_plan(plan, grid, first, last, index=index)
    except InvalidPlanError:
        return False
    return True


def rest_of_route(plan: Plan, position_m: Sequence[float]) -> Plan:
    """The part of ``plan`` after the point of its polyline nearest to ``position_m`` (the
    first such one), beginning there: what a robot at ``position_m`` still has to follow.
    Segments before it are dropped; the segment it lies on starts at the projected point."""
    p = np.asarray(position_m, dtype=float)
    best = (np.inf, 0, 0, p)
    for n, seg in enumerate(plan.segments):
        pts = seg.points
        if len(pts) == 1:
            d = float(np.linalg.norm(pts[0] - p))
            if d < best[0]:
                best = (d, n, 0, pts[0])
            continue
        a, b = pts[:-1], pts[1:]
        ab = b - a
        den = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / den, 0.0, 1.0)
        q = a + t[:, None] * ab
        dist = np.linalg.norm(q - p, axis=1)
        k = int(np.argmin(dist))
        if dist[k] < best[0] - 1e-12:
            best = (float(dist[k]), n, k, q[k])
    _, n, k, q = best
    seg = plan.segments[n]
    tail = seg.points[k + 1 :]
    head = np.vstack([q[None, :], tail]) if len(tail) else np.vstack([q, q])
    if len(tail) and np.allclose(head[0], head[1]):
        head = head[1:] if len(head) > 2 else head
    segments = (Segment(seg.mode, head), *plan.segments[n + 1 :])
    return replace(plan, segments=segments, cells=None)
