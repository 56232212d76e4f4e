"""The optimal (cell, mode) A* itself: its graph, heuristic and numba kernel (:mod:`.optimal`).

The graph, the heuristic and the tie-break are described in :mod:`.optimal`; here are the
search (:func:`modal_search`, :class:`ModalSearch` with reusable work arrays, terminals for the
local repair of :mod:`.repair`) and the lattice gauge of its heuristic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.planning.costs import EdgeCosts
from morphomove.planning.heap import heap_grow, heap_pop, heap_push, trace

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


@numba.njit(cache=True, inline="always")
def _fly_cost(dh: float, dz: float, c: NDArray[np.float64]) -> float:
    t = max(dh * c[2], abs(dz) * c[3])
    return c[1] * t + c[4] * max(dz, 0.0) + c[5] * math.sqrt(dh * dh + dz * dz)


def _flight_moves(
    res: float, cvec: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The 26 flight moves (cells) and their costs."""
    moves = np.array(
        [
            (a, b, k)
            for a in (-1, 0, 1)
            for b in (-1, 0, 1)
            for k in (-1, 0, 1)
            if (a, b, k) != (0, 0, 0)
        ],
        dtype=np.int64,
    )
    cost = np.array(
        [
            _fly_cost.py_func(res * math.hypot(float(a), float(b)), res * float(k), cvec)
            for a, b, k in moves
        ]
    )
    return moves, cost


def lattice_gauge_vertices(res: float, costs: EdgeCosts) -> NDArray[np.float64]:
    """Vertices ``y`` of the dual polytope ``{y : y . m_q <= c_q}`` of the 26 flight moves.

    The cheapest obstacle-free lattice flight over a displacement ``d`` (cells) is the LP
    ``min sum n_q c_q  s.t.  sum n_q m_q = d, n >= 0``, whose dual optimum is
    ``max_y y . d`` over these vertices (LP duality; the polytope is bounded because the moves
    span every direction). That gauge is exact on each move and subadditive, hence a
    consistent A* heuristic that also accounts for the lattice's limited climb slopes.

    Returns
    -------
    (V, 3) float array [cost per cell].
    """
    moves, cost = _flight_moves(res, costs.kernel_vector())
    mf = moves.astype(float)
    idx = np.array(
        [(a, b, c) for a in range(26) for b in range(a + 1, 26) for c in range(b + 1, 26)]
    )
    mats = mf[idx]  # (T, 3, 3)
    det = np.linalg.det(mats)
    ok = np.abs(det) > 1e-9
    ys = np.linalg.solve(mats[ok], cost[idx[ok]][..., None])[..., 0]
    scale = max(float(cost.max()), 1e-300)
    feasible = np.all(ys @ mf.T <= cost[None, :] + 1e-9 * scale, axis=1)
    verts = ys[feasible]
    if len(verts) == 0:  # cannot happen for positive costs; keep a valid (zero) bound
        return np.zeros((1, 3))
    _, first = np.unique(np.round(verts / scale, 9), axis=0, return_index=True)
    return np.ascontiguousarray(verts[np.sort(first)])


@numba.njit(cache=True, inline="always")
def _gauge(verts: NDArray[np.float64], a: float, b: float, k: float) -> float:
    best = 0.0
    for v in range(verts.shape[0]):
        val = verts[v, 0] * a + verts[v, 1] * b + verts[v, 2] * k
        if val > best:
            best = val
    return best


@numba.njit(cache=True)
def _heuristic(
    i: int,
    j: int,
    k: int,
    gi: int,
    gj: int,
    gk: int,
    res: float,
    c: NDArray[np.float64],
    verts: NDArray[np.float64],
    to_cost: float,
    la_cost: float,
) -> float:
    """Consistent lower bound of the cost from cell (i, j, k) to the goal (module docstring,
    *Heuristic*). ``to_cost`` / ``la_cost``: full take-off / landing edge costs."""
    di = float(gi - i)
    dj = float(gj - j)
    dh = math.sqrt(di * di + dj * dj)
    lattice = c[9] > 0.5
    if lattice:
        adi = abs(di)
        adj = abs(dj)
        walk = c[0] * res * (max(adi, adj) - min(adi, adj) + math.sqrt(2.0) * min(adi, adj))
    else:
        walk = c[8] * res * dh
    if k == 0:
        if gk == 0:
            fly = _gauge(verts, di, dj, 0.0) if lattice else c[8] * res * dh
            return min(walk, to_cost + la_cost + fly)
        if lattice:
            return to_cost + _gauge(verts, di, dj, float(gk - 1))
        return to_cost + c[8] * res * math.sqrt(dh * dh + (gk - 1.0) ** 2)
    if gk == 0:
        if lattice:
            return la_cost + _gauge(verts, di, dj, float(1 - k))
        return la_cost + c[8] * res * math.sqrt(dh * dh + (1.0 - k) ** 2)
    if lattice:
        return _gauge(verts, di, dj, float(gk - k))
    return c[8] * res * math.sqrt(dh * dh + float(gk - k) ** 2)


@numba.njit(cache=True)
def _flight_tables(
    res: float, c: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """The 26 flight moves for :func:`_search_kernel`: offsets ``(26, 3)``, costs ``(26,)``,
    the cells of the unit box each one spans ``(26, 7, 3)`` (offsets from the move's origin)
    and how many of them ``(26,)``."""
    offs = np.empty((26, 3), dtype=np.int64)
    ocost = np.empty(26, dtype=np.float64)
    box = np.zeros((26, 7, 3), dtype=np.int64)
    nbox = np.zeros(26, dtype=np.int64)
    m = 0
    for di in range(-1, 2):
        for dj in range(-1, 2):
            for dk in range(-1, 2):
                if di == 0 and dj == 0 and dk == 0:
                    continue
                offs[m, 0] = di
                offs[m, 1] = dj
                offs[m, 2] = dk
                ocost[m] = _fly_cost(res * math.sqrt(di * di + dj * dj), res * dk, c)
                cnt = 0
                for sub in range(1, 8):
                    if (sub & 1 and di == 0) or (sub & 2 and dj == 0) or (sub & 4 and dk == 0):
                        continue
                    box[m, cnt, 0] = di if sub & 1 else 0
                    box[m, cnt, 1] = dj if sub & 2 else 0
                    box[m, cnt, 2] = dk if sub & 4 else 0
                    cnt += 1
                nbox[m] = cnt
                m += 1
    return offs, ocost, box, nbox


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
) -> tuple[bool, float, int, int]:
    """A* on the (cell, mode) graph over flat indices of ``occ`` (nx, ny, nz).

    ``g``, ``parent``, ``seen``, ``closed`` are (nx*ny*nz,) work arrays reused across calls:
    ``g[v]`` and ``parent[v]`` are valid only where ``seen[v] == gen`` and ``v`` is closed where
    ``closed[v] == gen``, so a call costs nothing for the cells it never touches (repairs).
    With ``use_term``, cells with ``term[v] == gen`` are also terminals: reaching ``v`` and
    then paying ``term_cost[v]`` (a known path on to ``goal``) ends the search, through a
    virtual entry ``-(v + 1)`` of key ``g[v] + term_cost[v]`` (exact, so the first one popped
    is optimal; ``term_cost[v] >= h(v)`` keeps A* admissible). Returns
    (found, cost, expanded, node reached: ``goal`` or the terminal spliced at).

    One function of about 150 lines on purpose: numba compiles it into one loop with no
    Python per node, and the per-node work (neighbour gathering for the two modes, relaxation
    with the tie-break and the terminals) shares the loop's local state.
    """
    nx, ny, nz = occ.shape
    syz = ny * nz
    gi = goal // syz
    gj = (goal // nz) % ny
    gk = goal % nz
    walk_diag = c[0] * res * math.sqrt(2.0)
    walk_straight = c[0] * res
    offs, ocost, box, nbox = _flight_tables(res, c)
    to_cost = c[6] + _fly_cost(0.0, 1.5 * res, c)
    la_cost = c[7] + _fly_cost(0.0, -1.5 * res, c)

    keys = np.empty(1 << 16, dtype=np.float64)
    vals = np.empty(1 << 16, dtype=np.int64)
    size = 0
    g[start] = 0.0
    parent[start] = start + 1
    seen[start] = gen
    h0 = _heuristic(
        start // syz, (start // nz) % ny, start % nz, gi, gj, gk, res, c, verts, to_cost, la_cost
    )
    # Tie-break towards the start-goal line: among equal f, expand the node nearest the line
    # (a key offset of at most 1e-9 of a cell's cost per cell of cross-track distance, far below
    # any real cost difference), so equal-cost grid paths hug the line and shortcut well.
    si0 = float(start // syz)
    sj0 = float((start // nz) % ny)
    sk0 = float(start % nz)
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
        i = u // syz
        j = (u // nz) % ny
        k = u % nz
        cnt = 0
        if k == 0:
            for di in range(-1, 2):
                for dj in range(-1, 2):
                    if di == 0 and dj == 0:
                        continue
                    a = i + di
                    b = j + dj
                    if a < 0 or a >= nx or b < 0 or b >= ny or occ[a, b, 0]:
                        continue
                    if di != 0 and dj != 0:
                        if occ[a, j, 0] or occ[i, b, 0]:
                            continue
                        nbc[cnt] = walk_diag
                    else:
                        nbc[cnt] = walk_straight
                    nb[cnt] = a * syz + b * nz
                    cnt += 1
            if nz > 1 and not occ[i, j, 1]:
                nb[cnt] = u + 1
                nbc[cnt] = to_cost
                cnt += 1
        else:
            interior = i >= 1 and i < nx - 1 and j >= 1 and j < ny - 1 and k >= 2 and k < nz - 1
            for q in range(26):
                a = i + offs[q, 0]
                b = j + offs[q, 1]
                e = k + offs[q, 2]
                if not interior and (a < 0 or a >= nx or b < 0 or b >= ny or e < 1 or e >= nz):
                    continue
                ok = True
                for r in range(nbox[q]):
                    if occ[i + box[q, r, 0], j + box[q, r, 1], k + box[q, r, 2]]:
                        ok = False
                        break
                if not ok:
                    continue
                nb[cnt] = a * syz + b * nz + e
                nbc[cnt] = ocost[q]
                cnt += 1
            if k == 1 and not occ[i, j, 0]:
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
                h = _heuristic(
                    v // syz, (v // nz) % ny, v % nz, gi, gj, gk, res, c, verts, to_cost, la_cost
                )
                if size >= len(keys):
                    keys, vals = heap_grow(keys, vals, size)
                wx = v // syz - si0
                wy = (v // nz) % ny - sj0
                wz = v % nz - sk0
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
