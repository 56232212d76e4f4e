"""The edge costs and the heuristic of the optimal (cell, mode) search, compiled with numba.

The cost of a flight move (:func:`fly_cost`, the edge cost of :class:`~.costs.EdgeCosts`), the
26 flight moves' costs (:func:`flight_costs`), the lattice gauge (:func:`lattice_gauge_vertices`,
:func:`gauge`) and the consistent lower bound :func:`heuristic` that :mod:`.modal`'s kernel
searches with (:mod:`.optimal`, *Heuristic*).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.planning.costs import EdgeCosts

__all__ = ["flight_costs", "fly_cost", "gauge", "heuristic", "lattice_gauge_vertices"]


@numba.njit(cache=True, inline="always")
def fly_cost(dh: float, dz: float, c: NDArray[np.float64]) -> float:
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
            fly_cost.py_func(res * math.hypot(float(a), float(b)), res * float(k), cvec)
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
def gauge(verts: NDArray[np.float64], a: float, b: float, k: float) -> float:
    best = 0.0
    for v in range(verts.shape[0]):
        val = verts[v, 0] * a + verts[v, 1] * b + verts[v, 2] * k
        if val > best:
            best = val
    return best


@numba.njit(cache=True)
def heuristic(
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
            fly = gauge(verts, di, dj, 0.0) if lattice else c[8] * res * dh
            return min(walk, to_cost + la_cost + fly)
        if lattice:
            return to_cost + gauge(verts, di, dj, float(gk - 1))
        return to_cost + c[8] * res * math.sqrt(dh * dh + (gk - 1.0) ** 2)
    if gk == 0:
        if lattice:
            return la_cost + gauge(verts, di, dj, float(1 - k))
        return la_cost + c[8] * res * math.sqrt(dh * dh + (1.0 - k) ** 2)
    if lattice:
        return gauge(verts, di, dj, float(gk - k))
    return c[8] * res * math.sqrt(dh * dh + float(gk - k) ** 2)


@numba.njit(cache=True)
def flight_costs(res: float, c: NDArray[np.float64]) -> NDArray[np.float64]:
    """The costs of the 26 flight moves, in the order of :func:`~.moves.moves`
    (lexicographic over the offsets)."""
    ocost = np.empty(26, dtype=np.float64)
    m = 0
    for di in range(-1, 2):
        for dj in range(-1, 2):
            for dk in range(-1, 2):
                if di == 0 and dj == 0 and dk == 0:
                    continue
                ocost[m] = fly_cost(res * math.sqrt(di * di + dj * dj), res * dk, c)
                m += 1
    return ocost
