"""The open lists and the path trace of the numba A* kernels (:mod:`.astar`, :mod:`.optimal`).

Two open lists, because the two searches order their nodes differently (see :mod:`.astar`,
*Implementation notes*):

* **Binary heap with lazy deletion** (``heap_*``, used by :mod:`.optimal`): ``(key, value)``
  pairs in two parallel arrays; a better path to an open node pushes a second entry and the
  stale one is skipped when popped. Order: the smaller key; equal keys in heap order (which
  depends only on the push / pop sequence, so the search is deterministic). The value may be
  negative (the optimal search's splice terminals).
* **Indexed 4-ary heap** (``quad_*``, used by :mod:`.astar`): ``(f, g, key, cell)`` entries
  interleaved in one float64 array (a node's four children share two cache lines), with each
  open cell's slot + 1 in ``pos`` so that a better path decreases the key in place. Order:
  smaller ``f``, then larger ``g``, then smaller ``key``.

Both kernels store the search tree the same way, ``parent[v] = predecessor + 1`` with the root's
entry ``root + 1`` (0 stays free for "never reached"), and :func:`trace` reads a path back.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

# --------------------------------------------------------------------------- binary heap


@njit(cache=True)
def heap_push(
    keys: NDArray[np.float64], vals: NDArray[np.int64], size: int, key: float, val: int
) -> int:
    """Push ``(key, val)`` onto the binary heap of ``size`` entries (room for one more);
    returns the new size."""
    i = size
    keys[i] = key
    vals[i] = val
    while i > 0:
        p = (i - 1) >> 1
        if keys[p] <= keys[i]:
            break
        keys[p], keys[i] = keys[i], keys[p]
        vals[p], vals[i] = vals[i], vals[p]
        i = p
    return size + 1


@njit(cache=True)
def heap_grow(
    keys: NDArray[np.float64], vals: NDArray[np.int64], size: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The heap's arrays at twice their length, holding its first ``size`` entries."""
    nk = np.empty(2 * len(keys), dtype=np.float64)
    nv = np.empty(2 * len(vals), dtype=np.int64)
    nk[:size] = keys[:size]
    nv[:size] = vals[:size]
    return nk, nv


@njit(cache=True)
def heap_pop(keys: NDArray[np.float64], vals: NDArray[np.int64], size: int) -> int:
    """Remove the root (the caller has read ``keys[0]``, ``vals[0]``); returns the new size."""
    size -= 1
    keys[0] = keys[size]
    vals[0] = vals[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        m = left
        right = left + 1
        if right < size and keys[right] < keys[left]:
            m = right
        if keys[i] <= keys[m]:
            break
        keys[m], keys[i] = keys[i], keys[m]
        vals[m], vals[i] = vals[i], vals[m]
        i = m
    return size


# --------------------------------------------------------------------------- indexed 4-ary heap


@njit(cache=True, inline="always")
def quad_less(fa: float, ga: float, na: float, fb: float, gb: float, nb: float) -> bool:
    """Heap order: smaller f, then larger g, then smaller key."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return na < nb


@njit(cache=True, inline="always")
def quad_put(
    h: NDArray[np.float64],
    i: int,
    f: float,
    g: float,
    k: float,
    node: float,
    pos: NDArray[np.int32],
) -> None:
    """Write heap entry ``i`` = (f, g, key, cell) and record the cell's heap position."""
    h[4 * i] = f
    h[4 * i + 1] = g
    h[4 * i + 2] = k
    h[4 * i + 3] = node
    pos[int(node)] = i + 1


@njit(cache=True)
def quad_sift_up(
    h: NDArray[np.float64],
    i: int,
    f: float,
    g: float,
    k: float,
    node: float,
    pos: NDArray[np.int32],
) -> None:
    """Place entry (f, g, k, node) at heap slot ``i`` or above (insert and decrease-key)."""
    while i > 0:
        p = (i - 1) >> 2
        pf = h[4 * p]
        pg = h[4 * p + 1]
        pk = h[4 * p + 2]
        if quad_less(f, g, k, pf, pg, pk):
            quad_put(h, i, pf, pg, pk, h[4 * p + 3], pos)
            i = p
        else:
            break
    quad_put(h, i, f, g, k, node, pos)


@njit(cache=True)
def quad_pop(h: NDArray[np.float64], size: int, pos: NDArray[np.int32]) -> int:
    """Remove the root (the caller has read it, ``h[0:4]``) and sift the last entry down from
    the root; returns the new size."""
    pos[int(h[3])] = 0
    size -= 1
    if size > 0:
        lf = h[4 * size]
        lg = h[4 * size + 1]
        lk = h[4 * size + 2]
        ln = h[4 * size + 3]
        i = 0
        while True:
            c = 4 * i + 1
            if c >= size:
                break
            best = c  # the best of up to four children
            bf = h[4 * c]
            bg = h[4 * c + 1]
            bk = h[4 * c + 2]
            for j in range(c + 1, min(c + 4, size)):
                jf = h[4 * j]
                jg = h[4 * j + 1]
                jk = h[4 * j + 2]
                if quad_less(jf, jg, jk, bf, bg, bk):
                    best = j
                    bf = jf
                    bg = jg
                    bk = jk
            if quad_less(bf, bg, bk, lf, lg, lk):
                quad_put(h, i, bf, bg, bk, h[4 * best + 3], pos)
                i = best
            else:
                break
        quad_put(h, i, lf, lg, lk, ln, pos)
    return size


@njit(cache=True)
def quad_grow(h: NDArray[np.float64]) -> NDArray[np.float64]:
    """The heap's array at twice its length (the entries copied)."""
    h2 = np.empty(2 * len(h), np.float64)
    h2[: len(h)] = h
    return h2


# --------------------------------------------------------------------------- the trace


@njit(cache=True)
def trace(parent: NDArray[np.integer], reached: int) -> NDArray[np.int64]:
    """Flat indices from the search's root to ``reached``.

    ``parent[v]`` holds the predecessor of ``v`` plus one, the root's entry is ``root + 1``.
    """
    n = 1
    v = reached
    while parent[v] - 1 != v:
        v = parent[v] - 1
        n += 1
    out = np.empty(n, dtype=np.int64)
    v = reached
    for q in range(n - 1, -1, -1):
        out[q] = v
        v = parent[v] - 1
    return out
