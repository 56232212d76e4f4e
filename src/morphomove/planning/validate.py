"""Validity checks for any :class:`~morphomove.planning.plan.Plan` on a voxel grid.

Every planner (the paper's Algorithm 1, the energy / time / distance objectives) must return
plans that pass :func:`validate_plan`. It checks the ``plan --json`` contract and the scenario
contract's meaning of walking and flying:

1. **Shape**: at least one segment; every segment a finite ``(K, 3)`` array with ``K >= 2``
   (``K = 1`` only for a one-point plan); modes ``walk`` / ``fly``.
2. **Junctions**: consecutive segments share their junction point and (optionally, on by
   default) differ in mode, i.e. same-mode neighbours are merged.
3. **End points**: the first point is the start cell's centre and the last the goal cell's
   centre, projected to ``z = 0`` when the cell is on the ground layer ``k = 0``.
4. **Walking**: every walk point lies at ``z = 0`` above a walkable (free) ground cell.
5. **Flying**: every fly point except the segment's two ends (the junctions with the walks, or
   the plan's start / goal) lies in a free cell with ``k >= 1``; the ends lie either on the
   ground at ``z = 0`` above a walkable cell or in a free cell.
6. **Collision-free**: every point and the straight line between consecutive points lies
   inside the world and touches no occupied cell (cells closed: a line through an occupied
   cell's edge or corner touches it). The line is cut into pieces of at most
   ``sample_spacing_m`` (default a quarter cell) and each piece is tested exactly against the
   cells of its bounding box, so a line squeezing between occupied cells through a shared edge
   or corner (the corner cutting that the A* moves exclude) is caught, while a grid path's
   moves, whose 2x2(x2) boxes are free, pass. Walk lines, at ``z = 0``, meet the ground layer.

With a :class:`~morphomove.world.spatial.BoxIndex` (``index=``, the plans of a sampling-based
flight planner, :mod:`.flight`, which fly through continuous space rather than from cell to
cell), rules 5 and 6 for **fly** segments are exact instead: every point lies inside the world
and in no grown box (boundary included), every point but the two ends above the ground
(``z > 0``), the ends on the ground above a walkable cell or in the air, and every line between
consecutive points enters no grown box (:meth:`BoxIndex.segment_free`, no sampling). Walk
segments are still checked against the grid's ground layer, which may then be a one-layer grid
(:func:`~morphomove.world.spatial.ground_layer`).

Points are mapped to cells as by :meth:`VoxelGrid.world_to_cell`, but a point outside the world
is an error, not clipped. Tolerances are ``1e-6`` cell edges.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import InvalidPlanError
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.world.grid import VoxelGrid, grid_shape
from morphomove.world.spatial import BoxIndex

__all__ = ["PlanReport", "expected_point", "validate_plan"]

_CELL_EPS = 1e-9


@dataclass(frozen=True)
class PlanReport:
    """What :func:`validate_plan` checked, for a plan that passed.

    Attributes
    ----------
    n_segments, n_points : int
        Segments, and points counted with junctions once.
    n_samples : int
        Points checked along the lines between waypoints.
    length_m : float
        Total length [m].
    modes : tuple of str
        Segment modes in order.
    """

    n_segments: int
    n_points: int
    n_samples: int
    length_m: float
    modes: tuple[str, ...]


def expected_point(grid: VoxelGrid, point_m: Sequence[float]) -> NDArray[np.float64]:
    """The centre of the cell holding ``point_m``, at ``z = 0`` on the ground layer: ``(3,)``.

    The cell is that of the full grid of ``grid.size_m`` at ``grid.resolution_m`` also when
    ``grid`` is the ground layer alone (:func:`~morphomove.world.spatial.ground_layer`), so a
    plan ends at the same point whichever of the two it was planned on."""
    cell = grid.world_to_cell(point_m)
    if grid.shape[2] == 1:
        nz = grid_shape(grid.size_m, grid.resolution_m)[2]
        k = int(
            np.clip(np.floor(float(tuple(point_m)[2]) / grid.resolution_m + _CELL_EPS), 0, nz - 1)
        )
        cell = (cell[0], cell[1], k)
    p = grid.cell_to_world(cell)
    if cell[2] == 0:
        p[2] = 0.0
    return p


def _fail(msg: str) -> InvalidPlanError:
    return InvalidPlanError(f"invalid plan: {msg}")


def _cells(grid: VoxelGrid, pts: NDArray[np.float64]) -> NDArray[np.int64]:
    """``(N, 3)`` points -> ``(N, 3)`` cells; raises for points outside the world."""
    size = np.asarray(grid.size_m)
    tol = 1e-6 * grid.resolution_m
    bad = np.any((pts < -tol) | (pts > size + tol), axis=1)
    if bad.any():
        p = pts[int(np.argmax(bad))]
        raise _fail(f"point {np.round(p, 6).tolist()} is outside the world 0..{grid.size_m}")
    idx = np.floor(pts / grid.resolution_m + _CELL_EPS).astype(np.int64)
    return np.clip(idx, 0, np.asarray(grid.shape) - 1)


def _samples(points: NDArray[np.float64], spacing_m: float) -> NDArray[np.float64]:
    """Points along the polyline ``(K, 3)``, every ``spacing_m`` or closer, ends included."""
    if len(points) < 2:
        return points
    out = [points[:1]]
    for a, b in itertools.pairwise(points):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing_m)))
        t = np.arange(1, n + 1, dtype=float)[:, None] / n
        out.append(a + t * (b - a))
    return np.concatenate(out, axis=0)


def _first_touched_occupied(
    free: NDArray[np.bool_], u: NDArray[np.float64]
) -> tuple[int, tuple[int, int, int]] | None:
    """First piece ``u[m] -> u[m+1]`` (cell units, each shorter than a cell) that touches an
    occupied closed cell ``[c, c + 1]^3``, as ``(m, c)``; None if there is none.

    A piece spans at most two cells per axis, so the candidates are the up to 8 cells of its
    bounding box; each is tested exactly with the slab method (touching counts).
    """
    upper = np.asarray(free.shape) - 1
    if len(u) == 1:
        u = np.concatenate([u, u])
    a, b = u[:-1], u[1:]
    d = b - a
    lo = np.clip(np.floor(np.minimum(a, b) - _CELL_EPS).astype(np.int64), 0, upper)
    hi = np.clip(np.floor(np.maximum(a, b) + _CELL_EPS).astype(np.int64), 0, upper)
    flat = np.abs(d) < 1e-12
    safe_d = np.where(flat, 1.0, d)
    first: tuple[int, tuple[int, int, int]] | None = None
    for corner in range(8):
        pick = np.array([(corner >> axis) & 1 for axis in range(3)], dtype=bool)
        c = np.where(pick, hi, lo)
        occupied = ~free[c[:, 0], c[:, 1], c[:, 2]]
        if not occupied.any():
            continue
        t1 = (c - a) / safe_d
        t2 = (c + 1 - a) / safe_d
        tmin = np.where(flat, -np.inf, np.minimum(t1, t2))
        tmax = np.where(flat, np.inf, np.maximum(t1, t2))
        inside_flat = ~flat | ((a >= c - _CELL_EPS) & (a <= c + 1 + _CELL_EPS))
        t_in = np.maximum(tmin.max(axis=1), 0.0)
        t_out = np.minimum(tmax.min(axis=1), 1.0)
        touch = occupied & inside_flat.all(axis=1) & (t_in <= t_out + _CELL_EPS)
        if touch.any():
            m = int(np.argmax(touch))
            if first is None or m < first[0]:
                first = (m, (int(c[m, 0]), int(c[m, 1]), int(c[m, 2])))
    return first


def _check_shape(segs: tuple[Segment, ...]) -> None:
    """Rule 1: points (K, 3) and finite, K >= 2 (or one one-point segment), known modes."""
    for n, seg in enumerate(segs):
        pts = np.asarray(seg.points)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise _fail(f"segment {n} points have shape {pts.shape}, expected (K, 3)")
        if not np.all(np.isfinite(pts)):
            raise _fail(f"segment {n} has non-finite points")
        if len(pts) < 2 and not (len(segs) == 1 and len(pts) == 1):
            raise _fail(f"segment {n} has {len(pts)} point(s); a segment needs at least 2")
        if seg.mode not in (Mode.WALK, Mode.FLY):
            raise _fail(f"segment {n} has unknown mode {seg.mode!r}")


def _check_junctions(segs: tuple[Segment, ...], tol: float, require_merged: bool) -> None:
    """Rule 2: consecutive segments share their junction (and differ in mode when merged)."""
    for n in range(len(segs) - 1):
        a, b = segs[n].points[-1], segs[n + 1].points[0]
        if not np.allclose(a, b, rtol=0.0, atol=tol):
            raise _fail(
                f"segments {n} and {n + 1} do not share their junction: "
                f"{np.round(a, 6).tolist()} != {np.round(b, 6).tolist()}"
            )
        if require_merged and segs[n].mode == segs[n + 1].mode:
            raise _fail(f"segments {n} and {n + 1} are both {segs[n].mode.value}; merge them")


def _check_ends(
    segs: tuple[Segment, ...],
    grid: VoxelGrid,
    start_m: Sequence[float],
    goal_m: Sequence[float],
    tol: float,
) -> None:
    """Rule 3: the plan starts at the start cell's point and ends at the goal cell's."""
    for name, want, got in (
        ("start", expected_point(grid, start_m), segs[0].points[0]),
        ("goal", expected_point(grid, goal_m), segs[-1].points[-1]),
    ):
        if not np.allclose(got, want, rtol=0.0, atol=tol):
            raise _fail(
                f"the plan {'starts' if name == 'start' else 'ends'} at "
                f"{np.round(got, 6).tolist()}, not at the {name} cell centre "
                f"{np.round(want, 6).tolist()}"
            )


def _check_waypoints(
    segs: tuple[Segment, ...], grid: VoxelGrid, free: NDArray[np.bool_], tol: float
) -> None:
    """Rules 4 and 5: walk points on the ground, fly points in the air except at their ends,
    all in free cells."""
    for n, seg in enumerate(segs):
        pts = np.asarray(seg.points, dtype=float)
        cells = _cells(grid, pts)
        on_ground = np.abs(pts[:, 2]) <= tol
        if seg.mode is Mode.WALK:
            if not on_ground.all():
                m = int(np.argmin(on_ground))
                raise _fail(f"walk segment {n} point {m} is at z = {pts[m, 2]:g}, not 0")
            inner = np.zeros(len(pts), bool)
        else:
            inner = np.zeros(len(pts), bool)
            inner[1:-1] = True
            low = inner & (cells[:, 2] < 1)
            if low.any():
                m = int(np.argmax(low))
                raise _fail(
                    f"fly segment {n} point {m} {np.round(pts[m], 6).tolist()} is in the "
                    "ground layer (k = 0); only its two ends may touch the ground"
                )
            ends_low = ~inner & ~on_ground & (cells[:, 2] < 1)
            if ends_low.any():
                m = int(np.argmax(ends_low))
                raise _fail(
                    f"fly segment {n} end point {m} at z = {pts[m, 2]:g} is neither on the "
                    "ground (z = 0) nor in a flight cell (k >= 1)"
                )
        blocked = ~free[cells[:, 0], cells[:, 1], cells[:, 2]]
        if blocked.any():
            m = int(np.argmax(blocked))
            raise _fail(
                f"{seg.mode.value} segment {n} point {m} {np.round(pts[m], 6).tolist()} is in "
                f"occupied cell {tuple(int(v) for v in cells[m])}"
            )


def _check_fly_exact(seg: Segment, n: int, grid: VoxelGrid, index: BoxIndex, tol: float) -> None:
    """Rules 5 and 6 for fly segment ``n``, exactly against the boxes of ``index``."""
    pts = np.asarray(seg.points, dtype=float)
    cells = _cells(grid, pts)  # inside the world
    above = pts[:, 2] > tol
    if not above[1:-1].all():
        m = int(np.argmin(above[1:-1])) + 1
        raise _fail(
            f"fly segment {n} point {m} {np.round(pts[m], 6).tolist()} is on the ground; "
            "only its two ends may touch the ground"
        )
    for m in (0, len(pts) - 1):
        if not above[m] and not grid.ground_free[cells[m, 0], cells[m, 1]]:
            raise _fail(f"fly segment {n} end point {m} is on an unwalkable ground cell")
    blocked = index.points_blocked(pts)
    if blocked.any():
        m = int(np.argmax(blocked))
        raise _fail(f"fly segment {n} point {m} {np.round(pts[m], 6).tolist()} is in a box")
    for m in range(len(pts) - 1):
        if not index.segment_free(pts[m], pts[m + 1]):
            raise _fail(
                f"fly segment {n} line {m} from {np.round(pts[m], 6).tolist()} to "
                f"{np.round(pts[m + 1], 6).tolist()} enters a box"
            )


def _check_lines(
    segs: tuple[Segment, ...], grid: VoxelGrid, free: NDArray[np.bool_], spacing: float
) -> int:
    """Rule 6: the lines between waypoints touch no occupied cell (exact segment / closed-cell
    tests on short sample pieces); returns the number of samples."""
    n_samples = 0
    for n, seg in enumerate(segs):
        smp = _samples(np.asarray(seg.points, dtype=float), spacing)
        n_samples += len(smp)
        _cells(grid, smp)  # inside the world
        hit = _first_touched_occupied(free, smp / grid.resolution_m)
        if hit is not None:
            m, cell = hit
            raise _fail(
                f"{seg.mode.value} segment {n} crosses or touches occupied cell {cell} "
                f"near {np.round(smp[m], 6).tolist()}"
            )
    return n_samples


def validate_plan(
    plan: Plan,
    grid: VoxelGrid,
    start_m: Sequence[float],
    goal_m: Sequence[float],
    *,
    sample_spacing_m: float | None = None,
    require_merged: bool = True,
    index: BoxIndex | None = None,
) -> PlanReport:
    """Check a plan against the grid, start and goal (rules in the module docstring).

    Parameters
    ----------
    plan : Plan
    grid : VoxelGrid
        The grid the plan was made on (obstacles inflated as for planning).
    start_m, goal_m : (3,) float
        The scenario's start and goal [m].
    sample_spacing_m : float, optional
        Spacing of the collision samples between waypoints; default ``resolution_m / 4``.
    require_merged : bool
        Also require consecutive segments to differ in mode.
    index : BoxIndex, optional
        The grown boxes: fly segments are then checked exactly against them instead of
        against the grid's cells (module docstring).

    Returns
    -------
    PlanReport

    Raises
    ------
    InvalidPlanError
        On the first rule broken, naming the segment and point.
    """
    res = grid.resolution_m
    tol = 1e-6 * res
    spacing = res / 4 if sample_spacing_m is None else float(sample_spacing_m)
    free = grid.free
    segs = plan.segments
    if not segs:
        raise _fail("no segments")

    _check_shape(segs)
    _check_junctions(segs, tol, require_merged)
    _check_ends(segs, grid, start_m, goal_m, tol)
    if index is None:
        _check_waypoints(segs, grid, free, tol)
        n_samples = _check_lines(segs, grid, free, spacing)
    else:
        walks = tuple(s for s in segs if s.mode is Mode.WALK)
        _check_waypoints(walks, grid, free, tol)
        n_samples = _check_lines(walks, grid, free, spacing)
        for n, seg in enumerate(segs):
            if seg.mode is Mode.FLY:
                _check_fly_exact(seg, n, grid, index, tol)
                n_samples += len(seg.points)

    return PlanReport(
        n_segments=len(segs),
        n_points=len(plan.points),
        n_samples=n_samples,
        length_m=plan.length_m,
        modes=tuple(plan.modes),
    )
