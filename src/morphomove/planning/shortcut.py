"""Line-of-sight shortcutting of grid paths: walk segments in 2D, fly segments in 3D.

Grid searches (the paper's A*, Section IV, and :mod:`.optimal`) return 8- or 26-connected cell
chains whose zig-zags a robot need not follow. :func:`shortcut_points` pulls the string: from
an anchor waypoint it keeps the farthest following waypoint that it can see in a straight line,
then moves the anchor there. A line is *visible* when every cell it passes through is free: an
exact voxel traversal (Amanatides & Woo) that, where the line crosses an edge or corner of cells
exactly, checks every cell touching that edge or corner as well (a supercover), so shortcuts
never cut a corner the grid search would not cut. A shortcut also keeps a clearance of
:data:`CLEARANCE_CELLS` from every occupied cell (a swept cube, :func:`line_clear`), so it never
grazes an obstacle that a sampled validity check would see as touched.

* Walk segments are checked on the ground layer (k = 0) only.
* Fly segments keep their vertical take-off and landing pieces (the junction with the walk
  segments stays the same ground point); only the airborne part in between is shortened, and
  its cells must be air cells (k >= 1).

Under the model of :mod:`.costs` a straight piece never costs more than the path it replaces:
walking cost is proportional to length, and a flight piece costs
``P max(dh / v, |dz| / v_z) + m g max(dz, 0) / eta``, a seminorm of the displacement plus the
climb, both subadditive. So shortcutting never raises the energy, time or length of a plan.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from morphomove.planning.plan import Mode, Segment
from morphomove.world.grid import VoxelGrid

_TIE = 1e-6
"""Crossings closer than this (in line parameter) count as simultaneous: conservative."""

CLEARANCE_CELLS = 3.0 / 16.0
"""Half-width of the cube swept along a shortcut [cells]: a shortcut keeps this clearance
from every occupied cell, so validity checks that thicken sampled lines (up to an eighth of a
cell around samples a quarter cell apart) accept it too."""


@numba.njit(cache=True)
def line_free(
    occ: NDArray[np.bool_], p0: NDArray[np.float64], p1: NDArray[np.float64], kmin: int
) -> bool:
    """True when the segment ``p0 -> p1`` (in cell units: world / resolution) touches only
    free cells with ``k >= kmin`` (supercover: corner and edge crossings check every cell
    around them).

    Parameters
    ----------
    occ : (nx, ny, nz) bool array
    p0, p1 : (3,) float arrays [cells]
    kmin : int
    """
    nx, ny, nz = occ.shape
    cell = np.empty(3, dtype=np.int64)
    end = np.empty(3, dtype=np.int64)
    step = np.zeros(3, dtype=np.int64)
    tmax = np.empty(3, dtype=np.float64)
    tdelta = np.empty(3, dtype=np.float64)
    dims = np.array([nx, ny, nz], dtype=np.int64)
    for a in range(3):
        cell[a] = math.floor(p0[a])
        end[a] = math.floor(p1[a])
        d = p1[a] - p0[a]
        if d > 0:
            step[a] = 1
            tdelta[a] = 1.0 / d
            tmax[a] = (cell[a] + 1 - p0[a]) / d
        elif d < 0:
            step[a] = -1
            tdelta[a] = -1.0 / d
            tmax[a] = (cell[a] - p0[a]) / d
        else:
            tdelta[a] = np.inf
            tmax[a] = np.inf
    for a in range(3):
        if cell[a] < 0 or cell[a] >= dims[a]:
            return False
    if cell[2] < kmin or occ[cell[0], cell[1], cell[2]]:
        return False
    mask = np.zeros(3, dtype=np.bool_)
    for _ in range(int(nx + ny + nz) * 2 + 8):
        if cell[0] == end[0] and cell[1] == end[1] and cell[2] == end[2]:
            return True
        tmin = min(tmax[0], min(tmax[1], tmax[2]))
        if tmin > 1.0 + _TIE:
            return True
        for a in range(3):
            mask[a] = tmax[a] <= tmin + _TIE
        # every non-empty subset of the crossed axes: the cells around an edge / corner
        for sub in range(1, 8):
            ok_sub = True
            for a in range(3):
                if (sub >> a) & 1 and not mask[a]:
                    ok_sub = False
            if not ok_sub:
                continue
            ci = cell[0] + (step[0] if sub & 1 else 0)
            cj = cell[1] + (step[1] if sub & 2 else 0)
            ck = cell[2] + (step[2] if sub & 4 else 0)
            if ci < 0 or ci >= nx or cj < 0 or cj >= ny or ck < kmin or ck >= nz:
                return False
            if occ[ci, cj, ck]:
                return False
        for a in range(3):
            if mask[a]:
                cell[a] += step[a]
                tmax[a] += tdelta[a]
    return cell[0] == end[0] and cell[1] == end[1] and cell[2] == end[2]


@numba.njit(cache=True)
def line_clear(
    occ: NDArray[np.bool_],
    p0: NDArray[np.float64],
    p1: NDArray[np.float64],
    kmin: int,
    half: float,
) -> bool:
    """True when the cube of half-width ``half`` swept from ``p0`` to ``p1`` (cell units)
    touches only free cells with ``k >= kmin``.

    Samples every 1/16 cell and tests the cells under a cube grown by that spacing, so every
    point of the swept cube is covered (conservative by 1/16 cell).
    """
    nx, ny, nz = occ.shape
    length = math.sqrt((p1[0] - p0[0]) ** 2 + (p1[1] - p0[1]) ** 2 + (p1[2] - p0[2]) ** 2)
    n = max(1, math.ceil(length * 16.0))
    h = half + 1.0 / 32.0
    for s in range(n + 1):
        t = s / n
        x = p0[0] + t * (p1[0] - p0[0])
        y = p0[1] + t * (p1[1] - p0[1])
        z = p0[2] + t * (p1[2] - p0[2])
        i0 = math.floor(x - h)
        i1 = math.floor(x + h)
        j0 = math.floor(y - h)
        j1 = math.floor(y + h)
        k0 = math.floor(z - h)
        k1 = math.floor(z + h)
        if nz == 1:  # the ground layer: the z extent does not apply
            k0 = 0
            k1 = 0
        if i0 < 0 or j0 < 0 or k0 < kmin or i1 >= nx or j1 >= ny or k1 >= nz:
            return False
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    if occ[i, j, k]:
                        return False
    return True


@numba.njit(cache=True)
def _pull_string(occ: NDArray[np.bool_], pts: NDArray[np.float64], kmin: int) -> NDArray[np.int64]:
    """Indices of the waypoints kept by greedy line-of-sight shortcutting (cell units)."""
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    keep[0] = 0
    m = 1
    anchor = 0
    j = 1
    while j < n - 1:
        if line_free(occ, pts[anchor], pts[j + 1], kmin) and line_clear(
            occ, pts[anchor], pts[j + 1], kmin, CLEARANCE_CELLS
        ):
            j += 1
        else:
            keep[m] = j
            m += 1
            anchor = j
            j = anchor + 1
    if n > 1:
        keep[m] = n - 1
        m += 1
    return keep[:m]


def shortcut_points(
    points_m: NDArray[np.float64], grid: VoxelGrid, mode: Mode
) -> NDArray[np.float64]:
    """Shortcut one polyline of cell centres (walk: on the ground layer; fly: in the air).

    Parameters
    ----------
    points_m : (K, 3) float array [m]
        Cell centres (walk points at z = 0).

    Returns
    -------
    (K', 3) float array, K' <= K, the first and last points unchanged.
    """
    pts = np.asarray(points_m, dtype=float)
    if len(pts) <= 2:
        return pts.copy()
    res = grid.resolution_m
    if mode is Mode.WALK:
        occ = np.ascontiguousarray(grid.occupied[:, :, :1])
        cells = pts / res
        cells[:, 2] = 0.5
        keep = _pull_string(occ, cells, 0)
    else:
        occ = np.ascontiguousarray(grid.occupied)
        keep = _pull_string(occ, pts / res, 1)
    return pts[keep]


def shortcut_segments(segments: tuple[Segment, ...], grid: VoxelGrid) -> tuple[Segment, ...]:
    """Shortcut every segment of a plan, keeping the junctions and take-off / landing pieces."""
    out: list[Segment] = []
    for seg in segments:
        pts = np.asarray(seg.points, dtype=float)
        if seg.mode is Mode.WALK:
            out.append(Segment(Mode.WALK, shortcut_points(pts, grid, Mode.WALK)))
            continue
        lo = 1 if pts[0, 2] <= 1e-9 else 0
        hi = len(pts) - 1 if pts[-1, 2] <= 1e-9 else len(pts)
        air = shortcut_points(pts[lo:hi], grid, Mode.FLY) if hi - lo > 2 else pts[lo:hi]
        new = np.concatenate([pts[:lo], air, pts[hi:]], axis=0)
        out.append(Segment(Mode.FLY, new))
    return tuple(out)
