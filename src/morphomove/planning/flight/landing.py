"""Algorithm 1's landing rule as OMPL's goal region: where a flight may end, and where it does.

* **Goal region** (an ``ob.GoalSampleableRegion``, :func:`landing_region`): every hover point
  above a *landable* ground cell (walkable and not explored by any earlier ground search, as in
  Algorithm 1) whose vertical descent to the ground and short walk to that cell's centre are
  free (:class:`Landing`). Its goal states are 16 landable cells drawn once per leg from the
  leg's seeded numpy generator (:func:`goal_samples`): eight with weight
  ``exp(-(e + 0.5 |c - takeoff|) / 0.5 m)``, ``e = |c - takeoff| + |c - goal|`` less its
  minimum (cells on the straight line from the take-off point to the goal and near the take-off
  point: where Algorithm 1 lands), eight with weight ``exp(-e / spread)``, ``spread`` = 2 m +
  10 % of that distance (a wider choice, should the nearest cells be a pocket the flight cannot
  reach), at the lowest flight altitude ``z_min`` (the shortest way over an obstacle ends low).
  The region's distance (OMPL's cost-to-go for the informed planners, :func:`cost_to_go`) is a
  lower bound: 0 where landing is possible, else the ``x, y`` distance to the nearest landable
  cell less one cell (``scipy.ndimage.distance_transform_edt`` of the ground once per leg).
* **Landing** ("land as soon as the obstacle is cleared"): the planned path is walked at a
  quarter-cell spacing and cut at the first point over which landing is possible
  (:func:`cut_at_landing`); the leg ends with the vertical descent there, from as low as the
  last segment allows (:func:`lower_landing`).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from morphomove.planning.flight.space import xyz
from morphomove.world.spatial import BoxIndex

__all__ = [
    "N_GOALS",
    "Landing",
    "cost_to_go",
    "cut_at_landing",
    "goal_samples",
    "landing_region",
    "lower_landing",
]

_SPREAD_BASE_M = 2.0
"""Goal-sampling spread at zero take-off-to-goal distance [m]: about two robot spans."""
_SPREAD_FRACTION = 0.1
"""Growth of the goal-sampling spread with the take-off-to-goal distance."""
_NEAR_SPREAD_M = 0.5
"""Spread of the first half of the goal samples [m]: half a robot span around the landable
cells nearest the straight line that are also nearest the take-off point."""
_EARLY = 0.5
"""Weight of the distance from the take-off point in the first half's cost: Algorithm 1 lands
as soon as it can."""
N_GOALS = 16
"""Goal states drawn per leg: the informed samplers of Informed RRT* and BIT* treat each as a
subset of the informed set (rejection sampling over all of them), so a few."""


class Landing:
    """The landing test: hover points over landable cells with a free descent and walk-in.

    Parameters
    ----------
    index : the grown obstacles
    landable : (nx, ny) ground cells the leg may land on
    resolution_m : ground cell edge [m]
    z_min : lowest flight altitude [m]
    """

    def __init__(
        self, index: BoxIndex, landable: NDArray[np.bool_], resolution_m: float, z_min: float
    ) -> None:
        self.index = index
        self.landable = landable
        self.res = resolution_m
        self.z_min = z_min

    def cell(self, p: NDArray[np.float64]) -> tuple[int, int] | None:
        """The landable cell below hover point ``p`` when landing there is possible."""
        if p[2] < self.z_min - 1e-9:
            return None
        i, j = math.floor(p[0] / self.res), math.floor(p[1] / self.res)
        nx, ny = self.landable.shape
        if not (0 <= i < nx and 0 <= j < ny) or not self.landable[i, j]:
            return None
        ground = np.array([p[0], p[1], 0.0])
        centre = np.array([(i + 0.5) * self.res, (j + 0.5) * self.res, 0.0])
        if not self.index.segment_free(p, ground) or not self.index.segment_free(ground, centre):
            return None
        return i, j


def goal_samples(
    rng: np.random.Generator,
    landable: NDArray[np.bool_],
    resolution_m: float,
    start_m: NDArray[np.float64],
    goal_m: NDArray[np.float64],
    z_min: float,
) -> list[NDArray[np.float64]]:
    """The region's goal states (module docstring): up to :data:`N_GOALS` hover points [m] over
    landable cells, drawn from ``rng``; empty when no cell is landable."""
    ii, jj = np.nonzero(landable)
    if len(ii) == 0:
        return []
    res = resolution_m
    cand = (np.column_stack([ii, jj]) + 0.5) * res
    to_start = np.hypot(*(cand - start_m[:2]).T)
    excess = to_start + np.hypot(*(cand - goal_m[:2]).T)  # + const: 0 on the straight line
    spread = _SPREAD_BASE_M + _SPREAD_FRACTION * float(np.hypot(*(goal_m[:2] - start_m[:2])))
    near = excess + _EARLY * to_start
    picks: list[int] = []
    for cost, scale in ((near, _NEAR_SPREAD_M), (excess, spread)):
        w = np.exp(-(cost - cost.min()) / scale)
        w[picks] = 0.0
        n = min(N_GOALS // 2, int(np.count_nonzero(w)))
        if n:
            picks += rng.choice(len(cand), size=n, replace=False, p=w / w.sum()).tolist()
    return [np.array([cand[k, 0], cand[k, 1], z_min]) for k in picks]


def cost_to_go(landing: Landing, informed: bool) -> Callable[[NDArray[np.float64]], float]:
    """The region's distance [m] (module docstring): 0 where landing is possible, else the
    ``x, y`` distance to the nearest landable cell less one cell (at least 1 mm).

    ``informed`` False (RRT-Connect, which uses the distance only to test the goal): 1 mm
    wherever landing is not possible, without the distance transform of the ground.
    """
    res = landing.res
    if informed:
        to_land = ndimage.distance_transform_edt(~landing.landable) * res
    else:
        to_land = np.zeros((1, 1))

    def to_go(p: NDArray[np.float64]) -> float:
        if landing.cell(p) is not None:
            return 0.0
        i = min(max(int(p[0] / res), 0), to_land.shape[0] - 1)
        j = min(max(int(p[1] / res), 0), to_land.shape[1] - 1)
        return max(float(to_land[i, j]) - res, 1e-3)

    return to_go


@functools.cache
def _region_class(base: Any) -> Any:
    """The landing region as a subclass of OMPL's ``GoalSampleableRegion``, defined once per
    process (as :mod:`.space`'s motion validator, for nanobind)."""

    class LandingRegion(base.GoalSampleableRegion):
        """The goal region: ``to_go`` is its distance (0 inside), ``goals`` its samples."""

        def __init__(
            self,
            si: Any,
            to_go: Callable[[NDArray[np.float64]], float],
            goals: list[NDArray[np.float64]],
        ) -> None:
            super().__init__(si)
            self.setThreshold(1e-4)
            self.to_go = to_go
            self.goals = goals
            self.next = 0

        def distanceGoal(self, s: Any) -> float:
            return float(self.to_go(xyz(s)))

        def sampleGoal(self, s: Any) -> None:
            p = self.goals[self.next % len(self.goals)]
            self.next += 1
            s[0], s[1], s[2] = float(p[0]), float(p[1]), float(p[2])

        def maxSampleCount(self) -> int:
            return len(self.goals)

    return LandingRegion


def landing_region(
    base: Any,
    si: Any,
    to_go: Callable[[NDArray[np.float64]], float],
    goals: list[NDArray[np.float64]],
) -> Any:
    """OMPL's goal region of a landing: distance ``to_go`` (:func:`cost_to_go`), samples
    ``goals`` (:func:`goal_samples`, cycled)."""
    return _region_class(base)(si, to_go, goals)


def cut_at_landing(
    path: NDArray[np.float64], landing: Landing, spacing_m: float
) -> tuple[NDArray[np.float64], tuple[int, int]] | None:
    """The path up to its first point over which landing is possible (tested every
    ``spacing_m``), and that cell; ``None`` when there is none."""
    out = [path[0]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / spacing_m))
        for t in np.arange(1, n + 1) / n:
            p = a + t * (b - a)
            cell = landing.cell(p)
            if cell is not None:
                return np.vstack([*out, p]), cell
        out.append(b)
    return None


_LOWER_STEPS = 12
"""Bisection steps of :func:`lower_landing` (the landing altitude to ``2**-12`` of the range
it searches)."""


def lower_landing(
    points_m: NDArray[np.float64], index: BoxIndex, z_min_m: float
) -> NDArray[np.float64]:
    """The path with its last point moved down its vertical (towards ``z_min_m``) as far as
    the last segment stays free.

    The leg ends with a vertical descent from its last point ``e`` (Algorithm 1's landing), so
    the flown length from the last-but-one point ``p`` is ``f(z) = |p - (e_x, e_y, z)| + z``,
    whose derivative ``1 - (p_z - z) / |p - e|`` is never negative: the lowest end point whose
    segment from ``p`` is free (bisection, :data:`_LOWER_STEPS` steps) is the shortest. The
    descent below it is part of the one that was free.
    """
    pts = np.array(points_m, dtype=float)
    if len(pts) < 2 or pts[-1, 2] <= z_min_m:
        return pts
    p, e = pts[-2], pts[-1]
    lo, hi = z_min_m, float(e[2])  # hi: free; lo: to be found
    if index.segment_free(p, np.array([e[0], e[1], lo])):
        hi = lo
    else:
        for _ in range(_LOWER_STEPS):
            mid = 0.5 * (lo + hi)
            if index.segment_free(p, np.array([e[0], e[1], mid])):
                hi = mid
            else:
                lo = mid
    pts[-1, 2] = hi
    return pts
