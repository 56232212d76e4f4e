"""Algorithm 1 with its flight legs planned by a flight planner, against the exact boxes.

The ground phase is Algorithm 1's (:mod:`.ground_phase`); every flight is one leg of the flight
planner of ``planner.flight`` (:class:`~.flight.protocol.FlightPlanner`, OMPL's by default:
:mod:`.flight.leg`) in continuous space against the exact boxes, landing at the first landable
point past the obstacle, and the ground search resumes from the landing cell.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from morphomove.planning.flight.protocol import FlightLeg, FlightSettings
from morphomove.planning.ground_phase import ground_components, ground_phase
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.planning.validate import expected_point
from morphomove.world.grid import Box, VoxelGrid
from morphomove.world.spatial import BoxIndex, ground_layer

__all__ = ["plan_bimodal_sampled", "plan_gridless"]


def _ground_point(grid: VoxelGrid, cell: tuple[int, int]) -> NDArray[np.float64]:
    """The centre of ground cell ``cell`` at ``z = 0``: ``(3,)`` [m]."""
    return np.array([(cell[0] + 0.5) * grid.resolution_m, (cell[1] + 0.5) * grid.resolution_m, 0.0])


def _segments(pieces: list[tuple[Mode, NDArray[np.float64]]]) -> tuple[Segment, ...]:
    """Consecutive pieces sharing their junctions -> segments, same-mode neighbours merged."""
    merged: list[tuple[Mode, list[NDArray[np.float64]]]] = []
    for mode, pts in pieces:
        if merged and merged[-1][0] is mode:
            merged[-1][1].append(pts[1:])
        else:
            merged.append((mode, [pts]))
    return tuple(Segment(mode, np.concatenate(parts, axis=0)) for mode, parts in merged)


def plan_bimodal_sampled(
    ground_grid: VoxelGrid,
    index: BoxIndex,
    start_m: Sequence[float],
    goal_m: Sequence[float],
    settings: FlightSettings,
) -> Plan:
    """Algorithm 1 with its flight legs planned by ``settings``' flight planner
    (:meth:`~.flight.protocol.FlightPlanner.plan_leg`; OMPL's:
    :func:`~.flight.leg.plan_flight_leg`).

    The ground phase and the flight legs as the module docstring says. Only the ground layer is
    used, so ``ground_grid`` may be a one-layer grid
    (:func:`~morphomove.world.spatial.ground_layer`) of a world far too large for a voxel grid.

    Parameters
    ----------
    ground_grid : VoxelGrid
        Its layer ``k = 0`` is the walkable ground (a full grid or a one-layer one).
    index : BoxIndex
        The obstacles grown by the planner's inflation.
    start_m, goal_m : (3,) float
        Start and goal [m]; a start with ``z > 0`` begins with a flight.
    settings : FlightSettings
        The flight planner, its budget per leg and the seed.

    Returns
    -------
    Plan
        Walk / fly segments, ``objective="paper"``, no :attr:`Plan.cells` (flights are not grid
        routes); ``extras`` has ``flight_planner``, ``flight_time_s`` (the legs' wall time
        summed), ``flight_iterations`` (OMPL's iterations summed) and ``flight_timed_out``
        (a leg was stopped by the time budget rather than its iteration count:
        :attr:`~.flight.leg.FlightLeg.timed_out`).

    Raises
    ------
    NoPathError
        When a flight finds no path within its budget (or nowhere is left to land).
    """
    t0 = time.perf_counter()
    ground = ground_grid.ground_free
    res = ground_grid.resolution_m
    start = expected_point(ground_grid, start_m)
    goal = expected_point(ground_grid, goal_m)
    g2 = ground_grid.world_to_cell(goal)[:2]
    labels = ground_components(ground)
    explored = np.zeros(ground.shape, dtype=bool)
    flights = settings.flight_planner()
    pieces: list[tuple[Mode, NDArray[np.float64]]] = []
    legs: list[FlightLeg] = []
    expanded = 0
    pos = start
    on_ground = start[2] == 0.0
    for _ in range(int(labels.max()) + 2):
        if on_ground:
            here = ground_grid.world_to_cell(pos)[:2]
            explored |= labels == labels[here]
            walk = ground_phase(ground, labels, here, (*g2, 0), res)
            expanded += walk.expanded
            pieces.extend((Mode.WALK, _walk_points(p, res)) for p in walk.walks if len(p) >= 2)
            if walk.reached and goal[2] == 0.0:
                break
            pos = _ground_point(ground_grid, walk.takeoff)
        size = ground_grid.size_m
        leg = flights.plan_leg(index, size, res, pos, goal, ground & ~explored, settings)
        legs.append(leg)
        pieces.append((Mode.FLY, leg.points))
        if leg.landing_cell is None:
            break
        centre = _ground_point(ground_grid, leg.landing_cell)
        pieces.append((Mode.WALK, np.vstack([leg.points[-1], centre])))
        pos = centre
        on_ground = True
    else:  # pragma: no cover - every landing opens a new ground region
        raise RuntimeError("bi-modal planner did not terminate")

    return _plan(pieces, legs, start, expanded, time.perf_counter() - t0, settings)


def _plan(
    pieces: list[tuple[Mode, NDArray[np.float64]]],
    legs: list[FlightLeg],
    start: NDArray[np.float64],
    expanded: int,
    time_s: float,
    settings: FlightSettings,
) -> Plan:
    """The plan of the walk and flight ``pieces`` (a one-point walk at ``start`` when there are
    none), with the legs' totals in its extras (:func:`plan_bimodal_sampled`)."""
    segments = _segments(pieces) if pieces else (Segment(Mode.WALK, start[None, :].copy()),)
    return Plan(
        segments=segments,
        expanded_nodes=expanded,
        planning_time_s=time_s,
        objective="paper",
        extras={
            "flight_planner": settings.planner,
            "flight_time_s": sum((leg.time_s for leg in legs), 0.0),
            "flight_iterations": sum(leg.iterations for leg in legs),
            "flight_timed_out": any(leg.timed_out for leg in legs),
        },
    )


def _walk_points(cells: NDArray[np.int64], res: float) -> NDArray[np.float64]:
    """``(K, 2)`` ground cells -> their centres at ``z = 0``: ``(K, 3)`` [m]."""
    return np.column_stack([(cells + 0.5) * res, np.zeros(len(cells))])


def plan_gridless(
    size_m: tuple[float, float, float],
    resolution_m: float,
    boxes: Sequence[Box],
    start_m: Sequence[float],
    goal_m: Sequence[float],
    settings: FlightSettings,
    inflation_m: float = 0.0,
) -> tuple[Plan, VoxelGrid, BoxIndex]:
    """:func:`plan_bimodal_sampled` on a world given by its boxes, without a voxel grid.

    The boxes grown by ``inflation_m`` go into a :class:`BoxIndex`, the ground into a
    one-layer grid (:func:`~morphomove.world.spatial.ground_layer`, ``nx * ny`` cells), so a
    100 x 100 x 20 m site at 0.05 m takes 4 M ground cells instead of 1.6 G voxels.

    Returns
    -------
    (Plan, VoxelGrid, BoxIndex)
        The plan, and the ground grid and index it was planned on (what
        :func:`~morphomove.planning.validate.validate_plan` checks it against, with
        ``index=``). ``planning_time_s`` includes building both.
    """
    t0 = time.perf_counter()
    index = BoxIndex.build(boxes, inflation_m)
    ground = ground_layer(size_m, resolution_m, index)
    result = plan_bimodal_sampled(ground, index, start_m, goal_m, settings)
    return replace(result, planning_time_s=time.perf_counter() - t0), ground, index
