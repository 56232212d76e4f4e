"""Exact collision queries against the scenario's boxes through a uniform hash grid.

The voxel grid (:mod:`.grid`) answers "is this cell occupied" for a volume of cells that grows
with the world; the sampling-based flight planners (:mod:`morphomove.planning.flight`)
ask instead "is this point free" and "is this straight segment free" of the boxes themselves,
exactly, whatever the world's size. :class:`BoxIndex` holds the boxes (grown by the planner's
inflation) in a uniform hash grid over ``x, y`` (columns of ``bucket_m`` squared, every box
listed in each column its footprint overlaps), so a query tests only the boxes of the columns
it touches; the tests themselves are those of :mod:`.boxes` (:func:`~.boxes.points_in_boxes`
for points, boundary included as in the scenario contract's occupancy rule;
:func:`~.boxes.segment_boxes_entry` for segments, where touching a face by less than
:data:`~.boxes.ENTRY_TOL_M` does not count as entering).

:func:`ground_layer` is the walkable ground alone, a grid of area instead of volume: the ground
search of a world far too large for a dense voxel grid.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.world.boxes import points_in_boxes, segment_boxes_entry
from morphomove.world.grid import Box, VoxelGrid, grid_shape, outside_cells, rasterise_boxes

__all__ = ["BoxIndex", "ground_layer"]

DEFAULT_BUCKET_M = 2.0
"""Column edge of the hash grid [m]: about the footprint of a tree or a short wall, so a column
lists a handful of boxes on the generated sites (:mod:`.sites`)."""


@dataclass(frozen=True, eq=False)
class BoxIndex:
    """Boxes grown by ``inflation_m`` in a uniform hash grid of ``x, y`` columns.

    Build with :meth:`build`. Queries are exact for axis-aligned boxes.

    Attributes
    ----------
    lo, hi : (B, 3) float arrays [m]
        Corners of the grown boxes.
    bucket_m : float
        Column edge of the hash grid [m].
    origin : (2,) float array [m]
        ``x, y`` of the corner of column ``(0, 0)``.
    shape : (2,) int
        Columns along ``x`` and ``y``.
    start, ids : int arrays
        CSR lists: the boxes of column ``c = ix * shape[1] + iy`` are
        ``ids[start[c]:start[c + 1]]``.
    """

    lo: NDArray[np.float64]
    hi: NDArray[np.float64]
    bucket_m: float
    origin: NDArray[np.float64]
    shape: tuple[int, int]
    start: NDArray[np.int64] = field(repr=False)
    ids: NDArray[np.int64] = field(repr=False)

    @classmethod
    def build(
        cls, boxes: Sequence[Box], inflation_m: float = 0.0, bucket_m: float = DEFAULT_BUCKET_M
    ) -> BoxIndex:
        """The index of ``boxes`` each grown by ``inflation_m`` [m] on every side."""
        if bucket_m <= 0:
            raise ValueError(f"bucket_m must be > 0, got {bucket_m}")
        n = len(boxes)
        lo = np.array([b[0] for b in boxes], dtype=float).reshape(n, 3) - inflation_m
        hi = np.array([b[1] for b in boxes], dtype=float).reshape(n, 3) + inflation_m
        if n == 0:
            origin = np.zeros(2)
            shape = (1, 1)
        else:
            origin = lo[:, :2].min(axis=0)
            span = hi[:, :2].max(axis=0) - origin
            nx, ny = (int(np.floor(s / bucket_m)) + 1 for s in span)
            shape = (nx, ny)
        i0 = np.floor((lo[:, :2] - origin) / bucket_m).astype(np.int64)
        i1 = np.floor((hi[:, :2] - origin) / bucket_m).astype(np.int64)
        i0 = np.clip(i0, 0, np.array(shape) - 1)
        i1 = np.clip(i1, 0, np.array(shape) - 1)
        cols: list[NDArray[np.int64]] = []
        owners: list[NDArray[np.int64]] = []
        for b in range(n):
            ix, iy = np.meshgrid(
                np.arange(i0[b, 0], i1[b, 0] + 1), np.arange(i0[b, 1], i1[b, 1] + 1), indexing="ij"
            )
            c = (ix * shape[1] + iy).ravel()
            cols.append(c)
            owners.append(np.full(len(c), b, dtype=np.int64))
        col = np.concatenate(cols) if cols else np.zeros(0, np.int64)
        own = np.concatenate(owners) if owners else np.zeros(0, np.int64)
        order = np.argsort(col, kind="stable")
        counts = np.bincount(col, minlength=shape[0] * shape[1])
        start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        return cls(lo, hi, float(bucket_m), origin, shape, start, own[order])

    @property
    def n_boxes(self) -> int:
        """Number of boxes."""
        return len(self.lo)

    def boxes(self, ids: ArrayLike | None = None) -> list[Box]:
        """The grown boxes (all, or those of ``ids``) as :data:`~.grid.Box` tuples."""
        sel = range(self.n_boxes) if ids is None else np.asarray(ids, dtype=np.int64)
        return [
            (
                (float(self.lo[b, 0]), float(self.lo[b, 1]), float(self.lo[b, 2])),
                (float(self.hi[b, 0]), float(self.hi[b, 1]), float(self.hi[b, 2])),
            )
            for b in sel
        ]

    def _columns(self, xy_lo: NDArray[np.float64], xy_hi: NDArray[np.float64]) -> NDArray[np.int64]:
        """Box ids listed in the columns overlapping the ``x, y`` rectangle (may repeat)."""
        a = np.floor((xy_lo - self.origin) / self.bucket_m).astype(np.int64)
        b = np.floor((xy_hi - self.origin) / self.bucket_m).astype(np.int64)
        top = np.array(self.shape, dtype=np.int64) - 1
        if np.any(b < 0) or np.any(a > top):
            return np.zeros(0, np.int64)
        a = np.clip(a, 0, top)
        b = np.clip(b, 0, top)
        row = self.shape[1]
        parts = [
            self.ids[self.start[ix * row + a[1]] : self.start[ix * row + b[1] + 1]]
            for ix in range(a[0], b[0] + 1)
        ]
        return np.concatenate(parts) if parts else np.zeros(0, np.int64)

    def candidates(self, points_m: ArrayLike) -> NDArray[np.int64]:
        """Sorted unique ids of the boxes listed in the columns the points' ``x, y`` bounding
        rectangle overlaps: a superset of the boxes a segment or polyline through them can
        touch."""
        p = np.asarray(points_m, dtype=float).reshape(-1, 3)
        return np.unique(self._columns(p[:, :2].min(axis=0), p[:, :2].max(axis=0)))

    def points_blocked(self, points_m: ArrayLike) -> NDArray[np.bool_]:
        """``(N,)`` bool: which points lie inside (boundary included) a grown box.

        The test of :func:`~.boxes.points_in_boxes`, run per hash column on that column's
        boxes only.
        """
        p = np.asarray(points_m, dtype=float).reshape(-1, 3)
        out = np.zeros(len(p), dtype=bool)
        if self.n_boxes == 0 or len(p) == 0:
            return out
        ij = np.floor((p[:, :2] - self.origin) / self.bucket_m).astype(np.int64)
        inside = np.all((ij >= 0) & (ij < np.array(self.shape)), axis=1)
        col = np.where(inside, ij[:, 0] * self.shape[1] + ij[:, 1], -1)
        for c in np.unique(col[inside]):
            ids = self.ids[self.start[c] : self.start[c + 1]]
            if len(ids) == 0:
                continue
            sel = np.nonzero(col == c)[0]
            out[sel] = points_in_boxes(p[sel], self.boxes(ids)).any(axis=1)
        return out

    def point_free(self, point_m: ArrayLike) -> bool:
        """True when the point lies in no grown box (boundary counts as inside)."""
        return not bool(self.points_blocked(point_m)[0])

    def segment_entry(self, p_m: ArrayLike, q_m: ArrayLike) -> float:
        """Fraction of the way from ``p_m`` to ``q_m`` (3,) where the segment first enters a
        grown box (:func:`~.boxes.segment_boxes_entry`), ``inf`` when it enters none."""
        p = np.asarray(p_m, dtype=float)
        q = np.asarray(q_m, dtype=float)
        ids = self.candidates(np.stack([p, q]))
        if len(ids) == 0:
            return float("inf")
        return float(segment_boxes_entry(p, q, self.lo[ids], self.hi[ids]).min())

    def segment_free(self, p_m: ArrayLike, q_m: ArrayLike) -> bool:
        """True when the segment ``p_m -> q_m`` enters no grown box."""
        return self.segment_entry(p_m, q_m) == float("inf")

    def polyline_free(self, points_m: ArrayLike) -> bool:
        """True when every segment of the ``(K, 3)`` polyline is free."""
        p = np.asarray(points_m, dtype=float).reshape(-1, 3)
        return all(self.segment_free(a, b) for a, b in itertools.pairwise(p))


def ground_layer(
    size_m: tuple[float, float, float], resolution_m: float, index: BoxIndex
) -> VoxelGrid:
    """The walkable ground alone: a :class:`~.grid.VoxelGrid` of one layer (``nz = 1``).

    Its cells are the ground layer ``k = 0`` of the full grid of ``size_m`` at
    ``resolution_m`` (occupied where a grown box covers the cell centre at
    ``z = resolution_m / 2``, or the centre lies outside the world), so the ground search and
    :func:`~morphomove.planning.validate.validate_plan`'s walk checks work on it as on the full
    grid, with ``nx * ny`` cells instead of ``nx * ny * nz``.
    """
    nx, ny, _ = grid_shape(size_m, resolution_m)
    shape = (nx, ny, 1)
    occ = rasterise_boxes(shape, resolution_m, index.boxes(), 0.0)
    occ |= outside_cells(shape, resolution_m, (size_m[0], size_m[1], resolution_m))
    occ.setflags(write=False)
    return VoxelGrid(occupied=occ, resolution_m=resolution_m, size_m=tuple(size_m))  # type: ignore[arg-type]
