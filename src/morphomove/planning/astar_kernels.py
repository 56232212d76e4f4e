"""The numba kernels of :mod:`.astar` and the grid helpers they share with :mod:`.modal`.

One implementation of each grid step, over the move tables of :mod:`.moves` (each move's
corner-cutting box a mask over the direction bits): :func:`unflat` (a flat index to its cell),
:func:`neighbour_bits` (which neighbours of a cell are in the grid and set,
one bit per direction, against which a move's box is one AND), :func:`cross_track` (the
tie-break's distance from the start-goal line), and the heaps and :func:`~.heap.trace` of
:mod:`.heap`. The two A* kernels differ only in their open list (:mod:`.astar`,
*Tie-breaking*): :func:`search_heap` (an indexed 4-ary heap, any move costs) and
:func:`search_unit` (two f-level stacks, unit face moves). The optimal (cell, mode) search of
:mod:`.modal` gathers its walk and flight neighbours with :func:`neighbour_bits` over the same
move tables; in :func:`search_heap`, the hottest loop, the same gathering is written out (the
inlined helper compiled measurably slower there), and :func:`search_unit`'s face moves need no
box, so it tests each neighbour in one pass.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from morphomove.planning.heap import quad_grow, quad_pop, quad_put, quad_sift_up

__all__ = [
    "cross_track",
    "heuristic",
    "is_planar",
    "neighbour_bits",
    "search_heap",
    "search_unit",
    "unflat",
]


@njit(cache=True, inline="always")
def unflat(u: int, ny: int, nz: int) -> tuple[int, int, int]:
    """The cell ``(x, y, z)`` of flat index ``u = (x * ny + y) * nz + z``."""
    syz = ny * nz
    x = u // syz
    r = u - x * syz
    y = r // nz
    return x, y, r - y * nz


@njit(cache=True, inline="always")
def is_planar(ddz: NDArray[np.int64]) -> bool:
    """True when no move direction changes ``z`` (a 2D search: ``z`` needs no bounds check)."""
    for d in range(ddz.shape[0]):  # noqa: SIM110 - a loop numba compiles
        if ddz[d] != 0:
            return False
    return True


@njit(cache=True, inline="always")
def cross_track(ex: int, ey: int, ez: int, tx: int, ty: int, tz: int) -> int:
    """L1 norm of ``e x t``, ``e = cell - goal``, ``t = start - goal``: the tie-break's distance
    of a cell from the straight start-goal line (in 2D ``|ex*ty - ey*tx|``)."""
    return abs(ey * tz - ez * ty) + abs(ez * tx - ex * tz) + abs(ex * ty - ey * tx)


@njit(cache=True, inline="always")
def neighbour_bits(
    cells: NDArray[np.bool_],
    u: int,
    x: int,
    y: int,
    z: int,
    shape: tuple[int, int, int],
    ddx: NDArray[np.int64],
    ddy: NDArray[np.int64],
    ddz: NDArray[np.int64],
    dflat: NDArray[np.int64],
    planar: bool,
) -> tuple[np.int64, np.int64]:
    """``(set, inside)``: bit ``d`` of ``inside`` set when the neighbour of cell
    ``u = (x, y, z)`` in direction ``d`` is inside the grid ``shape``, of ``set`` when it is
    inside and ``cells`` is True there (for a free mask: the free neighbours; for an
    occupancy grid: the occupied ones, ``inside & ~set`` the free ones). An interior cell skips
    the bounds checks."""
    nx, ny, nz = shape
    fb = np.int64(0)
    inside = (np.int64(1) << ddx.shape[0]) - 1
    if 0 < x < nx - 1 and 0 < y < ny - 1 and (planar or 0 < z < nz - 1):
        for d in range(ddx.shape[0]):
            fb |= np.int64(cells[u + dflat[d]]) << d
    else:
        for d in range(ddx.shape[0]):
            xx = x + ddx[d]
            yy = y + ddy[d]
            zz = z + ddz[d]
            if 0 <= xx < nx and 0 <= yy < ny and 0 <= zz < nz:
                fb |= np.int64(cells[u + dflat[d]]) << d
            else:
                inside &= ~(np.int64(1) << d)
    return fb, inside


@njit(cache=True, inline="always")
def heuristic(x: int, y: int, z: int, gx: int, gy: int, gz: int, kind: int, res: float) -> float:
    ax = abs(x - gx)
    ay = abs(y - gy)
    az = abs(z - gz)
    if kind == 0:
        return (ax + ay + az) * res
    # sort the three differences: lo <= mid <= hi
    if ax > ay:
        ax, ay = ay, ax
    if ay > az:
        ay, az = az, ay
    if ax > ay:
        ax, ay = ay, ax
    return (1.7320508075688772 * ax + 1.4142135623730951 * (ay - ax) + (az - ay)) * res


@njit(cache=True)
def search_heap(
    free: NDArray[np.bool_],
    nx: int,
    ny: int,
    nz: int,
    start: int,
    goal: int,
    ddx: NDArray[np.int64],
    ddy: NDArray[np.int64],
    ddz: NDArray[np.int64],
    dflat: NDArray[np.int64],
    dcost: NDArray[np.float64],
    boxmask: NDArray[np.int64],
    kind: int,
    res: float,
    stop: NDArray[np.bool_],
    use_stop: bool,
    use_tb: bool,
    parent: NDArray[np.int32],
    g: NDArray[np.float64],
    closed: NDArray[np.bool_],
    pos: NDArray[np.int32],
) -> tuple[int, int]:
    """A* over flat cell indices ``(x * ny + y) * nz + z``.

    Fills ``parent`` (flat index + 1 of each reached cell's predecessor, 0 = never reached),
    ``g`` (valid where ``parent != 0``) and ``closed``; ``pos`` (zeros on entry) holds each open
    cell's heap slot + 1. Returns ``(reached, expanded)`` with
    ``reached = -1`` when the open list ran empty.

    Long on purpose: numba compiles it into one loop with no Python per node, and the
    neighbour gathering and relaxation share the loop's local state.
    """
    syz = ny * nz
    gx, gy, gz = unflat(goal, ny, nz)
    ndir = ddx.shape[0]
    planar = is_planar(ddz)  # no move changes z (the 2D searches): z needs no bounds check

    # the open list: an indexed 4-ary min-heap of (f, g, key, cell) entries interleaved in one
    # float64 array (a node's four children share two cache lines) with decrease-key through
    # ``pos``; key = cross-track * ncell + flat index, exact below 2**53 (checked by the caller)
    ncell = free.shape[0]
    h = np.empty(4 * 4096, np.float64)

    sx, sy, sz = unflat(start, ny, nz)
    tx = sx - gx
    ty = sy - gy
    tz = sz - gz
    g[start] = 0.0
    parent[start] = start + 1
    f0 = heuristic(sx, sy, sz, gx, gy, gz, kind, res)
    quad_put(h, 0, f0, 0.0, float(start), float(start), pos)
    size = 1
    expanded = 0

    while size > 0:
        u = int(h[3])
        gu = h[1]
        size = quad_pop(h, size, pos)
        closed[u] = True
        expanded += 1
        if u == goal or (use_stop and stop[u]):
            return u, expanded

        x = u // syz  # unflat written out, as the neighbour bits below
        r = u - x * syz
        y = r // nz
        z = r - y * nz
        # free-neighbour bits (out of the grid = blocked), then the box test per direction
        # neighbour_bits written out: the helper's call costs in this loop, the hottest of all
        fb = np.int64(0)
        if 0 < x < nx - 1 and 0 < y < ny - 1 and (planar or 0 < z < nz - 1):
            for d in range(ndir):  # an interior cell: no bounds checks
                if free[u + dflat[d]]:
                    fb |= np.int64(1) << d
        else:
            for d in range(ndir):
                xx = x + ddx[d]
                yy = y + ddy[d]
                zz = z + ddz[d]
                if 0 <= xx < nx and 0 <= yy < ny and 0 <= zz < nz and free[u + dflat[d]]:
                    fb |= np.int64(1) << d
        for d in range(ndir):
            bm = boxmask[d]
            if (fb & bm) != bm:
                continue  # the target or another cell of the spanned box is blocked
            v = u + dflat[d]
            if closed[v]:
                continue
            ng = gu + dcost[d]
            if parent[v] != 0 and ng >= g[v]:
                continue
            g[v] = ng
            parent[v] = u + 1
            xx = x + ddx[d]
            yy = y + ddy[d]
            zz = z + ddz[d]
            nf = ng + heuristic(xx, yy, zz, gx, gy, gz, kind, res)
            key = v
            if use_tb:
                key += ncell * cross_track(xx - gx, yy - gy, zz - gz, tx, ty, tz)
            nk = float(key)
            p = pos[v]
            if p != 0:  # open already: decrease its key in place
                quad_sift_up(h, p - 1, nf, ng, nk, float(v), pos)
                continue
            if 4 * size == len(h):
                h = quad_grow(h)
            quad_sift_up(h, size, nf, ng, nk, float(v), pos)
            size += 1
    return -1, expanded


@njit(cache=True)
def search_unit(
    free: NDArray[np.bool_],
    nx: int,
    ny: int,
    nz: int,
    start: int,
    goal: int,
    ddx: NDArray[np.int64],
    ddy: NDArray[np.int64],
    ddz: NDArray[np.int64],
    dflat: NDArray[np.int64],
    stop: NDArray[np.bool_],
    use_stop: bool,
    use_tb: bool,
    parent: NDArray[np.int32],
    g: NDArray[np.float64],
    closed: NDArray[np.bool_],
) -> tuple[int, int]:
    """A* with unit face moves (4-/6-connected) and the Manhattan heuristic, bucketed on f.

    A face move changes h by exactly one cell, so a child's f is the parent's f or f + 2
    [cells]: the open list is two stacks, the current f level and the next one, and every
    push and pop is O(1). ``g`` is filled in cells (the caller scales it). Same arguments and
    return value as :func:`search_heap` otherwise; long for the same reason.
    """
    syz = ny * nz
    gx, gy, gz = unflat(goal, ny, nz)
    sx, sy, sz = unflat(start, ny, nz)
    tx = sx - gx
    ty = sy - gy
    tz = sz - gz
    ndir = ddx.shape[0]
    planar = is_planar(ddz)

    cur = np.empty(4096, np.int64)
    ncur = 0
    nxt = np.empty(4096, np.int64)
    nnxt = 0
    # children that stay on the current level, sorted before they are pushed (best last)
    kids = np.empty(8, np.int64)
    kkey = np.empty(8, np.int64)

    g[start] = 0.0
    parent[start] = start + 1
    cur[0] = start
    ncur = 1
    expanded = 0
    while True:
        if ncur == 0:
            if nnxt == 0:
                break
            cur, nxt = nxt, cur  # the next f level becomes the current one
            ncur = nnxt
            nnxt = 0
        ncur -= 1
        u = cur[ncur]
        if closed[u]:
            continue  # a stale copy
        closed[u] = True
        expanded += 1
        if u == goal or (use_stop and stop[u]):
            return u, expanded

        x = u // syz  # unflat written out: a helper call costs in this hot loop
        r = u - x * syz
        y = r // nz
        z = r - y * nz
        gu = g[u]
        ng = gu + 1.0
        hu = abs(x - gx) + abs(y - gy) + abs(z - gz)
        interior = 0 < x < nx - 1 and 0 < y < ny - 1 and (planar or 0 < z < nz - 1)
        nk = 0
        for d in range(ndir):  # one pass: a face move has no corner-cutting box to gather
            xx = x + ddx[d]
            yy = y + ddy[d]
            zz = z + ddz[d]
            if not interior and not (0 <= xx < nx and 0 <= yy < ny and 0 <= zz < nz):
                continue
            v = u + dflat[d]
            if not free[v] or closed[v]:
                continue
            if parent[v] != 0 and ng >= g[v]:
                continue
            g[v] = ng
            parent[v] = u + 1
            # a move towards the goal keeps f, any other move raises it by 2 cells
            if abs(xx - gx) + abs(yy - gy) + abs(zz - gz) < hu:
                c = cross_track(xx - gx, yy - gy, zz - gz, tx, ty, tz)
                key = c * free.shape[0] + v if use_tb else v
                # insertion into kids, sorted by key descending (best = smallest key last)
                j = nk
                nk += 1
                while j > 0 and kkey[j - 1] < key:
                    kids[j] = kids[j - 1]
                    kkey[j] = kkey[j - 1]
                    j -= 1
                kids[j] = v
                kkey[j] = key
            else:
                if nnxt == nxt.shape[0]:
                    grown = np.empty(2 * nnxt, np.int64)
                    grown[:nnxt] = nxt
                    nxt = grown
                nxt[nnxt] = v
                nnxt += 1
        for j in range(nk):
            if ncur == cur.shape[0]:
                grown = np.empty(2 * ncur, np.int64)
                grown[:ncur] = cur
                cur = grown
            cur[ncur] = kids[j]
            ncur += 1
    return -1, expanded
