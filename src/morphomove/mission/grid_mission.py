"""A grid-level replanning mission: sense hidden obstacles, repair the plan, go on, one graph
move at a time (no plant, no controller).

It evaluates the planning side of replanning on its own: the robot starts with the map of
``world.obstacles``, plans the optimal route of its objective (:mod:`morphomove.planning.optimal`)
and executes it cell by cell. Before every move it senses: each hidden box within
``planner.sensor_range_m`` of the robot's cell (Euclidean distance to the box) is added to the
map. When the new map breaks the remaining path, the path is repaired
(:func:`morphomove.planning.repair.repair_path`) and the mission goes on. Without replanning
(``replan=False``) the robot keeps its first plan and stops with ``collided`` when the next move
would enter, or cut the corner of, an occupied cell of the true map. Energy and time of the
route actually travelled are estimated with :mod:`morphomove.planning.costs`.

The physical mission (a plant, the walk follower, flights) is
:func:`morphomove.mission.runner.run_mission`. This one minimises an objective and so supports
``energy``, ``time`` and ``distance`` only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.records import ReplanEvent
from morphomove.planning.costs import PlanCost, edge_costs, energy_model, estimate_plan
from morphomove.planning.optimal import ModalSearch
from morphomove.planning.plan import Plan, cells_to_segments
from morphomove.planning.repair import _move_ok, repair_path
from morphomove.status import ExitStatus
from morphomove.world.boxes import Box, box_distance_m
from morphomove.world.grid import rasterise_boxes
from morphomove.world.scenario import Scenario


@dataclass(frozen=True)
class GridMissionResult:
    """The end of a replanning mission.

    Attributes
    ----------
    status : ExitStatus
        ``reached``, ``collided`` (next move blocked on the true map) or ``no_path``.
    cells : (M, 3) int array
        Cells visited, in order.
    initial_plan : Plan
        The plan made on the initial map.
    travelled : Plan
        The route actually travelled, as walk / fly segments.
    cost : PlanCost
        Energy / time of the travelled route under the model.
    events : tuple of ReplanEvent
    """

    status: ExitStatus
    cells: NDArray[np.int64]
    initial_plan: Plan
    travelled: Plan
    cost: PlanCost
    events: tuple[ReplanEvent, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        """``{"status", "modes_executed", "energy_j", "time_s", "events", "plan", ...}``."""
        out: dict[str, Any] = {"status": self.status.value}
        out["modes_executed"] = self.travelled.modes
        out.update(self.cost.to_json())
        out["replans"] = sum(1 for e in self.events if e.method in ("repair", "scratch"))
        out["events"] = [e.to_json() for e in self.events]
        out["plan"] = self.initial_plan.to_json()
        out["travelled"] = self.travelled.to_json()
        return out


def _maps(
    scenario: Scenario, hidden: tuple[Box, ...]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], list[NDArray[np.bool_]]]:
    """The known map (``world.obstacles``), the true map (with the ``hidden`` boxes) and each
    hidden box's occupancy, all inflated by ``planner.inflation_m``."""
    grid = scenario.grid
    infl = scenario.spec.planner.inflation_m
    hidden_occ = [rasterise_boxes(grid.shape, grid.resolution_m, [b], infl) for b in hidden]
    truth = np.array(grid.occupied, copy=True)
    for occ in hidden_occ:
        truth |= occ
    known = np.array(grid.occupied, copy=True)
    return known, truth, hidden_occ


def _sense(
    scenario: Scenario, hidden: tuple[Box, ...], cell: NDArray[np.int64], seen: list[bool]
) -> tuple[list[int], tuple[float, float, float]]:
    """Sensing at ``cell``: the indices of the ``hidden`` boxes not ``seen`` yet within
    ``planner.sensor_range_m`` of the robot there (Euclidean distance to the box), and the
    robot's position [m] (on the ground in a ground cell)."""
    pos = scenario.grid.cell_to_world(cell)
    if cell[2] == 0:
        pos[2] = 0.0
    range_m = scenario.spec.planner.sensor_range_m
    new = [n for n, b in enumerate(hidden) if not seen[n] and box_distance_m(pos, b) <= range_m]
    return new, (float(pos[0]), float(pos[1]), float(pos[2]))


def _react(
    sighting: tuple[int, tuple[float, float, float], list[int]],
    replan: bool,
    search: ModalSearch,
    known: NDArray[np.bool_],
    res: float,
    path: NDArray[np.int64],
    idx: int,
    costs: Any,
) -> tuple[ReplanEvent, tuple[NDArray[np.int64], int] | None]:
    """The event of a ``(step, position, new boxes)`` sighting on the updated ``known`` map, and
    the path and index to go on with: the repaired path from its first cell, the same ones
    without ``replan``, ``None`` when the repair found no route."""
    step, position, new = sighting
    if not replan:
        return ReplanEvent(step, position, tuple(new), "none", 0, 0.0), (path, idx)
    rep = repair_path(search, known, res, path, idx, costs)
    event = ReplanEvent(step, position, tuple(new), rep.method, rep.expanded, rep.time_s)
    return event, ((rep.path, 0) if rep.found else None)


def _move_check(truth: NDArray[np.bool_], path: NDArray[np.int64], idx: int) -> ExitStatus | None:
    """The move check before leaving ``path[idx]``: ``REACHED`` at the path's end, ``COLLIDED``
    when the next move enters, or cuts the corner of, an occupied cell of the true map,
    ``None`` when the robot may move on."""
    if idx == len(path) - 1:
        return ExitStatus.REACHED
    if not _move_ok(truth, path[idx], path[idx + 1]):
        return ExitStatus.COLLIDED
    return None


def _first_plan(
    scenario: Scenario, search: ModalSearch, known: NDArray[np.bool_], costs: Any, objective: str
) -> tuple[NDArray[np.int64], Plan]:
    """The optimal route of ``objective`` on the initial ``known`` map: its cells and its plan.

    Raises
    ------
    NoPathError
        No route on the initial map.
    """
    grid = scenario.grid
    t0 = time.perf_counter()
    first = search.search(
        known, grid.resolution_m, grid.world_to_cell(scenario.start),
        grid.world_to_cell(scenario.goal), costs,
    )  # fmt: skip
    if not first.found:
        raise NoPathError(
            f"no route from start to goal on the initial map ({first.expanded} states)"
        )
    plan = Plan(
        cells_to_segments(first.path, grid.resolution_m),
        first.expanded,
        time.perf_counter() - t0,
        objective,
    )
    return first.path, plan


def _travel(
    scenario: Scenario,
    maps: tuple[NDArray[np.bool_], NDArray[np.bool_], list[NDArray[np.bool_]]],
    path: NDArray[np.int64],
    replan: bool,
    search: ModalSearch,
    costs: Any,
    max_steps: int,
) -> tuple[ExitStatus, NDArray[np.int64], list[ReplanEvent]]:
    """Move along ``path`` cell by cell, sensing before every move and repairing the path when
    a sighting breaks it (module docstring): the status, the cells visited, the map updates.
    ``maps``: :func:`_maps` (the known map is updated in place)."""
    res = scenario.grid.resolution_m
    hidden = scenario.hidden_boxes
    known, truth, hidden_occ = maps
    idx = 0
    seen = [False] * len(hidden)
    events: list[ReplanEvent] = []
    visited = [path[0]]
    status = ExitStatus.TIMED_OUT  # unless the loop ends before max_steps
    for step in range(max_steps):
        new, position = _sense(scenario, hidden, path[idx], seen)
        if new:
            for n in new:
                seen[n] = True
                known |= hidden_occ[n]
            event, going_on = _react(
                (step, position, new), replan, search, known, res, path, idx, costs
            )
            events.append(event)
            if going_on is None:
                status = ExitStatus.NO_PATH
                break
            path, idx = going_on
        moved = _move_check(truth, path, idx)
        if moved is not None:
            status = moved
            break
        idx += 1
        visited.append(path[idx])
    return status, np.asarray(visited, dtype=np.int64), events


def run_grid_mission(
    scenario: Scenario,
    objective: str = "energy",
    replan: bool = True,
    max_steps: int = 1_000_000,
) -> GridMissionResult:
    """Execute a scenario with hidden obstacles (module docstring).

    Parameters
    ----------
    scenario : Scenario
    objective : ``energy``, ``time`` or ``distance``
    replan : bool
        Repair the plan when sensing breaks it (False: keep the first plan).
    max_steps : int
        Safety bound on moves.

    Raises
    ------
    ScenarioError
        Start or goal inside a hidden obstacle.
    NoPathError
        No route on the initial map.
    """
    if objective not in ("energy", "time", "distance"):
        raise ScenarioError(
            f"the grid-level replanning mission minimises energy, time or distance, not "
            f"{objective!r} (run_mission runs the paper's planner)",
            "planner.objective",
        )
    grid = scenario.grid
    costs = edge_costs(energy_model(scenario.params), objective)
    search = ModalSearch(grid.shape)
    maps = _maps(scenario, scenario.hidden_boxes)
    path, initial_plan = _first_plan(scenario, search, maps[0], costs, objective)
    status, cells, events = _travel(scenario, maps, path, replan, search, costs, max_steps)
    travelled = Plan(cells_to_segments(cells, grid.resolution_m), 0, 0.0, objective)
    goal = grid.world_to_cell(scenario.goal)
    if status is ExitStatus.REACHED and tuple(int(v) for v in cells[-1]) != goal:
        status = ExitStatus.TIMED_OUT  # pragma: no cover - the loop only ends at the goal
    return GridMissionResult(
        status=status,
        cells=cells,
        initial_plan=initial_plan,
        travelled=travelled,
        cost=estimate_plan(travelled, scenario.params),
        events=tuple(events),
    )
