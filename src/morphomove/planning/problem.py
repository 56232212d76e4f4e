"""What a planner plans for and what a repair returns: :class:`PlanningProblem`, :class:`Repair`.

The types shared by the planner role (:mod:`.base`) and its implementations (:mod:`.optimal`,
:mod:`.algorithm1`), kept below all of them so that none imports another sideways or upwards,
with the helpers that place a robot on a problem's grid (:func:`robot_cell`,
:func:`resume_route`) and the tiny problem the planners warm their kernels up on.

Imports no compiled kernel (no numba).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from morphomove.planning.flight.protocol import FlightSettings
from morphomove.planning.plan import Plan
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.world.grid import Box, VoxelGrid
from morphomove.world.scenario import Scenario
from morphomove.world.spatial import BoxIndex

__all__ = [
    "GROUND_Z_M",
    "PlanningProblem",
    "Repair",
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
