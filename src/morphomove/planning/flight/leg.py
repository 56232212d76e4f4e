"""One flight leg of Algorithm 1 (its flight phase, lines 19-29, kept), planned with OMPL.

* **Take-off**: a vertical climb from the take-off point on the ground ``(x0, y0, 0)`` to
  ``(x0, y0, z_min)``, ``z_min`` = one cell edge (the bottom of the grid's first flight layer
  ``k = 1``); OMPL plans from there (:mod:`.space`).
* **Goal**: the goal itself for a goal in the air; otherwise the landing region
  (:mod:`.landing`).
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

import time
from dataclasses import dataclass, replace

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
from morphomove.planning.flight.planners import (
    FlightSettings,
    SolveCounter,
    make_planner,
    termination,
)
from morphomove.planning.flight.refine import (
    TIGHTEN_ROUNDS,
    TIGHTEN_SPACING_CELLS,
    flown_m,
    perturb,
    tighten_path,
)
from morphomove.planning.flight.space import require_ompl, space_information, state, xyz
from morphomove.world.spatial import BoxIndex

__all__ = ["RESTARTS", "FlightLeg", "plan_flight_leg"]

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
"""Rounds of landing-point lowering and tightening after the first cut (the second gains
less than 1 % of the first on the compare suite's flights)."""


@dataclass(frozen=True, eq=False)
class FlightLeg:
    """One planned flight.

    Attributes
    ----------
    points : (K, 3) float array [m]
        From the take-off point on the ground (or the hovering start) through the climb, the
        simplified path and the descent to the landing point on the ground (or the air goal).
    landing_cell : (2,) int tuple or None
        The ground cell landed in (the walk resumes at its centre); None when the leg ends at
        an air goal.
    time_s : float
        Wall time of the leg [s].
    iterations : int
        Iterations of OMPL's solves (evaluations of their termination conditions).
    timed_out : bool
        True when a wall-clock bound rather than the iteration count stopped a solve or the
        RRT-Connect restarts: then the leg depends on the machine's speed.
    """

    points: NDArray[np.float64]
    landing_cell: tuple[int, int] | None
    time_s: float
    iterations: int = 0
    timed_out: bool = False


def plan_flight_leg(
    index: BoxIndex,
    size_m: tuple[float, float, float],
    resolution_m: float,
    start_m: NDArray[np.float64],
    goal_m: NDArray[np.float64],
    landable: NDArray[np.bool_],
    settings: FlightSettings,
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

    Raises
    ------
    NoPathError
        When there is nowhere to land, or OMPL finds no path within ``settings.time_s``.
    """
    base, geometric, util = require_ompl()
    t0 = time.perf_counter()
    res = resolution_m
    z_min = min(res, size_m[2])
    start = np.asarray(start_m, dtype=float)
    goal = np.asarray(goal_m, dtype=float)
    air_goal = goal[2] > 0.0
    landing = Landing(index, landable, res, z_min)
    bounds_m = np.array([[0.0, 0.0, z_min], [size_m[0], size_m[1], size_m[2]]])

    head = [start]
    hover = start.copy()
    if hover[2] < z_min:
        hover[2] = z_min
        if not index.segment_free(start, hover):
            raise NoPathError(f"no room to take off at {np.round(start, 3).tolist()}")
        head.append(hover)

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
        informed = settings.planner != "rrt-connect"
        pdef.setGoal(landing_region(base, si, cost_to_go(landing, informed), goals))
    pdef.setOptimizationObjective(base.PathLengthOptimizationObjective(si))
    planner = make_planner(geometric, settings.planner, si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    simplifier = geometric.PathSimplifier(si)
    restarts = settings.planner == "rrt-connect"
    count = settings.iterations()
    counter = SolveCounter()
    spacing = TIGHTEN_SPACING_CELLS * res
    # the best run's path (cut at its landing point) and its flown length with the descent
    best: tuple[float, NDArray[np.float64], tuple[int, int] | None] | None = None
    status = None
    solving = 0.0  # wall time spent in OMPL's solves so far [s]
    for n in range(RESTARTS if restarts else 1):
        if n > 0:
            if counter.iterations > _RESTART_SHARE * count:
                break
            if solving >= settings.time_s:  # the upper bound: no time left to solve
                counter.timed_out = True
                break
            planner.clear()
            pdef.clearSolutionPaths()
        bound = settings.time_s - solving
        ptc = termination(base, planner, None if restarts else count, bound, counter)
        t_solve = time.perf_counter()
        status = planner.solve(ptc)
        solving += time.perf_counter() - t_solve
        if not pdef.hasExactSolution():
            continue
        path = pdef.getSolutionPath()
        simplifier.simplifyMax(path)
        pts = np.array([xyz(path.getState(i)) for i in range(path.getStateCount())])
        pts = tighten_path(pts, index, spacing, TIGHTEN_ROUNDS)
        cell = None
        if not air_goal:
            cut = cut_at_landing(pts, landing, res / 4)
            if cut is None:  # pragma: no cover - the path ends in the goal region
                continue
            pts, cell = cut
            pts = lower_landing(pts, index, z_min)
        length = flown_m(pts, air_goal)
        if best is None or length < best[0]:
            best = (length, pts, cell)
    if best is None:
        raise NoPathError(
            f"the {settings.planner} flight from {np.round(start, 3).tolist()} found no path "
            f"within planner.flight_time_s = {settings.time_s:g} s "
            f"({status.asString() if status is not None else 'not run'}); sampling is not "
            "complete, so a larger budget or flight: astar may still find one"
        )
    _, flown, cell = best
    if air_goal:
        flown = tighten_path(perturb(flown, index, None, bounds_m, res), index, spacing, 1)
        leg = FlightLeg(np.vstack([*head, flown[1:]]), None, 0.0)
    else:
        assert cell is not None
        for _ in range(_LANDING_ROUNDS):
            # the corners and the landing point moved where the flight is shorter, tightened
            # again, the landing point lowered: the path may now pass over an earlier
            # landable point, where it is cut again (Algorithm 1's rule)
            moved = perturb(flown, index, landing, bounds_m, res)
            moved = lower_landing(tighten_path(moved, index, spacing, TIGHTEN_ROUNDS), index, z_min)
            cut = cut_at_landing(moved, landing, res / 4)
            if cut is not None and flown_m(cut[0], False) < flown_m(flown, False):
                flown, cell = cut
        touch = np.array([flown[-1, 0], flown[-1, 1], 0.0])
        leg = FlightLeg(np.vstack([*head, flown[1:], touch]), cell, 0.0)
    return replace(
        leg,
        time_s=time.perf_counter() - t0,
        iterations=counter.iterations,
        timed_out=counter.timed_out,
    )
