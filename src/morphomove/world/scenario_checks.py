"""The checks of a scenario that need a valid file: the controller against the robot, then the
cell limit, start and goal against the world (:func:`morphomove.world.scenario.parse_scenario`
runs them in this order, after the schema).

Each raises a :class:`~morphomove.errors.ScenarioError` naming its key; the loader adds the
key's YAML line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import GridTooLargeError, ScenarioError
from morphomove.robot import MorphoGearParams
from morphomove.world.boxes import points_in_boxes
from morphomove.world.grid import Box, VoxelGrid, grid_shape
from morphomove.world.schema import ScenarioSpec
from morphomove.world.spatial import BoxIndex


class CheckedScenario(Protocol):
    """What :func:`check_endpoints` reads of a :class:`~morphomove.world.scenario.Scenario`."""

    @property
    def spec(self) -> ScenarioSpec: ...

    @property
    def boxes(self) -> tuple[Box, ...]: ...

    @property
    def hidden_boxes(self) -> tuple[Box, ...]: ...

    @property
    def needs_voxel_grid(self) -> bool: ...

    @property
    def index(self) -> BoxIndex: ...

    @property
    def ground(self) -> VoxelGrid: ...

    @property
    def grid(self) -> VoxelGrid: ...


def check_controller(spec: ScenarioSpec, params: MorphoGearParams) -> MorphoGearParams:
    """Check the controller values that depend on the robot and return the scenario's params.

    ``bound_m <= a_max``; the effective nominal sub-step (``controller.step_length_m``, or the
    robot's ``walk_step_length_m`` when unset) ``<= bound`` (so a mission never fails mid-walk
    on a sub-step the legs cannot make). An explicit ``controller.step_length_m`` must agree
    with an explicit ``robot.walk_step_length_m`` and is folded into the returned params'
    ``walk_step_length_m``: the robot's params are the one source of the nominal gait, read by
    the walk follower and the energy model alike (:class:`~morphomove.world.schema.
    ControllerSpec`).
    """
    ctl = spec.controller
    a_max = params.a_max_m
    if ctl.bound_m is not None and ctl.bound_m > a_max:
        raise ScenarioError(
            f"must not exceed a_max = {a_max:.4f} m (paper eq. amax, sqrt((l_F + l_T)^2 - H^2) "
            f"of this robot), got {ctl.bound_m:g}",
            "controller.bound_m",
        )
    bound = ctl.bound_m if ctl.bound_m is not None else a_max
    if ctl.step_length_m is None:
        # walk_step_length_m <= a_max holds already (MorphoGearParams); only bound_m can be short
        if params.walk_step_length_m > bound:
            raise ScenarioError(
                f"must not be below the nominal sub-step robot.walk_step_length_m = "
                f"{params.walk_step_length_m:g} m (controller.step_length_m is unset), got "
                f"{bound:g}; raise the bound or set a shorter step length",
                "controller.bound_m",
            )
        return params
    if ctl.step_length_m > bound:
        what = "controller.bound_m" if ctl.bound_m is not None else "a_max (paper eq. amax)"
        raise ScenarioError(
            f"must not exceed the sub-step bound {what} = {bound:.4f} m, got {ctl.step_length_m:g}",
            "controller.step_length_m",
        )
    if "walk_step_length_m" in spec.robot and ctl.step_length_m != params.walk_step_length_m:
        raise ScenarioError(
            f"{ctl.step_length_m:g} m disagrees with robot.walk_step_length_m = "
            f"{params.walk_step_length_m:g} m; the nominal sub-step has one source, so set one "
            "of them (or both to the same value)",
            "controller.step_length_m",
        )
    return replace(params, walk_step_length_m=ctl.step_length_m)


def check_endpoints(scenario: CheckedScenario) -> None:
    """:func:`endpoint_errors`, raised: the first one alone, or all of them in one error
    (one per line, ``KEY: problem``; its ``key`` the first one's).

    Raises
    ------
    ScenarioError
        The first problem; :class:`~morphomove.errors.GridTooLargeError` for the cell limit.
    """
    errors = endpoint_errors(scenario)
    if len(errors) == 1:
        raise errors[0]
    if errors:
        raise ScenarioError(
            "\n  ".join(str(e) for e in errors).removeprefix(f"{errors[0].key}: "), errors[0].key
        )


def endpoint_errors(scenario: CheckedScenario) -> list[ScenarioError]:
    """The cell limit (of the 3D grid, or of the ground layer when that is all the scenario
    plans on, :attr:`Scenario.needs_voxel_grid`; raised at once, nothing else can be checked
    then), then start and goal: inside the world, outside every inflated box (known or
    hidden), on a free cell: the first problem of each end, start first."""
    w = scenario.spec.world
    if scenario.needs_voxel_grid:
        grid = scenario.grid  # also enforces the cell limit
    else:
        nx, ny, _ = grid_shape(w.size_m, w.resolution_m)
        if nx * ny > w.max_cells:
            raise GridTooLargeError(
                f"the ground layer would have {nx} x {ny} = {nx * ny:,} cells, more than the "
                f"limit of {w.max_cells:,}; use a coarser resolution or raise world.max_cells",
                "world.resolution_m",
            )
        grid = scenario.ground
    size = scenario.spec.world.size_m
    infl = scenario.spec.planner.inflation_m
    bounds = ", ".join(f"{a} 0..{s:g}" for a, s in zip("xyz", size, strict=True))
    ends = ("start", "goal")
    points = [getattr(scenario.spec, key) for key in ends]
    in_known = points_in_boxes(points, scenario.boxes, infl)  # (2, B), all boxes at once
    errors: list[ScenarioError] = []
    for key, p, inside in zip(ends, points, in_known, strict=True):
        problem = _endpoint_problem(scenario, grid, key, p, inside, bounds)
        if problem is not None:
            errors.append(problem)
    return errors


def _endpoint_problem(
    scenario: CheckedScenario,
    grid: VoxelGrid,
    key: str,
    p: Sequence[float],
    inside: NDArray[np.bool_],
    bounds: str,
) -> ScenarioError | None:
    """The first problem of end point ``key`` at ``p`` (``inside``: which known boxes hold
    it), or ``None``."""
    infl = scenario.spec.planner.inflation_m
    shown = "(" + ", ".join(f"{v:g}" for v in p) + ")"
    if not grid.contains(p):
        return ScenarioError(f"{key} {shown} is outside the world bounds {bounds}", key)
    what = "obstacle" if infl == 0 else f"obstacle (inflated by {infl:g} m)"
    if inside.any():
        idx = int(np.argmax(inside))  # the first
        return ScenarioError(f"{key} {shown} lies inside {what} world.obstacles.{idx}", key)
    cell = _cell_of(scenario, grid, p)
    centre = grid.cell_to_world(cell)
    # the hidden box joins the grid once sensed: the point itself, or its cell's centre
    # (the occupancy rule), inside it would strand the robot in an obstacle
    stranded = points_in_boxes(np.array([p, centre], dtype=float), scenario.hidden_boxes, infl).any(
        axis=0
    )
    if stranded.any():
        return ScenarioError(
            f"{key} {shown} lies inside hidden {what} (or its cell {cell} does); move "
            f"the {key} or the hidden obstacle",
            f"world.hidden_obstacles.{int(np.argmax(stranded))}",
        )
    if _cell_blocked(scenario, grid, cell, centre):
        return ScenarioError(
            f"{key} {shown} falls in occupied cell {cell} (an obstacle covers that cell's "
            "centre); move it clear of the obstacles",
            key,
        )
    return None


def _cell_of(
    scenario: CheckedScenario, grid: VoxelGrid, p: Sequence[float]
) -> tuple[int, int, int]:
    """The cell of the full grid that contains ``p``; ``grid`` is the full grid or the ground
    layer (then the layer ``k`` is worked out as :meth:`VoxelGrid.world_to_cell` does)."""
    i, j, k = grid.world_to_cell(p)
    if grid.shape[2] == 1:
        w = scenario.spec.world
        nz = grid_shape(w.size_m, w.resolution_m)[2]
        k = int(np.clip(np.floor(p[2] / w.resolution_m + 1e-9), 0, nz - 1))
    return i, j, k


def _cell_blocked(
    scenario: CheckedScenario,
    grid: VoxelGrid,
    cell: tuple[int, int, int],
    centre: NDArray[np.float64],
) -> bool:
    """Is ``cell`` occupied on the full grid? Read from ``grid`` when it is the full grid (or
    the cell is on the ground layer), else by the occupancy rule: the centre lies in a grown
    box (:meth:`BoxIndex.points_blocked`) or outside the world."""
    if grid.shape[2] > 1 or cell[2] == 0:
        return bool(grid.occupied[cell])
    size = np.asarray(scenario.spec.world.size_m)
    beyond = bool(np.any(centre > size + 1e-9 * scenario.spec.world.resolution_m))
    return beyond or bool(scenario.index.points_blocked([centre])[0])
