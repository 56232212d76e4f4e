"""One optimal search over (cell, mode) states: the cheapest walk/fly route for an objective.

The paper's Algorithm 1 (Section IV) is greedy: a 2D A* first (lines 1-8), then a 3D A* from
the explored ground cell nearest the goal that lands as soon as it can (lines 9-14). It never
weighs a short hop against a long walk around, nor where taking off is cheapest. Here one A*
searches the whole bi-modal graph at once and minimises the objective's cost exactly
(:mod:`.costs`):

* **Walk states**: the free ground cells (k = 0), 8-connected in the plane, diagonal moves only
  when both orthogonal neighbours are free (no corner cutting). Position: the cell centre at
  z = 0.
* **Fly states**: the free cells with k >= 1, 26-connected; a move is allowed only when every
  cell of the unit box it spans is free (no corner cutting). Position: the cell centre.
* **Mode switches**: take-off from a free ground cell (i, j, 0) to the free air cell above it
  (i, j, 1), a vertical climb of 1.5 cells plus the fixed take-off cost; landing the other way.

Since walking happens only on k = 0 and flying only on k >= 1, a state is just a cell: its
layer tells the mode. The heuristic is ``heuristic_per_m * |p - goal|`` (admissible and
consistent, :class:`~.costs.EdgeCosts`), so the first time the goal is popped its cost is
optimal on this graph (up to the tie-break towards the start-goal line: a key offset of at most
1e-9 of a cell's cost per cell of cross-track distance, which makes equal-cost grid paths hug
the line so that they shortcut well). The kernel runs in numba with no Python per node (the
binary heap with lazy deletion of :mod:`.heap` over flat cell indices).

*Heuristic.* Let ``F(d)`` be the cost of flying the straight displacement ``d`` (the edge
cost of :class:`~.costs.EdgeCosts`: a seminorm of ``d`` plus the climb, hence subadditive).
When walking costs at least as much per metre as level flight (true for all three objectives
with the default robot: 1025 vs 773 J/m, 11.8 vs 0.5 s/m, 1 vs 1 m/m), every route from p costs
at least ``F(goal - p)`` plus the switches it cannot avoid: an air state bound for a ground goal
must land (``L + F``); a ground state either walks all the way (``>= walk_per_m * |dh|``) or takes
off and lands at least once (``T + L + F``), so ``h = min(walk_per_m |dh|, T + L + F)``. Each
term is consistent over every edge type, and so is their minimum. Otherwise the bound falls
back to ``heuristic_per_m * |goal - p|`` with the same switch terms. The switch terms matter: a
pure distance-rate heuristic leaves the fixed take-off and landing costs (12 kJ for energy) out
of the estimate and A* then floods nearly every air cell before the goal.

After the search, :mod:`.shortcut` (on by default, ``planner.shortcut``) removes the grid
zig-zags; shortcutting never raises the cost (the cost of a flight piece is a seminorm of its
displacement plus the climb, so a straight line is never dearer than the path it replaces).

:class:`OptimalPlanner` is this search as the ``energy`` / ``time`` / ``distance`` planner
(:mod:`.base`); :class:`~.modal.ModalSearch` and :func:`~.modal.modal_search` (:mod:`.modal`,
re-exported here) are the search itself.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError
from morphomove.planning.base import Planner
from morphomove.planning.costs import (
    EdgeCosts,
    edge_costs,
    energy_model,
    estimate_plan,
    objective_weights,
)
from morphomove.planning.modal import ModalResult, ModalSearch, lattice_gauge_vertices, modal_search
from morphomove.planning.plan import Plan
from morphomove.planning.problem import (
    PlanningProblem,
    Repair,
    resume_route,
    robot_cell,
    warm_up_problem,
)
from morphomove.planning.repair import repair_path
from morphomove.planning.shortcut import shortcut_segments

__all__ = [
    "DISTANCE_PLANNER",
    "ENERGY_PLANNER",
    "TIME_PLANNER",
    "ModalResult",
    "ModalSearch",
    "OptimalPlanner",
    "lattice_gauge_vertices",
    "modal_search",
]


class OptimalPlanner(Planner):
    """The optimal (cell, mode) search as the planner of one objective (module docstring).

    ``OptimalPlanner("energy")``, ``("time")`` and ``("distance")`` are registered under their
    objective's name. Plans are shortcut on the problem's map when ``problem.shortcut``
    (:mod:`.shortcut`); :attr:`Plan.extras` holds the plan's cost under the energy model
    (``energy_j``, ``time_s``, ...), ``search_cost`` (the objective's optimum on the grid) and
    ``shortcut``. The repair is the local repair of :mod:`.repair` (:func:`~.repair.repair_path`:
    search near the break and splice, a search from scratch as the fall-back).

    The work arrays of the search (``(nx*ny*nz,)`` each, :class:`ModalSearch`) are kept per
    thread for the last grid shape, so a mission's repairs do not allocate them again.
    """

    def __init__(self, objective: str) -> None:
        objective_weights(objective)  # ValueError for an objective without a cost
        self.name = objective
        self._local = threading.local()
        self._warm = False

    def _search(self, shape: tuple[int, int, int]) -> ModalSearch:
        search: ModalSearch | None = getattr(self._local, "search", None)
        if search is None or search.shape != shape:
            search = ModalSearch(shape)
            self._local.search = search
        return search

    def _costs(self, problem: PlanningProblem) -> EdgeCosts:
        return edge_costs(energy_model(problem.params), self.name)

    def plan(self, problem: PlanningProblem) -> Plan:
        """The optimal plan for the objective: ``start_m`` / ``goal_m`` with z = 0 (or in a
        ground cell) are walk states, higher ones fly states.

        Raises
        ------
        NoPathError
            When the goal cannot be reached even by flying.
        """
        t0 = time.perf_counter()
        model = energy_model(problem.params)
        costs = edge_costs(model, self.name)
        grid = problem.grid
        start = grid.world_to_cell(problem.start_m)
        goal = grid.world_to_cell(problem.goal_m)
        occ = np.array(grid.occupied, dtype=bool, order="C")  # writable: one kernel type
        result = self._search(grid.shape).search(occ, grid.resolution_m, start, goal, costs)
        if not result.found:
            raise NoPathError(
                f"no route from start {tuple(problem.start_m)} to goal {tuple(problem.goal_m)}, "
                f"not even by flying ({result.expanded} states explored)"
            )
        plan = self.follow_cells(problem, result.path, result.expanded, 0.0)
        plan = replace(plan, planning_time_s=time.perf_counter() - t0)
        return plan.with_extras(
            {
                **estimate_plan(plan, model).to_json(),
                "search_cost": float(result.cost),
                "shortcut": bool(problem.shortcut),
            }
        )

    def follow_cells(
        self, problem: PlanningProblem, cells: NDArray[np.int64], expanded: int, time_s: float
    ) -> Plan:
        """The plan along ``cells``, shortcut on ``problem.grid`` when ``problem.shortcut``."""
        plan = Plan.from_cells(cells, problem.grid.resolution_m, expanded, time_s, self.name)
        if problem.shortcut:
            plan = replace(plan, segments=shortcut_segments(plan.segments, problem.grid))
        return plan

    def repair(self, problem: PlanningProblem, previous: Plan) -> Repair:
        """Local repair of the route the robot resumes (:func:`~.base.resume_route`) on the
        updated map: ``intact``, ``repair`` or ``scratch`` as :func:`~.repair.repair_path`
        decides (``none`` when the robot's own cell is occupied). A plan without cells is
        planned again from scratch (:meth:`Planner.repair`)."""
        t0 = time.perf_counter()
        grid = problem.grid
        if previous.cells is None or grid.occupied[robot_cell(grid, problem.start_m)]:
            return super().repair(problem, previous)
        path = resume_route(grid, previous.cells, problem.start_m)
        occ = np.array(grid.occupied, dtype=bool, order="C")
        search = self._search(grid.shape)
        rep = repair_path(search, occ, grid.resolution_m, path, 0, self._costs(problem))
        if not rep.found:
            return Repair(None, rep.method, rep.expanded, time.perf_counter() - t0)
        plan = self.follow_cells(problem, rep.path, rep.expanded, rep.time_s)
        return Repair(plan, rep.method, rep.expanded, time.perf_counter() - t0)

    def warm_up(self) -> None:
        """Load the search, repair and shortcut kernels once, on a tiny world (a first plan,
        then a repair round a wall across it)."""
        if self._warm:
            return
        problem, _ = warm_up_problem(wall=False)
        first = self.plan(problem)
        blocked, _ = warm_up_problem(wall=True)
        self.repair(replace(problem, grid=blocked.grid), first)
        self._warm = True


ENERGY_PLANNER = OptimalPlanner("energy")
"""The ``energy`` objective (:data:`morphomove.roles.PLANNERS`)."""
TIME_PLANNER = OptimalPlanner("time")
"""The ``time`` objective."""
DISTANCE_PLANNER = OptimalPlanner("distance")
"""The ``distance`` objective."""
