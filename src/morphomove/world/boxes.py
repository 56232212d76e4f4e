"""Exact geometry of axis-aligned boxes: containment, distance and where a segment enters one.

The scenario's obstacles are boxes ``((xmin, ymin, zmin), (xmax, ymax, zmax))`` [m]
(:data:`~morphomove.world.grid.Box`). The grid (:mod:`.grid`) rasterises them for the planners;
these functions answer the same questions exactly, for the loader's start / goal checks, the
sensing of hidden obstacles, the plants' collision checks and the missions' contact checks.
A point on a box's face counts as inside (the contract's occupancy rule).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.world.grid import Box

__all__ = [
    "ENTRY_TOL_M",
    "box_distance_m",
    "point_in_box",
    "points_in_boxes",
    "segment_box_entry",
]

ENTRY_TOL_M = 1e-6
"""Penetration below which touching a box face does not count as entering it [m]."""


def point_in_box(point_m: Iterable[float], box: Box, margin_m: float = 0.0) -> bool:
    """True when ``point_m`` (3,) lies inside ``box`` grown by ``margin_m`` (boundary included)."""
    lo, hi = box
    return all(a - margin_m <= v <= b + margin_m for v, a, b in zip(point_m, lo, hi, strict=True))


def points_in_boxes(
    points_m: ArrayLike, boxes: Sequence[Box], margin_m: float = 0.0
) -> NDArray[np.bool_]:
    """Which points lie inside which boxes grown by ``margin_m`` (boundary included).

    The same comparisons as :func:`point_in_box`, for many points and boxes at once.

    Parameters
    ----------
    points_m : (N, 3) float array [m]
    boxes : sequence of B boxes
    margin_m : float
        Growth of every box on every side [m].

    Returns
    -------
    (N, B) bool array
        ``out[n, b]``: point ``n`` inside box ``b``; ``out.any(axis=1)``: inside any box.
    """
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if len(boxes) == 0:
        return np.zeros((len(p), 0), dtype=bool)
    lo = np.array([b[0] for b in boxes], dtype=float) - margin_m  # (B, 3)
    hi = np.array([b[1] for b in boxes], dtype=float) + margin_m
    inside = (lo[None, :, :] <= p[:, None, :]) & (p[:, None, :] <= hi[None, :, :])
    return np.asarray(inside.all(axis=2))


def box_distance_m(point_m: Iterable[float], box: Box) -> float:
    """Euclidean distance from a point to an axis-aligned box (0 inside) [m]."""
    p = np.asarray(tuple(point_m), dtype=float)
    lo, hi = np.asarray(box[0], dtype=float), np.asarray(box[1], dtype=float)
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - p, p - hi))))


def segment_box_entry(
    p: NDArray[np.float64], q: NDArray[np.float64], box: Box, tol_m: float = ENTRY_TOL_M
) -> float | None:
    """Where the segment ``p -> q`` (3,) first enters ``box`` shrunk by ``tol_m``, or ``None``.

    Returns the fraction ``f`` in ``[0, 1]`` of the way from ``p`` (0 when ``p`` is already
    inside). Slab method: the segment is inside on ``[max(t_lo), min(t_hi)]`` over the three axes.
    """
    lo = np.asarray(box[0], dtype=float) + tol_m
    hi = np.asarray(box[1], dtype=float) - tol_m
    d = q - p
    t0, t1 = 0.0, 1.0
    for k in range(3):
        if abs(d[k]) < 1e-15:
            if not lo[k] < p[k] < hi[k]:
                return None
            continue
        a, b = (lo[k] - p[k]) / d[k], (hi[k] - p[k]) / d[k]
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 >= t1:
            return None
    return t0


def segment_boxes_entry(
    p: NDArray[np.float64],
    q: NDArray[np.float64],
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
    tol_m: float = ENTRY_TOL_M,
) -> NDArray[np.float64]:
    """:func:`segment_box_entry` for many boxes at once: ``(B,)`` entry fractions, ``inf``
    where the segment ``p -> q`` (3,) does not enter the box.

    ``lo``, ``hi`` are the boxes' ``(B, 3)`` corners. The same slab arithmetic as the one-box
    version, so the fractions agree with it exactly (a test checks).
    """
    lo_s = np.asarray(lo, dtype=float) + tol_m
    hi_s = np.asarray(hi, dtype=float) - tol_m
    d = np.asarray(q, dtype=float) - np.asarray(p, dtype=float)
    parallel = np.abs(d) < 1e-15
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # inf: no entry that way
        a = (lo_s - p) / d
        b = (hi_s - p) / d
    t_lo = np.where(parallel, -np.inf, np.minimum(a, b))
    t_hi = np.where(parallel, np.inf, np.maximum(a, b))
    inside_parallel = np.all(~parallel | ((lo_s < p) & (p < hi_s)), axis=1)
    t0 = np.maximum(0.0, t_lo.max(axis=1))
    t1 = np.minimum(1.0, t_hi.min(axis=1))
    return np.where(inside_parallel & (t0 < t1), t0, np.inf)
