"""The planner role: :class:`Planner` (plan, repair) on a :class:`PlanningProblem`, one registry.

A planner turns a problem (the map as known, start, goal, robot) into a :class:`Plan` and, once
the map has changed under a mission, repairs its previous plan from where the robot is now
(:meth:`Planner.repair`, a :class:`Repair`). Planners are registered by name; the names are the
values of ``planner.objective`` in a scenario file and of the CLI's ``--objective``, so a new
planner is one new module and one :func:`register_planner` call::

    from morphomove.planning.base import Planner, register_planner

    class Straight(Planner):
        name = "straight"
        def plan(self, problem): ...          # a Plan, or raise NoPathError

    register_planner("straight", Straight())

The built-in planners are lazy entries of :data:`morphomove.roles.PLANNERS`, imported the
first time they are asked for: ``paper``, the paper's Algorithm 1
(:data:`~morphomove.planning.algorithm1.PAPER_PLANNER`), and ``energy``, ``time`` and
``distance``, the optimal (cell, mode) search
(:class:`~morphomove.planning.optimal.OptimalPlanner`).
This module imports no compiled kernel: numba loads when a built-in planner is first used.

The problem and repair types live in :mod:`.problem` (re-exported here), below every planner.
A name is checked when it is looked up (:func:`get_planner`, which :func:`plan` calls), with
the registry's one unknown-name error on key ``planner.objective``.
"""

from __future__ import annotations

import abc
import time
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.errors import ArgumentError, ScenarioError
from morphomove.planning.costs import plan_extras
from morphomove.planning.flight.space import require_ompl
from morphomove.planning.plan import Plan
from morphomove.planning.problem import (
    GROUND_Z_M,
    PlanningProblem,
    Repair,
    resume_route,
    robot_cell,
    warm_up_problem,
)
from morphomove.planning.replan import keep_or_replan, replan_from_cell
from morphomove.registry import Registry
from morphomove.world.scenario import Scenario

__all__ = [
    "GROUND_Z_M",
    "Planner",
    "PlanningProblem",
    "Repair",
    "get_planner",
    "plan",
    "planner_names",
    "register_planner",
    "resume_route",
    "robot_cell",
    "warm_up_problem",
]


class Planner(abc.ABC):
    """A planner: :meth:`plan` a problem; :meth:`repair` a plan once the map has changed.

    Subclasses set :attr:`name` and implement :meth:`plan`; :meth:`repair`,
    :meth:`follow_cells` and :meth:`warm_up` have defaults.
    """

    name: str
    """The registered name, also :attr:`Plan.objective` of the plans."""

    plans_flight_legs: bool = False
    """True when the planner plans its flights leg by leg with the problem's flight planner
    (``planner.flight``, :attr:`PlanningProblem.flight`), as Algorithm 1 does; a planner that
    searches walking and flying together on the grid leaves it False, and :func:`plan` then
    refuses a sampling-based ``planner.flight``."""

    @abc.abstractmethod
    def plan(self, problem: PlanningProblem) -> Plan:
        """A plan from ``problem.start_m`` to ``problem.goal_m`` on ``problem.grid``.

        Raises
        ------
        NoPathError
            When no route exists, not even by flying.
        """

    def follow_cells(
        self, problem: PlanningProblem, cells: NDArray[np.int64], expanded: int, time_s: float
    ) -> Plan:
        """The plan that follows the cell route ``cells`` on ``problem.grid`` (what an intact
        repair keeps). Default: :meth:`Plan.from_cells`."""
        return Plan.from_cells(cells, problem.grid.resolution_m, expanded, time_s, self.name)

    def repair(self, problem: PlanningProblem, previous: Plan) -> Repair:
        """Repair ``previous`` on the updated map ``problem.grid`` from ``problem.start_m``,
        where the robot is now.

        Default: the robot resumes ``previous``'s route (:func:`resume_route`); while that is
        free (every cell and the box of every move, :func:`~.replan.first_blocked_move`) it is
        kept (``intact``, :meth:`follow_cells`), otherwise the planner plans again from the
        robot's cell (``scratch``; :meth:`plan` from the cell's point, its expansions counted,
        0 when it finds no route). A plan without :attr:`Plan.cells` is always planned again.
        A robot whose own cell is occupied gets ``Repair(None, "none", 0, ...)``.
        """
        t0 = time.perf_counter()
        grid = problem.grid
        here = robot_cell(grid, problem.start_m)
        if grid.occupied[here]:
            return Repair(None, "none", 0, time.perf_counter() - t0)

        def replan(start_m: tuple[float, float, float]) -> Plan:
            return self.plan(replace(problem, start_m=start_m))

        if previous.cells is None:  # nothing to keep
            rep = replan_from_cell(grid, here, replan, t0)
        else:
            route = resume_route(grid, previous.cells, problem.start_m)
            rep = keep_or_replan(grid, route, 0, replan)
        if not rep.found:
            return Repair(None, rep.method, rep.expanded, time.perf_counter() - t0)
        if rep.plan is not None:
            return Repair(rep.plan, rep.method, rep.expanded, time.perf_counter() - t0)
        kept = self.follow_cells(problem, rep.path, 0, rep.time_s)
        return Repair(kept, rep.method, 0, time.perf_counter() - t0)

    def warm_up(self) -> None:  # noqa: B027 - an optional hook, a no-op unless overridden
        """Load the planner's compiled kernels once per process, so that the times reported
        for real plans are theirs, not the compiler's (default: nothing to load)."""


_REGISTRY: Registry[Planner] = roles.PLANNERS


def register_planner(name: str, planner: Planner, *, replace: bool = False) -> None:
    """Register (or replace) the planner for ``planner.objective`` = ``name``."""
    _REGISTRY.register(name, planner, replace=replace)


def planner_names() -> list[str]:
    """The registered planner names, sorted."""
    return _REGISTRY.names()


def get_planner(name: str) -> Planner:
    """The planner registered as ``name`` (imported on first use).

    Raises
    ------
    ScenarioError
        On key ``planner.objective`` when no planner is registered as ``name`` (the registry's
        message: the known names and the nearest one).
    """
    return _REGISTRY.get(name)


def plan(scenario: Scenario, objective: str | None = None) -> Plan:
    """Plan a scenario with the planner of ``objective``.

    Parameters
    ----------
    scenario : Scenario
    objective : str, optional
        A registered planner name; defaults to the scenario's ``planner.objective``.

    Returns
    -------
    Plan
        With its cost under the energy model in :attr:`Plan.extras` (``energy_j``, ``time_s``,
        ...), added here for a planner that does not report it.

    Raises
    ------
    ScenarioError
        On key ``planner.objective`` when no planner is registered for the objective.
    NoPathError
        When the planner finds no route.
    ArgumentError
        ``scenario`` is not a :class:`~morphomove.world.scenario.Scenario` (a ``ScenarioError``).
    """
    if not isinstance(scenario, Scenario):
        raise ArgumentError(
            f"plan needs a Scenario (morphomove.load_scenario), got {type(scenario).__name__}",
            "scenario",
        )
    name = scenario.spec.planner.objective if objective is None else objective
    problem = PlanningProblem.from_scenario(scenario)
    planner = get_planner(name)
    if problem.flight.sampled:
        if not planner.plans_flight_legs:
            raise ScenarioError(
                f"planner.flight = {problem.flight.planner!r} plans the flights of the paper "
                f"planner (Algorithm 1); objective {name!r} searches walk and flight together "
                "on the grid: use flight: astar with it",
                "planner.flight",
            )
        if problem.flight.flight_planner().needs_ompl:
            require_ompl()
    result = planner.plan(problem)
    if "energy_j" not in result.extras:  # every plan reports its cost under the energy model
        result = result.with_extras(plan_extras(result, scenario.params))
    return result
