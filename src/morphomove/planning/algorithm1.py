"""The paper's bi-modal (walk / fly) planner, Algorithm 1 of Section IV-A.

Walking is always preferred; the robot flies only where walking cannot get through. In the
paper's words: "if there is a path [...] in the 2D plane, then the MorphoGear prefers to use it
via ground locomotion", otherwise the point "closest to the goal position [...] using a
Euclidean distance function" becomes the "initial point for 3D search", and "at each iteration
of path finding in 3D, the algorithm checks for the possibility to land, i.e., move down in the
vertical axis (Z). If there is a possibility to go down in Z, it is bound to go down, and then
find the path to the goal".

The procedure (line numbers of Algorithm 1, ``end if`` / ``end while`` lines counted)
-------------------------------------------------------------------------------------
1. **Ground search** (lines 1-10): 2D A*, 8-connected, on the walkable ground layer
   (:attr:`VoxelGrid.ground_free`, ``k = 0``) from the current ground cell to the goal's cell.
   Found: the walk to the goal ends the plan.
2. **Take-off point** (lines 11-18): otherwise the search has exhausted its open list, so its
   closed set is the whole ground region reachable on foot. Its cell nearest (Euclidean, the
   paper's ``dist``) to the goal is the take-off point; a second 2D A* gives the walk there.
   Ties go to the first cell in C order of the grid (deterministic).
3. **Flight** (lines 19-29): 3D A*, 26-connected, from the take-off cell to the goal. It ends at
   the goal, or at the *first expanded* node where "moving down is possible" (the ``stop`` mask
   of :func:`~morphomove.planning.astar.astar_3d`), then descends vertically to the ground.
4. **Resume** (line 28, "add downward position to open list"): the ground search restarts from
   the landing cell, and steps 1-4 repeat for every barrier on the way.

Decisions the paper leaves open (taken as the authors evidently meant)
----------------------------------------------------------------------
* **"Possibility to move downwards"**: an air node (``k >= 1``) whose column straight down to
  the ground is free, above a free ground cell **not explored by any earlier ground search**.
  The second condition makes the robot land beyond the barrier, never back where it took off
  (the region it came from is explored, so landing there could only lead to the same take-off
  again). Because landing nodes are right behind the obstacle's top edge, the robot lands "as
  soon as the obstacle is cleared" (paper Sec. IV-A and the Fig. 4 mission).
* **"Explored" ground** is the union of the ground regions the robot has walked in, each one the
  4-connected component of free ground cells (``scipy.ndimage.label``). For a failed 2D search
  this *is* its closed set: an 8-connected move without corner cutting needs both orthogonal
  neighbours free, so 8-connected-without-corner-cutting regions are exactly 4-connected
  components, and a failed A* closes every cell it can reach. Using the component also covers
  the one case where the search succeeds and the robot flies on (a goal in the air).
* **The 3D search space** is every free air cell (``k >= 1``) plus the explored ground cells
  (``k = 0``) plus the goal cell. The take-off cell is a ground cell, so the flight begins with
  a climb from it (vertical unless A* finds a diagonal climb as short); walking stretches that
  A* may put into the 3D path (moves between two ground cells) are returned as walk segments.
  Unexplored ground is left out so that the only way into a new ground region is a landing.
* **Completeness** (why a failed 3D search means "no path at all", :class:`NoPathError`, exit
  code 3): the take-off cell is connected to the start through explored ground and earlier
  flights, all inside the 3D search space, so that search reaches everything the robot can
  reach without entering an unexplored ground region. A route to the goal would either reach
  the goal there (the search finds it) or enter an unexplored ground cell ``u`` from an air
  cell ``a`` at ``k = 1`` (explored regions are closed under walking). No corner cutting makes
  the ground cell under ``a`` free and 4-connected to ``u`` through the move's free box, hence
  unexplored, so ``a`` is a landing node and the search would have stopped there (below an air
  goal, where landing is switched off, the free climb from ``a`` reaches the goal instead).
  Each landing opens a new ground region, so the loop ends after at most one round per region.
* **Start in the air** (``start`` in a cell with ``k >= 1``): the robot is hovering; the plan
  begins with the flight phase, which lands at once where the column below is free.
* **Goal in the air** (``k >= 1``): the ground search aims at the cell below the goal; reaching
  it, the robot takes off there (the nearest explored cell to the goal) and the flight ends at
  the goal. If that ground cell is occupied (a goal on top of a box), the take-off point is the
  explored cell nearest to the goal.
* **Touch-and-go**: Algorithm 1 lands wherever it can, even in a small unexplored pocket from
  which the ground search then takes off again at once. Such a landing-and-take-off is kept as
  a zero-length walk segment, so fly segments touch the ground only at their two ends. Below an
  air goal, where the climb to it is free, the robot never lands (it would only climb again).
* **Points**: cell centres, ground cells projected to ``z = 0`` (the ``plan --json``
  contract). The first point is the start cell's centre, the last the goal cell's centre (both
  at ``z = 0`` when on the ground); a start and goal in the same cell give a one-point walk.
  A move between two ground cells is walked, any other move is flown, so the take-off and
  landing junctions lie on the ground at ``z = 0``. Consecutive segments of one mode are merged.
* ``expanded_nodes`` sums the expansions of every search run, the walks to take-off points
  included; ``planning_time_s`` is the wall time of :func:`plan_bimodal_grid`
  (``time.perf_counter``), grid construction excluded.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError
from morphomove.planning.astar import astar_3d
from morphomove.planning.base import (
    GROUND_Z_M,
    Planner,
    PlanningProblem,
    Repair,
    warm_up_problem,
)
from morphomove.planning.ground_phase import Cell, ground_components, ground_phase
from morphomove.planning.plan import Plan, drop_repeated_cells
from morphomove.planning.repair import rest_of_route, route_is_free, with_revealed
from morphomove.planning.sampled import plan_bimodal_sampled, plan_gridless
from morphomove.world.grid import VoxelGrid

__all__ = [
    "PAPER_PLANNER",
    "Algorithm1Planner",
    "plan_bimodal_grid",
    "plan_bimodal_sampled",
    "plan_gridless",
]


def _lift(path2: NDArray[np.int64]) -> NDArray[np.int64]:
    """``(K, 2)`` ground cells -> ``(K, 3)`` cells with ``k = 0``."""
    return np.column_stack([path2, np.zeros(len(path2), np.int64)])


@dataclass(frozen=True, eq=False)
class _FlightVolume:
    """The grid's fixed masks of the flight phase: the free cells, the air layers (``k >= 1``)
    and ``column_free[i, j, k]`` (cells ``(i, j, 0..k)`` all free: a descent is possible)."""

    free: NDArray[np.bool_]
    air: NDArray[np.bool_]
    is_air: NDArray[np.bool_]
    column_free: NDArray[np.bool_]

    @classmethod
    def of(cls, free: NDArray[np.bool_]) -> _FlightVolume:
        air = free.copy()
        air[:, :, 0] = False
        is_air = np.zeros(free.shape[2], dtype=bool)
        is_air[1:] = True
        return cls(free, air, is_air, np.logical_and.accumulate(free, axis=2))

    def search_space(
        self, ground: NDArray[np.bool_], explored: NDArray[np.bool_], cur: Cell, g: Cell
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """The free mask of the flight search from ``cur`` (the air, and the explored ground)
        and its stop mask: the air above unexplored ground with a free descent (lines 23-26)."""
        space = self.air | (explored[:, :, None] & ~self.is_air[None, None, :])
        space[g] = True
        space[cur] = True
        unexplored = ground & ~explored
        stop = self.column_free & unexplored[:, :, None] & self.is_air[None, None, :]
        if g[2] > 0:
            # never land right below an air goal just to climb again: no landing in the goal's
            # column wherever a straight climb to the goal is free (so completeness holds)
            col = self.free[g[0], g[1], : g[2] + 1]
            clear_up = np.logical_and.accumulate(col[::-1])[::-1]
            stop[g[0], g[1], : g[2] + 1] &= ~clear_up
        return space, stop


def plan_bimodal_grid(grid: VoxelGrid, start_m: Sequence[float], goal_m: Sequence[float]) -> Plan:
    """Algorithm 1 on a voxel grid: walk where possible, fly over what cannot be walked around.

    Parameters
    ----------
    grid : VoxelGrid
        Occupancy (obstacles already inflated).
    start_m, goal_m : (3,) float
        Start and goal positions [m], inside the world and in free cells (the scenario loader
        guarantees both).

    Returns
    -------
    Plan
        Walk / fly segments (module docstring for the conventions), ``objective="paper"``.

    Raises
    ------
    NoPathError
        When no route exists, not even by flying (the flight search from a take-off point
        exhausted its open list; complete, see the module docstring).
    Notes
    -----
    Its rounds follow Algorithm 1's listing (the line numbers in the comments), ground phase
    (:func:`~.ground_phase.ground_phase`, shared with :func:`plan_bimodal_sampled`) then
    flight phase.
    """
    t0 = time.perf_counter()
    res = grid.resolution_m
    ground = grid.ground_free
    s = grid.world_to_cell(start_m)
    g = grid.world_to_cell(goal_m)
    labels = ground_components(ground)
    explored = np.zeros(ground.shape, dtype=bool)
    volume = _FlightVolume.of(grid.free)
    pieces: list[NDArray[np.int64]] = [np.asarray([s], dtype=np.int64)]
    expanded = 0
    cur: Cell = s
    # every round opens a new ground region (or ends), so this bound is never reached
    for _ in range(int(labels.max()) + 2):
        if cur[2] == 0:
            # ---- ground phase (Algorithm 1, lines 1-18)
            here = (cur[0], cur[1])
            explored |= labels == labels[here]
            walk = ground_phase(ground, labels, here, g, res)
            expanded += walk.expanded
            pieces.extend(_lift(p) for p in walk.walks)
            if walk.reached and g[2] == 0:
                break  # walked to the goal
            cur = (walk.takeoff[0], walk.takeoff[1], 0)

        # ---- flight phase (lines 19-29)
        space, stop = volume.search_space(ground, explored, cur, g)
        r3 = astar_3d(space, cur, g, 26, res, stop)
        expanded += r3.expanded
        if not r3.found:
            raise NoPathError(
                f"no path from start {_fmt(start_m)} to goal {_fmt(goal_m)}, not even by "
                f"flying: the flight search from take-off cell {cur} reached neither the goal "
                "nor a place to land beyond the obstacles"
            )
        pieces.append(r3.path)
        end = tuple(int(v) for v in r3.path[-1])
        if end == g:
            break
        # land: vertical descent from the landing node (line 28)
        i, j, k = end
        pieces.append(np.column_stack([np.full(k, i), np.full(k, j), np.arange(k - 1, -1, -1)]))
        cur = (i, j, 0)
    else:  # pragma: no cover - excluded by the argument in the module docstring
        raise RuntimeError("bi-modal planner did not terminate")

    route = drop_repeated_cells(np.concatenate(pieces, axis=0).astype(np.int64))
    return Plan.from_cells(
        route, res, expanded, time.perf_counter() - t0, "paper", touch_and_go=True
    )


def _fmt(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in p) + ")"


class Algorithm1Planner(Planner):
    """The paper's Algorithm 1 as the ``paper`` planner (:func:`plan_bimodal_grid`).

    Its repair is the default one (:meth:`Planner.repair`; with sampled flights the same rule
    on the exact boxes, :meth:`repair`): Algorithm 1 is a procedure (walk where possible, fly
    from the explored ground cell nearest the goal, land as soon as possible), not the minimum
    of a cost, so there is nothing to repair against. The rest of
    its route is kept while it stays free, otherwise Algorithm 1 runs again from the robot's
    cell on the updated map, so a ``paper`` mission always follows what Algorithm 1 plans for
    what the robot knows. From a hovering robot (a sighting in flight) the new plan begins with
    the flight phase and lands at the first cell it can (paper Sec. IV-A: "it is bound to go
    down"). Plans are not shortcut (``problem.shortcut`` does not apply).
    """

    name = "paper"
    plans_flight_legs = True

    def __init__(self) -> None:
        self._warm = False

    def plan(self, problem: PlanningProblem) -> Plan:
        """Algorithm 1 on ``problem.grid``: :func:`plan_bimodal_grid` for
        ``problem.flight.planner == "astar"``, else :func:`plan_bimodal_sampled` with the
        flights against ``problem.index``."""
        if not problem.flight.sampled:
            return plan_bimodal_grid(problem.grid, problem.start_m, problem.goal_m)
        index = problem.index
        if index is None:
            raise ValueError("a sampling-based flight needs the problem's box index")
        return plan_bimodal_sampled(
            problem.grid, index, problem.start_m, problem.goal_m, problem.flight
        )

    def repair(self, problem: PlanningProblem, previous: Plan) -> Repair:
        """:meth:`Planner.repair`; for a sampling-based ``problem.flight``, the same rule with
        the same flight planner on the updated map.

        The revealed obstacles (``problem.revealed``) join the box index and the grid
        (:func:`~morphomove.planning.repair.with_revealed`). While the previous plan is free on
        them (walks on the grid, flights exactly against the index,
        :func:`~morphomove.planning.repair.route_is_free`) its rest from the robot's position
        is kept (``intact``, :func:`~morphomove.planning.repair.rest_of_route`); otherwise
        Algorithm 1 runs again from the robot's cell (``scratch``) with its flight legs planned
        by ``problem.flight`` against the extended index (:func:`plan_bimodal_sampled`).
        """
        if not problem.flight.sampled:
            return super().repair(problem, previous)
        t0 = time.perf_counter()
        if problem.index is None:
            raise ValueError("a sampling-based flight needs the problem's box index")
        grid, index = with_revealed(problem.grid, problem.index, problem.revealed)
        start = problem.start_m
        standing = start[2] <= GROUND_Z_M
        if standing:
            start = (start[0], start[1], 0.0)
            i, j, _ = grid.world_to_cell(start)
            blocked = bool(grid.occupied[i, j, 0])
        else:
            blocked = not index.point_free(start)
        if blocked:  # the robot's own place is occupied on the updated map
            return Repair(None, "none", 0, time.perf_counter() - t0)
        if route_is_free(previous, grid, index):
            kept = rest_of_route(previous, problem.start_m)
            return Repair(kept, "intact", 0, time.perf_counter() - t0)
        try:
            plan = plan_bimodal_sampled(grid, index, start, problem.goal_m, problem.flight)
        except NoPathError:
            return Repair(None, "scratch", 0, time.perf_counter() - t0)
        return Repair(plan, "scratch", plan.expanded_nodes, time.perf_counter() - t0)

    def follow_cells(
        self, problem: PlanningProblem, cells: NDArray[np.int64], expanded: int, time_s: float
    ) -> Plan:
        """The plan along ``cells`` with Algorithm 1's conversion (touch-and-go kept)."""
        return Plan.from_cells(
            cells, problem.grid.resolution_m, expanded, time_s, self.name, touch_and_go=True
        )

    def warm_up(self) -> None:
        """Load the A* and repair kernels once, on a tiny world with a wall to get round."""
        if self._warm:
            return
        self.repair(*warm_up_problem(wall=True))
        self._warm = True


PAPER_PLANNER = Algorithm1Planner()
"""The ``paper`` objective (:data:`morphomove.roles.PLANNERS`)."""
