"""A* on 2D and 3D occupancy grids, compiled with numba.

The paper's planner (Algorithm 1, lines 5 and 18: "Perform A* search for 2D / 3D") runs A* on
the ground grid and in the voxel volume. This module holds those searches as two numba kernels
over flat cell indices (one for the diagonal connectivities with their irrational step costs,
one for the unit-cost face connectivities) plus two thin typed wrappers, :func:`astar_2d` and
:func:`astar_3d`. Both kernels serve 2D as a grid of depth 1.

Graph
-----
A cell is a node when it is free. Moves go to the 8 (2D) or 26 (3D) neighbours with the
Euclidean step costs 1, sqrt2 (and sqrt3 in 3D), or to the 4 / 6 face neighbours with unit
cost, all times ``resolution_m``. **No corner cutting**: a diagonal move is allowed only when
every cell of the box spanned by the two cells is free (2D: both orthogonal neighbours; 3D: all
cells of the 2x2 or 2x2x2 box), so a path never squeezes between two obstacles that touch at an
edge or a corner.

Heuristics (admissible and consistent, times ``resolution_m``)
--------------------------------------------------------------
* 8-connected 2D: octile distance ``sqrt2*d_min + (d_max - d_min)``;
* 26-connected 3D: the exact 26-connected distance
  ``sqrt3*d_min + sqrt2*(d_mid - d_min) + (d_max - d_mid)`` (the octile distance when one
  difference is zero, so the 2D case is the same formula);
* 4- / 6-connected: Manhattan distance.

Tie-breaking (deterministic: same input, same path, every time)
---------------------------------------------------------------
Both kernels pop the smallest ``f = g + h`` first and, among equal ``f``, prefer the node
**deeper along its path** (larger g), so the search runs at the goal instead of flooding the
band of equally good cells; next they prefer the **smaller cross-track deviation** ``c``, the
L1 norm of the cross product ``(cell - goal) x (start - goal)`` (in 2D ``|ex*ty - ey*tx|``),
which keeps the search near the straight start-goal line instead of hugging one axis into dead
ends; last the **smaller flat index** (C order). An equally good path to an open cell never
replaces its parent (only a strictly smaller g).

* 8-/26-connected (:func:`~.astar_kernels.search_heap`): exactly the key
  ``(f, -g, c, flat_index)``. ``c`` and the index are packed into one key
  ``c * n_cells + index``, stored exactly as a float64 below 2**53 (``c`` is dropped, leaving
  the index alone, on grids so large that it would not fit).
* 4-/6-connected (:func:`~.astar_kernels.search_unit`): a face move changes the Manhattan
  heuristic by exactly one cell, so a child's f is its parent's f or f + 2 cells and the open
  list is two stacks, the current f level and the next one (O(1) push and pop, no heap).
  Within a level the order is last in, first out, and the children of one expansion that stay
  on the level are pushed so that the one with the smallest ``(c, flat_index)`` is popped
  first. The last entries pushed are the children of the last expanded node, one step deeper
  than it, so this is the same larger-g preference made depth-first.

Implementation notes
--------------------
The kernels are in :mod:`.astar_kernels`, over the grid helpers they share with the optimal
search (the flat-index cell, the free-neighbour bits, the cross-track distance) and the heaps
and path trace of :mod:`.heap`. No Python runs per node. The 8-/26-connected open list is an
indexed 4-ary min-heap of ``(f, g, key, cell)`` entries interleaved in one float64 array (a
node's four children share two cache lines); ``pos`` (int32 per cell) holds each open cell's
slot, so a better path to an open cell decreases its key in place instead of pushing a second
copy. ``parent`` (int32, flat index + 1) and ``closed`` are flat arrays over the grid allocated
with ``np.zeros`` (calloc: pages the search never touches cost nothing); ``g`` is valid only
where ``parent != 0`` so it needs no initialisation. Per expansion the free state of the
neighbours (out of the grid counts as blocked) is gathered into one bit mask, and each
direction's corner-cutting box is a precomputed mask over those bits, so the free mask needs no
padding copy and a diagonal's box costs one AND; interior cells skip the bounds checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ScenarioError
from morphomove.planning.astar_kernels import search_heap, search_unit
from morphomove.planning.heap import trace
from morphomove.planning.moves import H_MANHATTAN, Moves, moves

__all__ = ["SearchResult", "astar_2d", "astar_3d"]

_SQRT2 = math.sqrt(2.0)
_SQRT3 = math.sqrt(3.0)
_MAX_CELLS = 2**31 - 2  # parent indices are stored as int32 (+1)


@dataclass(frozen=True, eq=False)
class SearchResult:
    """The outcome of one A* search.

    Attributes
    ----------
    found : bool
        True when the goal (or, with a ``stop`` mask, a stop cell) was reached.
    path : (K, D) int64 array
        Cells from the start to the reached cell, D = 2 or 3; ``(0, D)`` when not found.
    cost : float
        Path cost [m] (sum of the step lengths times ``resolution_m``); ``inf`` when not found.
    expanded : int
        Nodes expanded (popped from the open list and closed), the reached cell included.
    closed : grid-shaped bool array
        True on the closed (expanded) cells.
    """

    found: bool
    path: NDArray[np.int64]
    cost: float
    expanded: int
    closed: NDArray[np.bool_]


def _check_cell(name: str, cell: tuple[int, ...], free: NDArray[np.bool_]) -> tuple[int, ...]:
    c = tuple(int(v) for v in cell)
    if len(c) != free.ndim:
        raise ScenarioError(f"expected {free.ndim} indices, got {cell!r}", key=name)
    if any(v < 0 or v >= n for v, n in zip(c, free.shape, strict=True)):
        bounds = ", ".join(f"0..{n - 1}" for n in free.shape)
        raise ScenarioError(f"cell {c} is outside the grid (indices {bounds})", key=name)
    if not free[c]:
        raise ScenarioError(f"cell {c} is not free (inside an obstacle)", key=name)
    return c


def _check_search(
    free: NDArray[np.bool_],
    dim: int,
    connectivity: int,
    allowed: tuple[int, int],
    resolution_m: float,
) -> None:
    """The grid's dimension and size, the connectivity and the resolution of a search."""
    if free.ndim != dim:
        raise ScenarioError(f"expected a {dim}D grid, got shape {free.shape}", key="free")
    if connectivity not in allowed:
        raise ScenarioError(
            f"must be {allowed[0]} or {allowed[1]}, got {connectivity!r}", key="connectivity"
        )
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ScenarioError(f"must be a positive number, got {resolution_m!r}", key="resolution_m")
    if free.size > _MAX_CELLS:
        raise ScenarioError(f"grid of {free.size} cells is too large for A*", key="free")


def _stop_mask(
    stop: NDArray[np.bool_] | None, shape: tuple[int, ...]
) -> tuple[NDArray[np.bool_], bool]:
    """The flat ``stop`` mask for the kernels and whether to use it (a dummy when None)."""
    if stop is None:
        return np.zeros(1, np.bool_), False
    stop_arr = np.ascontiguousarray(stop, dtype=np.bool_)
    if stop_arr.shape != shape:
        raise ScenarioError(f"shape {stop_arr.shape} differs from the grid's {shape}", key="stop")
    return stop_arr.reshape(-1), True


def _dispatch(
    free: NDArray[np.bool_],
    shape3: tuple[int, int, int],
    start_i: int,
    goal_i: int,
    mv: Moves,
    res: float,
    stop: tuple[NDArray[np.bool_], bool],
    out: tuple[NDArray[np.int32], NDArray[np.float64], NDArray[np.bool_]],
) -> tuple[int, int, float]:
    """Run the kernel of ``mv``'s connectivity from flat cell ``start_i`` to ``goal_i`` on the
    checked grid (viewed as ``shape3``), filling ``out = (parent, g, closed)``.

    Returns ``(reached flat index or -1, expanded nodes, scale from the kernel's g to metres)``.
    """
    nx, ny, nz = shape3
    stop_flat, use_stop = stop
    parent, g, closed = out
    n = free.size
    # the cross-track tie-break key must fit an int64 next to the flat index
    use_tb = (6 * max(shape3) ** 2 + 1) * n < 2**53
    if mv.kind == H_MANHATTAN:
        reached, expanded = search_unit(
            free.reshape(-1),
            nx,
            ny,
            nz,
            start_i,
            goal_i,
            mv.ddx,
            mv.ddy,
            mv.ddz,
            mv.dflat,
            stop_flat,
            use_stop,
            use_tb,
            parent,
            g,
            closed,
        )
        return reached, expanded, res  # that kernel counts steps
    reached, expanded = search_heap(
        free.reshape(-1),
        nx,
        ny,
        nz,
        start_i,
        goal_i,
        mv.ddx,
        mv.ddy,
        mv.ddz,
        mv.dflat,
        mv.unit_cost * res,
        mv.boxmask,
        mv.kind,
        res,
        stop_flat,
        use_stop,
        use_tb,
        parent,
        g,
        closed,
        np.zeros(n, np.int32),
    )
    return reached, expanded, 1.0


def _run(
    free: NDArray[np.bool_],
    start: tuple[int, ...],
    goal: tuple[int, ...],
    connectivity: int,
    allowed: tuple[int, int],
    resolution_m: float,
    stop: NDArray[np.bool_] | None,
) -> SearchResult:
    """Check the inputs, run the kernel of the connectivity (:func:`_dispatch`), trace the
    path."""
    dim = 2 if allowed == (4, 8) else 3
    free = np.ascontiguousarray(free, dtype=np.bool_)
    _check_search(free, dim, connectivity, allowed, resolution_m)
    s = _check_cell("start", start, free)
    t = _check_cell("goal", goal, free)
    shape3 = free.shape + (1,) * (3 - dim)
    nx, ny, nz = (int(n) for n in shape3)
    stop_mask = _stop_mask(stop, free.shape)

    s3 = s + (0,) * (3 - dim)
    t3 = t + (0,) * (3 - dim)
    start_i = (s3[0] * ny + s3[1]) * nz + s3[2]
    goal_i = (t3[0] * ny + t3[1]) * nz + t3[2]
    n = free.size
    parent = np.zeros(n, np.int32)
    g = np.empty(n, np.float64)
    closed = np.zeros(n, np.bool_)
    reached, expanded, g_scale = _dispatch(
        free,
        (nx, ny, nz),
        start_i,
        goal_i,
        moves(dim, connectivity, ny, nz),
        float(resolution_m),
        stop_mask,
        (parent, g, closed),
    )
    closed_grid = closed.reshape(free.shape)
    if reached < 0:
        return SearchResult(
            found=False,
            path=np.zeros((0, dim), np.int64),
            cost=math.inf,
            expanded=int(expanded),
            closed=closed_grid,
        )
    flat = trace(parent, reached)
    path = np.stack(np.unravel_index(flat, (nx, ny, nz)), axis=1).astype(np.int64)[:, :dim]
    return SearchResult(
        found=True,
        path=np.ascontiguousarray(path),
        cost=float(g[reached]) * g_scale,
        expanded=int(expanded),
        closed=closed_grid,
    )


def astar_2d(
    free: NDArray[np.bool_],
    start: tuple[int, int],
    goal: tuple[int, int],
    connectivity: int = 8,
    resolution_m: float = 1.0,
) -> SearchResult:
    """A* on a 2D grid (the paper's ground search, Algorithm 1 line 5).

    Parameters
    ----------
    free : (nx, ny) bool array
        True where the cell is traversable.
    start, goal : (i, j)
        Cells; both must be inside the grid and free.
    connectivity : {8, 4}
        8: octile moves with costs 1 and sqrt2, no corner cutting, octile heuristic;
        4: unit-cost face moves, Manhattan heuristic.
    resolution_m : float
        Cell edge length [m]; costs are in metres.

    Returns
    -------
    SearchResult
        ``path`` is ``(K, 2)``. Ties are broken deterministically (module docstring).

    Raises
    ------
    ScenarioError (a ValueError)
        A start or goal outside the grid or not free, a bad connectivity or resolution.
    """
    return _run(free, start, goal, connectivity, (4, 8), resolution_m, None)


def astar_3d(
    free: NDArray[np.bool_],
    start: tuple[int, int, int],
    goal: tuple[int, int, int],
    connectivity: int = 26,
    resolution_m: float = 1.0,
    stop: NDArray[np.bool_] | None = None,
) -> SearchResult:
    """A* in a 3D voxel grid (the paper's flight search, Algorithm 1 line 18).

    Parameters
    ----------
    free : (nx, ny, nz) bool array
        True where the voxel is traversable.
    start, goal : (i, j, k)
        Cells; both must be inside the grid and free.
    connectivity : {26, 6}
        26: costs 1, sqrt2, sqrt3, no corner cutting (the whole 2x2x2 box must be free), exact
        26-connected distance as heuristic; 6: unit-cost face moves, Manhattan heuristic.
    resolution_m : float
        Cell edge length [m]; costs are in metres.
    stop : (nx, ny, nz) bool array, optional
        The search ends successfully at the first *expanded* cell that is in ``stop`` (or at the
        goal, whichever is expanded first) and the path ends there; the heuristic still aims at
        ``goal``. The bi-modal planner uses it to land as soon as the obstacle is cleared
        (Algorithm 1, lines 23-26). A start inside ``stop`` gives a one-cell path.

    Returns
    -------
    SearchResult
        ``path`` is ``(K, 3)``. Ties are broken deterministically (module docstring).

    Raises
    ------
    ScenarioError (a ValueError)
        A start or goal outside the grid or not free, a bad connectivity, resolution or
        ``stop`` shape.
    """
    return _run(free, start, goal, connectivity, (6, 26), resolution_m, stop)
