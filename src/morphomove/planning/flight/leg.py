"""One flight leg of Algorithm 1 (its flight phase, lines 19-29, kept), planned with OMPL.

* **Take-off**: a vertical climb from the take-off point on the ground ``(x0, y0, 0)`` to
  ``(x0, y0, z_min)``, ``z_min`` = one cell edge (the bottom of the grid's first flight layer
  ``k = 1``); OMPL plans from there (:mod:`.space`).
* **Goal**: the goal itself for a goal in the air; otherwise the landing region
  (:mod:`.landing`).
* **Reachability**: a start the obstacles seal off from the goal (a pen walled in to the
  ceiling) is "no path" before any sampling (:func:`~.reach.sealed_off`).
* **Solve** (:mod:`.planners`: the planner stops on an iteration count derived from the budget,
  the budget an upper bound), then OMPL's simplifier (``PathSimplifier.simplifyMax``), the pull
  taut (:func:`~.refine.tighten_path`), the cut at the first landable point and the lowered
  landing (:mod:`.landing`). RRT-Connect, which stops at its first solution, runs up to four
  times (:data:`RESTARTS`; no new run once a quarter of the leg's iteration count went into
  solving) and the shortest such leg is kept.
* **Refinement** of the kept leg, twice: the pattern search (:func:`~.refine.perturb`), pulled
  taut, its landing point lowered and cut again at its first landable point (so the landing
  rule still holds), kept when shorter. The ground search resumes from the landing cell's
  centre.

Reproducibility: OMPL's global seed is set from ``seed`` before every leg, the goal samples come
from a numpy generator of the same seed, and every solve stops on a count: the same seed gives
the same leg unless a wall-clock bound decided (:attr:`FlightLeg.timed_out`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError
from morphomove.planning.flight.landing import (
    Landing,
    cost_to_go,
    cut_at_landing,
    goal_samples,
    landing_region,
    lower_landing,
)
from morphomove.planning.flight.protocol import FlightLeg, FlightSettings
from morphomove.planning.flight.reach import sealed_off
from morphomove.planning.flight.refine import (
    TIGHTEN_ROUNDS,
    TIGHTEN_SPACING_CELLS,
    flown_m,
    perturb,
    tighten_path,
)
from morphomove.planning.flight.solve import SolveCounter, termination
from morphomove.planning.flight.space import require_ompl, space_information, state, xyz
from morphomove.world.spatial import BoxIndex

__all__ = ["RESTARTS", "FlightLeg", "OmplFlightPlanner", "plan_flight_leg"]

RESTARTS = 4
"""RRT-Connect runs per leg (it stops at its first solution; the shortest landing-cut path of
the runs is kept), as long as the budget lasts."""
_RESTART_SHARE = 0.25
"""RRT-Connect starts no further run once its runs have used this share of the leg's iteration
count (:meth:`FlightSettings.iterations`): on a large world one run is already most of a fast
plan. A count, not a time, so the number of runs, and with it the plan, is the same from one
run of the program to the next however busy the machine is. The solves together get the
budget ``flight_time_s`` at most (an upper bound, :attr:`FlightLeg.timed_out` when it
decides); the post-processing of each run is not counted against it."""
_LANDING_ROUNDS = 2
"""Rounds of landing-point lowering and tightening after the first cut."""


@dataclass(frozen=True)
class OmplFlightPlanner:
    """An OMPL planner as a flight planner (:class:`~.protocol.FlightPlanner`).

    Attributes
    ----------
    name : str
        The registered name (``planner.flight``).
    ompl_class : str
        The class of ``ompl.geometric`` (``"RRTConnect"``, ``"RRTstar"``, ...).
    iterations_per_s : float
        Iterations of its main loop (evaluations of its termination condition) per second of
        ``planner.flight_time_s`` (:mod:`.solve`).
    anytime : bool
        True when it refines its path for its whole iteration count (and is given the informed
        cost-to-go of the landing region); False when it stops at its first solution, and a
        leg runs it up to :data:`RESTARTS` times.
    """

    name: str
    ompl_class: str
    iterations_per_s: float
    anytime: bool
    sampled: bool = True
    needs_ompl: bool = True

    def iterations(self, time_s: float) -> int:
        """``time_s`` times :attr:`iterations_per_s`, at least 1."""
        return max(1, math.ceil(time_s * self.iterations_per_s))

    def make(self, geometric: Any, si: Any) -> Any:
        """The OMPL planner on the space information ``si``."""
        return getattr(geometric, self.ompl_class)(si)

    def plan_leg(
        self,
        index: BoxIndex,
        size_m: tuple[float, float, float],
        resolution_m: float,
        start_m: NDArray[np.float64],
        goal_m: NDArray[np.float64],
        landable: NDArray[np.bool_],
        settings: FlightSettings,
    ) -> FlightLeg:
        """:func:`plan_flight_leg` with this planner."""
        return plan_flight_leg(
            index, size_m, resolution_m, start_m, goal_m, landable, settings, planner=self
        )


@dataclass(frozen=True, eq=False)
class _Setup:
    """One leg's OMPL objects and the geometry its runs share."""

    base: Any
    pdef: Any
    planner: Any
    simplifier: Any
    index: BoxIndex
    landing: Landing
    air_goal: bool
    z_min: float
    res: float


def _set_up(
    index: BoxIndex,
    size_m: tuple[float, float, float],
    res: float,
    points: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    landable: NDArray[np.bool_],
    settings: FlightSettings,
    planner: OmplFlightPlanner,
) -> _Setup:
    """OMPL's problem of one leg from ``hover`` to the air goal or the landing region (the
    goal samples drawn from ``settings.seed``), its planner and simplifier
    (``points = (start, hover, goal)``)."""
    base, geometric, util = require_ompl()
    start, hover, goal = points
    z_min = min(res, size_m[2])
    air_goal = bool(goal[2] > 0.0)
    landing = Landing(index, landable, res, z_min)
    goals = [goal]
    if not air_goal:
        rng = np.random.default_rng(settings.seed)
        goals = goal_samples(rng, landable, res, start, goal, z_min)
        if not goals:
            raise NoPathError("no landable ground left beyond the explored regions")
    util.RNG.setSeed(int(settings.seed))
    space, si = space_information(base, index, size_m, z_min)
    pdef = base.ProblemDefinition(si)
    pdef.addStartState(state(space, hover))
    if air_goal:
        pdef.setGoalState(state(space, goal), 1e-9)
    else:
        pdef.setGoal(landing_region(base, si, cost_to_go(landing, planner.anytime), goals))
    pdef.setOptimizationObjective(base.PathLengthOptimizationObjective(si))
    ompl_planner = planner.make(geometric, si)
    ompl_planner.setProblemDefinition(pdef)
    ompl_planner.setup()
    simplifier = geometric.PathSimplifier(si)
    return _Setup(base, pdef, ompl_planner, simplifier, index, landing, air_goal, z_min, res)


def _takeoff(
    index: BoxIndex, start: NDArray[np.float64], z_min: float
) -> tuple[list[NDArray[np.float64]], NDArray[np.float64]]:
    """The leg's head (the start, then the climb to ``z_min`` from the ground) and the hover
    point OMPL plans from."""
    head = [start]
    hover = start.copy()
    if hover[2] < z_min:
        hover[2] = z_min
        if not index.segment_free(start, hover):
            raise NoPathError(f"no room to take off at {np.round(start, 3).tolist()}")
        head.append(hover)
    return head, hover


def _run(setup: _Setup, bound_s: float, count: int | None, counter: SolveCounter) -> Any:
    """One solve and its post-processing: ``(status, (length, points, landing cell) or None)``."""
    ptc = termination(setup.base, setup.planner, count, bound_s, counter)
    status = setup.planner.solve(ptc)
    if not setup.pdef.hasExactSolution():
        return status, None
    path = setup.pdef.getSolutionPath()
    setup.simplifier.simplifyMax(path)
    pts = np.array([xyz(path.getState(i)) for i in range(path.getStateCount())])
    pts = tighten_path(pts, setup.index, TIGHTEN_SPACING_CELLS * setup.res, TIGHTEN_ROUNDS)
    cell = None
    if not setup.air_goal:
        cut = cut_at_landing(pts, setup.landing, setup.res / 4)
        if cut is None:  # pragma: no cover - the path ends in the goal region
            return status, None
        pts, cell = cut
        pts = lower_landing(pts, setup.index, setup.z_min)
    return status, (flown_m(pts, setup.air_goal), pts, cell)


def _solve(
    setup: _Setup, settings: FlightSettings, planner: OmplFlightPlanner, counter: SolveCounter
) -> tuple[Any, tuple[float, NDArray[np.float64], tuple[int, int] | None] | None]:
    """The leg's runs (one for an anytime planner, up to :data:`RESTARTS` otherwise, module
    docstring): ``(last status, shortest run or None)``."""
    restarts = not planner.anytime
    count = settings.iterations()
    best = None
    status = None
    solving = 0.0  # wall time spent in OMPL's solves so far [s]
    for n in range(RESTARTS if restarts else 1):
        if n > 0:
            if counter.iterations > _RESTART_SHARE * count:
                break
            if solving >= settings.time_s:  # the upper bound: no time left to solve
                counter.timed_out = True
                break
            setup.planner.clear()
            setup.pdef.clearSolutionPaths()
        t_solve = time.perf_counter()
        status, run = _run(setup, settings.time_s - solving, None if restarts else count, counter)
        solving += time.perf_counter() - t_solve
        if run is not None and (best is None or run[0] < best[0]):
            best = run
    return status, best


def _refine(
    setup: _Setup, flown: NDArray[np.float64], cell: tuple[int, int] | None, bounds_m: NDArray
) -> tuple[NDArray[np.float64], tuple[int, int] | None]:
    """The kept run refined (module docstring): the flown points and the landing cell."""
    index, res = setup.index, setup.res
    spacing = TIGHTEN_SPACING_CELLS * res
    if setup.air_goal:
        return tighten_path(perturb(flown, index, None, bounds_m, res), index, spacing, 1), None
    for _ in range(_LANDING_ROUNDS):
        # the corners and the landing point moved where the flight is shorter, tightened
        # again, the landing point lowered: the path may now pass over an earlier
        # landable point, where it is cut again (Algorithm 1's rule)
        moved = perturb(flown, index, setup.landing, bounds_m, res)
        moved = lower_landing(
            tighten_path(moved, index, spacing, TIGHTEN_ROUNDS), index, setup.z_min
        )
        cut = cut_at_landing(moved, setup.landing, res / 4)
        if cut is not None and flown_m(cut[0], False) < flown_m(flown, False):
            flown, cell = cut
    return flown, cell


def plan_flight_leg(
    index: BoxIndex,
    size_m: tuple[float, float, float],
    resolution_m: float,
    start_m: NDArray[np.float64],
    goal_m: NDArray[np.float64],
    landable: NDArray[np.bool_],
    settings: FlightSettings,
    planner: OmplFlightPlanner | None = None,
) -> FlightLeg:
    """Plan one flight leg (module docstring) with OMPL.

    Parameters
    ----------
    index : BoxIndex
        The grown obstacles.
    size_m : (3,) float
        World extent [m].
    resolution_m : float
        Ground cell edge [m]; also the lowest flight altitude ``z_min``.
    start_m : (3,) float
        Take-off point on the ground (``z = 0``) or a hovering start [m].
    goal_m : (3,) float
        The mission goal [m]; a goal with ``z > 0`` is the leg's goal, otherwise the leg lands
        over ``landable``.
    landable : (nx, ny) bool array
        Ground cells the leg may land on.
    settings : FlightSettings
    planner : OmplFlightPlanner, optional
        Default: the one registered as ``settings.planner``.

    Raises
    ------
    NoPathError
        When the obstacles seal the start off (:func:`~.reach.sealed_off`), when there is
        nowhere to land, or when OMPL finds no path within ``settings.time_s``.
    """
    if planner is None:
        found = settings.flight_planner()
        if not isinstance(found, OmplFlightPlanner):
            raise ValueError(f"flight planner {settings.planner!r} is not an OMPL planner")
        planner = found
    t0 = time.perf_counter()
    res = resolution_m
    z_min = min(res, size_m[2])
    start = np.asarray(start_m, dtype=float)
    goal = np.asarray(goal_m, dtype=float)
    air_goal = bool(goal[2] > 0.0)
    bounds_m = np.array([[0.0, 0.0, z_min], [size_m[0], size_m[1], size_m[2]]])
    head, hover = _takeoff(index, start, z_min)
    if sealed_off(index, size_m, res, hover, goal, landable):
        where = "the goal" if air_goal else "every cell it may land on"
        raise NoPathError(
            f"the {settings.planner} flight from {np.round(start, 3).tolist()} found no path "
            f"within planner.flight_time_s = {settings.time_s:g} s (not run: the obstacles "
            f"seal the start off from {where}, on the voxel grid: no path exists)"
        )
    setup = _set_up(index, size_m, res, (start, hover, goal), landable, settings, planner)
    counter = SolveCounter()
    status, best = _solve(setup, settings, planner, counter)
    if best is None:
        raise NoPathError(
            f"the {settings.planner} flight from {np.round(start, 3).tolist()} found no path "
            f"within planner.flight_time_s = {settings.time_s:g} s "
            f"({status.asString() if status is not None else 'not run'}); sampling is not "
            "complete, so a larger budget or flight: astar may still find one"
        )
    flown, cell = _refine(setup, best[1], best[2], bounds_m)
    if air_goal:
        points = np.vstack([*head, flown[1:]])
    else:
        touch = np.array([flown[-1, 0], flown[-1, 1], 0.0])
        points = np.vstack([*head, flown[1:], touch])
    leg = FlightLeg(points, cell, 0.0)
    return replace(
        leg,
        time_s=time.perf_counter() - t0,
        iterations=counter.iterations,
        timed_out=counter.timed_out,
    )
