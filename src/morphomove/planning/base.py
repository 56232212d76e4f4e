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

The built-in planners register when :mod:`morphomove.planning` is imported: ``paper``, the
paper's Algorithm 1 (:class:`~morphomove.planning.algorithm1.Algorithm1Planner`), and
``energy``, ``time`` and ``distance``, the optimal (cell, mode) search
(:class:`~morphomove.planning.optimal.OptimalPlanner`).

The scenario schema takes ``planner.objective`` as a plain name: the world layer sits below
planning and cannot see this registry, so the name is checked when it is looked up
(:func:`get_planner`, which :func:`plan` calls), with an error on key ``planner.objective``
that lists the registered names.
"""

from __future__ import annotations

import abc
import time
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.errors import ScenarioError
from morphomove.planning.costs import plan_extras
from morphomove.planning.flight.planners import FlightSettings
from morphomove.planning.flight.space import require_ompl
from morphomove.planning.plan import Plan
from morphomove.planning.repair import keep_or_replan, replan_from_cell
from morphomove.registry import Registry
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.grid import Box, VoxelGrid
from morphomove.world.scenario import Scenario
from morphomove.world.spatial import BoxIndex

__all__ = [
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

GROUND_Z_M = 1e-6
"""A robot whose body is at most this high stands on the ground (its cell is on layer 0)."""


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """What a planner plans for.

    Attributes
    ----------
    grid : VoxelGrid
        The map as known, obstacles already inflated.
    start_m, goal_m : (3,) tuple [m]
        Start and goal. ``z = 0`` (or a ground cell) stands on the ground; a start higher up
        is a robot hovering (e.g. after a sighting mid-flight).
    params : MorphoGearParams
        The robot (the energy / time model of the cost objectives).
    shortcut : bool
        Line-of-sight shortcutting of the optimal plans (``planner.shortcut``).
    flight : FlightSettings
        How the ``paper`` planner plans its flight legs (``planner.flight``,
        ``planner.flight_time_s``, ``planner.flight_seed``); default 3D A* on ``grid``.
    index : BoxIndex or None
        The obstacles grown by the inflation, exactly, for a sampling-based flight (needed
        when ``flight.sampled``).
    revealed : tuple of Box
        Obstacles revealed since ``index`` was built (by sensing), grown by the inflation as
        ``index``'s are: a repair of a sampling-based plan adds them to the index and the
        grid (:func:`~morphomove.planning.repair.with_revealed`).
    """

    grid: VoxelGrid
    start_m: tuple[float, float, float]
    goal_m: tuple[float, float, float]
    params: MorphoGearParams
    shortcut: bool = True
    flight: FlightSettings = field(default_factory=FlightSettings)
    index: BoxIndex | None = None
    revealed: tuple[Box, ...] = ()

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> PlanningProblem:
        """The scenario's problem: its inflated grid (the ground layer alone for the ``paper``
        objective with a sampling-based flight, :attr:`Scenario.needs_voxel_grid`), start,
        goal, robot, ``planner.shortcut``, and for a sampling-based ``planner.flight`` its
        settings and the box index."""
        spec = scenario.spec.planner
        flight = FlightSettings(spec.flight, spec.flight_time_s, spec.flight_seed)
        return cls(
            grid=scenario.grid if scenario.needs_voxel_grid else scenario.ground,
            start_m=scenario.start,
            goal_m=scenario.goal,
            params=scenario.params,
            shortcut=spec.shortcut,
            flight=flight,
            index=scenario.index if flight.sampled else None,
        )


@dataclass(frozen=True, eq=False)
class Repair:
    """What :meth:`Planner.repair` did.

    Attributes
    ----------
    plan : Plan or None
        The plan from the robot's cell on the updated map; None when there is no route (or the
        robot's own cell is occupied, ``method == "none"``).
    method : str
        ``"intact"`` (the rest of the previous route is free and kept), ``"repair"`` (a local
        search spliced into it), ``"scratch"`` (planned again from the robot's cell) or
        ``"none"`` (nothing searched: the robot's cell is occupied on the updated map).
    expanded : int
        Nodes expanded by the searches of the repair.
    time_s : float
        Wall time of the repair [s].
    """

    plan: Plan | None
    method: str
    expanded: int
    time_s: float


def robot_cell(grid: VoxelGrid, position_m: tuple[float, float, float]) -> tuple[int, int, int]:
    """The cell of a robot at ``position_m``: on the ground layer when it stands (``z`` at most
    :data:`GROUND_Z_M`), else the cell containing it."""
    p = position_m if position_m[2] > GROUND_Z_M else (position_m[0], position_m[1], 0.0)
    return grid.world_to_cell(p)


def resume_route(
    grid: VoxelGrid, cells: NDArray[np.int64], position_m: tuple[float, float, float]
) -> NDArray[np.int64]:
    """The route a robot at ``position_m`` resumes: its own cell, then ``cells`` from the cell
    whose point (centre; ground cells at ``z = 0``) is nearest to it (the first such one).

    Parameters
    ----------
    cells : (M, 3) int array
        The previous plan's cell route.

    Returns
    -------
    (K + 1, 3) int array, the robot's cell first (repeated when it is that nearest cell).
    """
    cells = np.asarray(cells, dtype=np.int64)
    here = robot_cell(grid, position_m)
    centres = grid.cell_to_world(cells)
    centres[cells[:, 2] == 0, 2] = 0.0
    nearest = int(np.argmin(np.linalg.norm(centres - np.asarray(position_m), axis=1)))
    return np.vstack([np.asarray(here, dtype=np.int64)[None, :], cells[nearest:]])


class Planner(abc.ABC):
    """A planner: :meth:`plan` a problem; :meth:`repair` a plan once the map has changed.

    Subclasses set :attr:`name` and implement :meth:`plan`; :meth:`repair`,
    :meth:`follow_cells` and :meth:`warm_up` have defaults.
    """

    name: str
    """The registered name, also :attr:`Plan.objective` of the plans."""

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
        free (every cell and the box of every move, :func:`~.repair.first_blocked_move`) it is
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


def warm_up_problem(wall: bool) -> tuple[PlanningProblem, Plan]:
    """A tiny problem (8 x 8 x 4 cells of 0.1 m, optionally a wall across the route) and a
    straight walk along row 4 as the previous plan, for the planners' :meth:`Planner.warm_up`."""
    occ = np.zeros((8, 8, 4), dtype=bool)
    if wall:
        occ[4, 2:7, :2] = True
    occ.setflags(write=False)
    path = np.array([[1, 4, 0], [2, 4, 0], [3, 4, 0], [4, 4, 0], [5, 4, 0], [6, 4, 0]])
    grid = VoxelGrid(occ, 0.1, (0.8, 0.8, 0.4))
    problem = PlanningProblem(grid, (0.15, 0.45, 0.0), (0.65, 0.45, 0.0), DEFAULT_PARAMS)
    return problem, Plan.from_cells(path, 0.1, 0, 0.0)


_REGISTRY: Registry[Planner] = roles.PLANNERS


def register_planner(name: str, planner: Planner) -> None:
    """Register (or replace) the planner for ``planner.objective`` = ``name``."""
    _REGISTRY.register(name, planner)


def planner_names() -> list[str]:
    """The registered planner names, sorted."""
    return _REGISTRY.names()


def get_planner(name: str) -> Planner:
    """The planner registered as ``name``.

    Raises
    ------
    ScenarioError
        On key ``planner.objective`` when no planner is registered as ``name`` (the message
        lists the registered names).
    """
    found = _REGISTRY.find(name)
    if found is None:
        raise ScenarioError(
            f"no planner for objective {name!r}; available: {', '.join(planner_names())}",
            "planner.objective",
        )
    return found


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
    """
    name = scenario.spec.planner.objective if objective is None else objective
    problem = PlanningProblem.from_scenario(scenario)
    if problem.flight.sampled:
        if name != "paper":
            raise ScenarioError(
                f"planner.flight = {problem.flight.planner!r} plans the flights of the paper "
                f"planner (Algorithm 1); objective {name!r} searches walk and flight together "
                "on the grid: use flight: astar with it",
                "planner.flight",
            )
        require_ompl()
    result = get_planner(name).plan(problem)
    if "energy_j" not in result.extras:  # every plan reports its cost under the energy model
        result = result.with_extras(plan_extras(result, scenario.params))
    return result
