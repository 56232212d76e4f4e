"""The optimal (cell, mode) A* itself: its graph, heuristic and numba kernel (:mod:`.optimal`).

The graph, the heuristic and the tie-break are described in :mod:`.optimal`; here are the
search (:func:`modal_search`, :class:`ModalSearch` with reusable work arrays, terminals for the
local repair of :mod:`.repair`) and the lattice gauge of its heuristic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.planning.astar_kernels import neighbour_bits, unflat
from morphomove.planning.costs import EdgeCosts
from morphomove.planning.heap import heap_grow, heap_pop, heap_push, trace
from morphomove.planning.modal_costs import (
    flight_costs,
    fly_cost,
    heuristic,
    lattice_gauge_vertices,
)
from morphomove.planning.moves import moves

__all__ = ["ModalResult", "ModalSearch", "lattice_gauge_vertices", "modal_search"]


@dataclass(frozen=True)
class ModalResult:
    """What :func:`modal_search` found.

    Attributes
    ----------
    found : bool
    path : (M, 3) int array
        Cells (i, j, k) from start to goal; k = 0 walked, k >= 1 flown. Empty when not found.
    cost : float
        Objective cost of the path (``inf`` when not found).
    expanded : int
        States expanded.
    """

    found: bool
    path: NDArray[np.int64]
    cost: float
    expanded: int


_Table = tuple[
    NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]
]


@cache
def _tables(ny: int, nz: int) -> tuple[_Table, _Table]:
    """The walk (8-connected, in the plane) and flight (26-connected) move tables of a grid of
    ``(., ny, nz)`` cells: ``(ddx, ddy, ddz, dflat, boxmask)`` each."""
    walk = moves(2, 8, ny, nz)
    fly = moves(3, 26, ny, nz)
    return (
        (walk.ddx, walk.ddy, walk.ddz, walk.dflat, walk.boxmask),
        (fly.ddx, fly.ddy, fly.ddz, fly.dflat, fly.boxmask),
    )


@numba.njit(cache=True)
def _search_kernel(
    occ: NDArray[np.bool_],
    start: int,
    goal: int,
    res: float,
    c: NDArray[np.float64],
    verts: NDArray[np.float64],
    g: NDArray[np.float64],
    parent: NDArray[np.int64],
    seen: NDArray[np.int32],
    closed: NDArray[np.int32],
    gen: int,
    term: NDArray[np.int32],
    term_cost: NDArray[np.float64],
    use_term: bool,
    walk: _Table,
    fly: _Table,
) -> tuple[bool, float, int, int]:
    """A* on the (cell, mode) graph over flat indices of ``occ`` (nx, ny, nz), C-contiguous.

    ``walk`` and ``fly`` are the 8- and 26-connected move tables (:func:`_tables`: offsets,
    flat offsets, corner-cutting box masks over :func:`~.astar_kernels.neighbour_bits`).

    ``g``, ``parent``, ``seen``, ``closed`` are (nx*ny*nz,) work arrays reused across calls:
    ``g[v]`` and ``parent[v]`` are valid only where ``seen[v] == gen`` and ``v`` is closed where
    ``closed[v] == gen``, so a call costs nothing for the cells it never touches (repairs).
    With ``use_term``, cells with ``term[v] == gen`` are also terminals: reaching ``v`` and
    then paying ``term_cost[v]`` (a known path on to ``goal``) ends the search, through a
    virtual entry ``-(v + 1)`` of key ``g[v] + term_cost[v]`` (exact, so the first one popped
    is optimal; ``term_cost[v] >= h(v)`` keeps A* admissible). Returns
    (found, cost, expanded, node reached: ``goal`` or the terminal spliced at).

    One function of about 140 lines on purpose: numba compiles it into one loop with no
    Python per node, and the per-node work (neighbour gathering for the two modes, relaxation
    with the tie-break and the terminals) shares the loop's local state.
    """
    nx, ny, nz = occ.shape
    shape = (nx, ny, nz)
    occ_flat = occ.reshape(-1)
    wdx, wdy, wdz, wdflat, wbox = walk
    fdx, fdy, fdz, fdflat, fbox = fly
    gi, gj, gk = unflat(goal, ny, nz)
    walk_diag = c[0] * res * math.sqrt(2.0)
    walk_straight = c[0] * res
    ocost = flight_costs(res, c)
    to_cost = c[6] + fly_cost(0.0, 1.5 * res, c)
    la_cost = c[7] + fly_cost(0.0, -1.5 * res, c)

    keys = np.empty(1 << 16, dtype=np.float64)
    vals = np.empty(1 << 16, dtype=np.int64)
    size = 0
    g[start] = 0.0
    parent[start] = start + 1
    seen[start] = gen
    si, sj, sk = unflat(start, ny, nz)
    h0 = heuristic(si, sj, sk, gi, gj, gk, res, c, verts, to_cost, la_cost)
    # Tie-break towards the start-goal line: among equal f, expand the node nearest the line
    # (a key offset of at most 1e-9 of a cell's cost per cell of cross-track distance, far below
    # any real cost difference), so equal-cost grid paths hug the line and shortcut well.
    si0 = float(si)
    sj0 = float(sj)
    sk0 = float(sk)
    ux = gi - si0
    uy = gj - sj0
    uz = gk - sk0
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    if un > 0:
        ux /= un
        uy /= un
        uz /= un
    tie = 1e-9 * c[8] * res
    size = heap_push(keys, vals, size, h0, start)
    if use_term and term[start] == gen:
        size = heap_push(keys, vals, size, term_cost[start], -(start + 1))
    expanded = 0
    nb = np.empty(32, dtype=np.int64)
    nbc = np.empty(32, dtype=np.float64)
    while size > 0:
        u = vals[0]
        ku = keys[0]
        size = heap_pop(keys, vals, size)
        if u < 0:
            return True, ku, expanded, -u - 1
        if closed[u] == gen:
            continue
        closed[u] = gen
        expanded += 1
        if u == goal:
            return True, g[u], expanded, u
        i, j, k = unflat(u, ny, nz)
        cnt = 0
        if k == 0:  # walk: the 8 ground moves (no corner cutting), then the take-off
            ob, inside = neighbour_bits(occ_flat, u, i, j, 0, shape, wdx, wdy, wdz, wdflat, True)
            fb = inside & ~ob
            for d in range(wdx.shape[0]):
                bm = wbox[d]
                if (fb & bm) != bm:
                    continue  # the target or an orthogonal neighbour is occupied
                nb[cnt] = u + wdflat[d]
                nbc[cnt] = walk_diag if wdx[d] != 0 and wdy[d] != 0 else walk_straight
                cnt += 1
            if nz > 1 and not occ_flat[u + 1]:
                nb[cnt] = u + 1
                nbc[cnt] = to_cost
                cnt += 1
        else:  # fly: the 26 air moves (their whole unit box free), then the landing
            ob, inside = neighbour_bits(occ_flat, u, i, j, k, shape, fdx, fdy, fdz, fdflat, False)
            fb = inside & ~ob
            for q in range(fdx.shape[0]):
                bm = fbox[q]
                if (fb & bm) != bm or k + fdz[q] < 1:
                    continue  # a cell of the box is occupied, or the move leaves the air
                nb[cnt] = u + fdflat[q]
                nbc[cnt] = ocost[q]
                cnt += 1
            if k == 1 and not occ_flat[u - 1]:
                nb[cnt] = u - 1
                nbc[cnt] = la_cost
                cnt += 1
        gu = g[u]
        for q in range(cnt):
            v = nb[q]
            if closed[v] == gen:
                continue
            nv = gu + nbc[q]
            if seen[v] != gen or nv < g[v]:
                seen[v] = gen
                g[v] = nv
                parent[v] = u + 1
                vi, vj, vk = unflat(v, ny, nz)
                h = heuristic(vi, vj, vk, gi, gj, gk, res, c, verts, to_cost, la_cost)
                if size >= len(keys):
                    keys, vals = heap_grow(keys, vals, size)
                wx = vi - si0
                wy = vj - sj0
                wz = vk - sk0
                cx = wy * uz - wz * uy
                cy = wz * ux - wx * uz
                cz = wx * uy - wy * ux
                h += tie * math.sqrt(cx * cx + cy * cy + cz * cz)
                size = heap_push(keys, vals, size, nv + h, v)
                if use_term and term[v] == gen:
                    if size >= len(keys):
                        keys, vals = heap_grow(keys, vals, size)
                    size = heap_push(keys, vals, size, nv + term_cost[v], -(v + 1))
    return False, np.inf, expanded, -1


class ModalSearch:
    """Reusable work arrays for repeated searches on grids of one shape (replanning).

    ``search(occ, start, goal, costs)`` runs the kernel without reallocating its
    ``(nx*ny*nz,)`` arrays.
    """

    def __init__(self, shape: tuple[int, int, int]) -> None:
        n = shape[0] * shape[1] * shape[2]
        self.shape = shape
        self._g = np.empty(n, dtype=np.float64)
        self._parent = np.empty(n, dtype=np.int64)
        self._seen = np.zeros(n, dtype=np.int32)
        self._closed = np.zeros(n, dtype=np.int32)
        self._term = np.zeros(n, dtype=np.int32)
        self._term_cost = np.zeros(n, dtype=np.float64)
        self._gen = 0
        self._consts: dict[
            tuple[float, EdgeCosts], tuple[NDArray[np.float64], NDArray[np.float64]]
        ] = {}

    def search(
        self,
        occupied: NDArray[np.bool_],
        resolution_m: float,
        start: tuple[int, int, int],
        goal: tuple[int, int, int],
        costs: EdgeCosts,
        terminals: NDArray[np.int64] | None = None,
        terminal_costs: NDArray[np.float64] | None = None,
    ) -> ModalResult:
        """Optimal path from cell ``start`` to cell ``goal`` (each (i, j, k)).

        ``terminals`` ((T, 3) cells) with ``terminal_costs`` ((T,), the known cost from each
        on to ``goal``, at least the heuristic) allow ending at a terminal: the result's path
        then ends there (see :attr:`ModalResult.path`), and its cost includes the terminal's.
        """
        nx, ny, nz = occupied.shape
        s = (start[0] * ny + start[1]) * nz + start[2]
        t = (goal[0] * ny + goal[1]) * nz + goal[2]
        key = (float(resolution_m), costs)
        if key not in self._consts:
            self._consts[key] = (
                costs.kernel_vector(),
                lattice_gauge_vertices(float(resolution_m), costs),
            )
        cvec, verts = self._consts[key]
        self._gen += 1
        if self._gen >= 2**31 - 1:
            self._seen[:] = 0
            self._closed[:] = 0
            self._term[:] = 0
            self._gen = 1
        use_term = terminals is not None and len(terminals) > 0
        if use_term:
            assert terminals is not None and terminal_costs is not None
            flat_t = (terminals[:, 0] * ny + terminals[:, 1]) * nz + terminals[:, 2]
            self._term[flat_t] = self._gen
            self._term_cost[flat_t] = terminal_costs
        found, cost, expanded, reached = _search_kernel(
            np.ascontiguousarray(occupied),
            s,
            t,
            float(resolution_m),
            cvec,
            verts,
            self._g,
            self._parent,
            self._seen,
            self._closed,
            self._gen,
            self._term,
            self._term_cost,
            use_term,
            *_tables(ny, nz),
        )
        if not found:
            return ModalResult(False, np.zeros((0, 3), dtype=np.int64), math.inf, int(expanded))
        flat = trace(self._parent, reached)
        path = np.stack(np.unravel_index(flat, (nx, ny, nz)), axis=1).astype(np.int64)
        return ModalResult(True, path, float(cost), int(expanded))


def modal_search(
    occupied: NDArray[np.bool_],
    resolution_m: float,
    start: tuple[int, int, int],
    goal: tuple[int, int, int],
    costs: EdgeCosts,
) -> ModalResult:
    """Optimal (cell, mode) path from ``start`` to ``goal`` cells (module docstring).

    Parameters
    ----------
    occupied : (nx, ny, nz) bool array
    resolution_m : float
    start, goal : (i, j, k) cells; k = 0 means standing on the ground (walk state).
    costs : EdgeCosts of the objective.
    """
    return ModalSearch(occupied.shape).search(occupied, resolution_m, start, goal, costs)
