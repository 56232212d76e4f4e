"""The exact post-processing of a sampled flight: what takes it off its random corners.

* :func:`tighten_path` pulls a polyline taut against the exact boxes (densify, then keep the
  farthest point seen by a free segment), after OMPL's simplifier (``simplifyMax``);
* :func:`perturb`, a pattern search, moves the corners of a flight, its landing point and the
  whole flight after the hover one step along an axis at a time while both segments stay free
  and the flight (descent included) gets shorter, steps from 8 cells down to a quarter cell.

Sideways detours over a wall come back onto the straight line, and the crossing hugs the
obstacle's top edges (``benchmarks/bench_aerial.py`` compares the flights with the shortcut 3D
A* legs).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from morphomove.planning.flight.landing import Landing
from morphomove.world.spatial import BoxIndex

__all__ = ["TIGHTEN_ROUNDS", "TIGHTEN_SPACING_CELLS", "flown_m", "perturb", "tighten_path"]

TIGHTEN_ROUNDS = 4
"""Rounds of :func:`tighten_path` (densify, then pull the string) after OMPL's simplifier:
each round moves the corners towards the obstacles' edges by about half the spacing."""

TIGHTEN_SPACING_CELLS = 2.0
"""Spacing of the points a path is densified to before each pull [cells]."""


def tighten_path(
    points_m: NDArray[np.float64], index: BoxIndex, spacing_m: float, rounds: int
) -> NDArray[np.float64]:
    """Shorten a collision-free polyline with exact line-of-sight shortcuts, ends kept.

    Each round densifies the polyline (points at most ``spacing_m`` apart) and pulls the
    string: from an anchor it keeps the farthest following point it sees by a free segment
    (:meth:`BoxIndex.segment_free`, exact, as :func:`~morphomove.planning.shortcut.
    shortcut_points` does on the grid) and moves the anchor there. A shortcut between free
    segments never lengthens the path, and every kept segment is checked, so the result is
    as free as the input and no longer.

    Parameters
    ----------
    points_m : (N, 3) float array [m]
        A polyline whose segments are free of ``index``'s boxes.
    index : BoxIndex
    spacing_m : float
        Densification spacing [m].
    rounds : int
        Densify-and-pull rounds (stops early when a round shortens nothing).

    Returns
    -------
    (M, 3) float array [m]
        From ``points_m[0]`` to ``points_m[-1]``.
    """
    pts = np.asarray(points_m, dtype=float)
    for _ in range(rounds):
        if len(pts) < 3 and (len(pts) < 2 or np.linalg.norm(pts[1] - pts[0]) <= spacing_m):
            break
        dense = [pts[:1]]
        for a, b in itertools.pairwise(pts):
            n = max(1, math.ceil(float(np.linalg.norm(b - a)) / spacing_m))
            dense.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
        dp = np.concatenate(dense)
        keep = [0]
        anchor, n = 0, len(dp)
        while anchor < n - 1:
            # the farthest point seen from the anchor: the next one always is (its segment is
            # part of a free segment); search forward from there
            best = anchor + 1
            j = best + 1
            while j < n and index.segment_free(dp[anchor], dp[j]):
                best = j
                j += 1
            keep.append(best)
            anchor = best
        new = dp[keep]
        old_len = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
        new_len = float(np.linalg.norm(np.diff(new, axis=0), axis=1).sum())
        if new_len <= old_len + 1e-12:
            pts = new  # no longer, and without the points the pull skipped
        if new_len > old_len - 1e-9:
            break
    return pts


_PERTURB_STEP_CELLS = 8.0
"""First step of :func:`perturb` [cells], halved down to a quarter cell."""

_DIRECTIONS = np.vstack([np.eye(3), -np.eye(3)])

_PASSES = 2
"""Passes over the points of :func:`perturb` at one step size before it is halved (a bound on
its cost: each pass tests two segments per point and direction)."""

_PIECES = 3
"""Pieces each segment is cut into before :func:`perturb` moves its points."""


def perturb(
    points_m: NDArray[np.float64],
    index: BoxIndex,
    landing: Landing | None,
    bounds_m: NDArray[np.float64],
    resolution_m: float,
) -> NDArray[np.float64]:
    """Move the corners of a flight, and its landing point, where the flight is shorter.

    A pattern search: each point after the first (the hover over the take-off cell, fixed) is
    tried one step along each axis, both ways; a move is kept when it stays in ``bounds_m``
    (``[[x, y, z_min], [X, Y, Z]]``), both its segments stay free (exact,
    :meth:`BoxIndex.segment_free`) and the flight is shorter, its vertical descent from the
    last point included. The last point is a landing point: with ``landing``, it must stay one
    (:meth:`Landing.cell`); without (a goal in the air) it stays where it is. Steps go from
    :data:`_PERTURB_STEP_CELLS` cells down to a quarter cell, halving when no move helps. It
    finds the corners that string pulling on densified points (:func:`tighten_path`) cannot
    reach: those off the path, e.g. a crossing over a wall moved sideways onto the straight
    line.
    """
    pts = np.array(points_m, dtype=float)
    if len(pts) >= 2:  # each segment in thirds: corners can then bend the path both ways
        t = (np.arange(_PIECES) / _PIECES)[:, None]
        parts = [a + t * (b - a) for a, b in itertools.pairwise(pts)]
        pts = np.vstack([*parts, pts[-1:]])
    last = len(pts) - 1 if landing is not None else len(pts) - 2
    if last < 1:
        return pts
    step = _PERTURB_STEP_CELLS * resolution_m
    passes = 0
    while step >= resolution_m / 4:
        moved = False
        passes += 1
        if landing is not None:  # the flight moved as a whole (a crossing off to one side)
            for d in _DIRECTIONS:
                moved |= _shift_suffix(pts, 1, step * d, bounds_m, index, landing)
        for i in range(1, last + 1):
            moved |= _move_point(pts, i, step, bounds_m, index, landing)
        if not moved or passes == _PASSES:
            step /= 2
            passes = 0
    return pts


def _cost_at(pts: NDArray[np.float64], i: int, q: NDArray[np.float64]) -> float:
    """The length of the two segments at point ``i`` moved to ``q`` (the descent for the last)."""
    c = float(np.linalg.norm(q - pts[i - 1]))
    if i + 1 < len(pts):
        c += float(np.linalg.norm(pts[i + 1] - q))
    else:
        c += float(q[2])  # the descent
    return c


def _shift_suffix(
    pts: NDArray[np.float64],
    i: int,
    d: NDArray[np.float64],
    bounds_m: NDArray[np.float64],
    index: BoxIndex,
    landing: Landing,
) -> bool:
    """Move ``pts[i:]`` rigidly by ``d`` (in place) when that is shorter and stays valid."""
    lo, hi = bounds_m
    moved_pts = pts[i:] + d
    if np.any(moved_pts < lo) or np.any(moved_pts > hi):
        return False
    old_c = float(np.linalg.norm(pts[i] - pts[i - 1])) + float(pts[-1, 2])
    new_c = float(np.linalg.norm(moved_pts[0] - pts[i - 1])) + float(moved_pts[-1, 2])
    if new_c >= old_c - 1e-9 or landing.cell(moved_pts[-1]) is None:
        return False
    if not index.polyline_free(np.vstack([pts[i - 1 : i], moved_pts])):
        return False
    pts[i:] = moved_pts
    return True


def _move_point(
    pts: NDArray[np.float64],
    i: int,
    step: float,
    bounds_m: NDArray[np.float64],
    index: BoxIndex,
    landing: Landing | None,
) -> bool:
    """Try point ``i`` one ``step`` along each axis both ways, keeping (in place) every move
    that shortens the flight and stays valid (:func:`perturb`); True when one was kept."""
    lo, hi = bounds_m
    moved = False
    base = _cost_at(pts, i, pts[i])
    for d in _DIRECTIONS:
        q = pts[i] + step * d
        if np.any(q < lo) or np.any(q > hi):
            continue
        if _cost_at(pts, i, q) >= base - 1e-9:
            continue
        if not index.segment_free(pts[i - 1], q):
            continue
        if i + 1 < len(pts) and not index.segment_free(q, pts[i + 1]):
            continue
        if i == len(pts) - 1 and (landing is None or landing.cell(q) is None):
            continue
        pts[i] = q
        base = _cost_at(pts, i, q)
        moved = True
    return moved


def flown_m(points_m: NDArray[np.float64], air_goal: bool) -> float:
    """Length of a flight's polyline [m], with the vertical descent from its last point unless
    it ends at a goal in the air."""
    length = float(np.linalg.norm(np.diff(points_m, axis=0), axis=1).sum())
    return length if air_goal else length + float(points_m[-1, 2])
