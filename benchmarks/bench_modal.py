"""Optimal walk/fly planning and plan repair timings.

Cases:

* ``modal-20m-energy`` / ``-time`` / ``-distance`` vs ``paper``: the optimal (cell, mode) A*
  of ``planning/optimal.py`` (search, shortcutting and the energy estimate, i.e. the whole
  ``OptimalPlanner.plan`` call) against the paper's Algorithm 1 (``plan_bimodal_grid``) on the same
  20 x 20 x 5 m world at 0.1 m (200 x 200 x 50 = 2 M cells): a 2 m wall across the world,
  a 1 m block and a 3 m block. Target: <= 1 s for any objective.
* ``repair`` vs ``replan-scratch``: on the same world, a hidden full-height pillar (1.2 m
  square) stands on the energy route a fifth of the way along; the robot senses it 1.5 m
  ahead. ``repair`` is :func:`repair_path` (local A* with splice terminals on the old path);
  the peer is a full search from the robot's cell to the goal on the same updated map.
  Target: <= 50 ms median, far below scratch.
* ``repair-open``: the same on an empty 20 x 20 x 5 m world (a 16 m walk, pillar halfway),
  where A* to the goal is already nearly straight, so scratch is cheap too.

Kernels are warmed up first (numba compilation is not timed).
Usage: ``python benchmarks/bench_modal.py [--json OUT] [--quick]``.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from common import Row, median_time, parse_args, report
from morphomove.planning.algorithm1 import plan_bimodal_grid
from morphomove.planning.base import PlanningProblem
from morphomove.planning.costs import edge_costs, energy_model, estimate_plan
from morphomove.planning.optimal import ModalSearch, OptimalPlanner
from morphomove.planning.plan import Plan
from morphomove.planning.repair import repair_path
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.boxes import box_distance_m
from morphomove.world.grid import rasterise_boxes
from morphomove.world.scenario import parse_scenario


def _world(obstacles: list[dict[str, Any]], start: list[float], goal: list[float]) -> Any:
    return parse_scenario(
        {
            "world": {"size_m": [20.0, 20.0, 5.0], "resolution_m": 0.1, "obstacles": obstacles},
            "start": start,
            "goal": goal,
        }
    )


def _box(lo: list[float], hi: list[float]) -> dict[str, Any]:
    return {"box": {"min": lo, "max": hi}}


MODAL_OBSTACLES = [
    _box([10.0, 0.0, 0.0], [10.3, 20.0, 2.0]),
    _box([4.0, 3.0, 0.0], [6.0, 12.0, 1.0]),
    _box([14.0, 8.0, 0.0], [16.0, 18.0, 3.0]),
]


def modal_cases(repeats: int) -> list[Row]:
    sc = _world(MODAL_OBSTACLES, [2.0, 2.0, 0.0], [18.0, 18.0, 0.0])
    grid = sc.grid
    rows = []
    paper = plan_bimodal_grid(grid, sc.start, sc.goal)
    peer_s = median_time(lambda: plan_bimodal_grid(grid, sc.start, sc.goal), repeats)
    print(f"paper: {paper.modes}, {paper.length_m:.2f} m", file=sys.stderr)
    problem = PlanningProblem(grid, sc.start, sc.goal, DEFAULT_PARAMS)
    for objective in ("energy", "time", "distance"):
        planner = OptimalPlanner(objective)
        p = planner.plan(problem)
        print(
            f"{objective}: {p.modes}, {p.length_m:.2f} m, {p.extras['energy_j'] / 1e3:.1f} kJ, "
            f"{p.extras['time_s']:.1f} s, {p.expanded_nodes} expanded",
            file=sys.stderr,
        )
        ours_s = median_time(lambda pl=planner: pl.plan(problem), repeats)
        rows.append(Row(f"modal-20m-{objective}", ours_s, "paper", peer_s))
    return rows


def _repair_row(case: str, sc: Any, hidden_at: float, repeats: int) -> Row:
    """Plan (energy), put a hidden 1.2 m wide full-height pillar on the route at fraction
    ``hidden_at`` of its cells, move the robot to where the sensor (1.5 m) first sees it, then
    time the repair against a full search from there on the same updated map."""
    grid = sc.grid
    res = grid.resolution_m
    costs = edge_costs(energy_model(DEFAULT_PARAMS), "energy")
    search = ModalSearch(grid.shape)
    start, goal = grid.world_to_cell(sc.start), grid.world_to_cell(sc.goal)
    first = search.search(grid.occupied, res, start, goal, costs)
    centre = grid.cell_to_world(first.path[int(hidden_at * len(first.path))])
    wall = (
        (float(centre[0]) - 0.6, float(centre[1]) - 0.6, 0.0),
        (float(centre[0]) + 0.6, float(centre[1]) + 0.6, 5.0),
    )
    known = np.array(grid.occupied) | rasterise_boxes(grid.shape, res, [wall])
    idx = 0
    while True:
        pos = grid.cell_to_world(first.path[idx])
        if first.path[idx][2] == 0:
            pos[2] = 0.0
        if box_distance_m(pos, wall) <= 1.5:
            break
        idx += 1
    here = tuple(int(v) for v in first.path[idx])
    rep = repair_path(search, known, res, first.path, idx, costs)
    scratch = search.search(known, res, here, goal, costs)  # type: ignore[arg-type]
    print(
        f"{case}: {rep.method}, {rep.expanded} expanded; scratch: {scratch.expanded} expanded; "
        f"energy of repaired / scratch route {_path_cost_ratio(rep.path, scratch.path, res)}",
        file=sys.stderr,
    )
    ours_s = median_time(lambda: repair_path(search, known, res, first.path, idx, costs), repeats)
    peer_s = median_time(
        lambda: search.search(known, res, here, goal, costs),  # type: ignore[arg-type]
        repeats,
    )
    return Row(case, ours_s, "replan-scratch", peer_s)


def repair_cases(repeats: int) -> list[Row]:
    cluttered = _world(MODAL_OBSTACLES, [2.0, 2.0, 0.0], [18.0, 18.0, 0.0])
    open_world = _world([], [2.0, 10.0, 0.0], [18.0, 10.0, 0.0])
    return [
        _repair_row("repair", cluttered, 0.2, repeats),
        _repair_row("repair-open", open_world, 0.5, repeats),
    ]


def _path_cost_ratio(a: np.ndarray, b: np.ndarray, res: float) -> str:
    ea = estimate_plan(Plan.from_cells(a, res, 0, 0.0), DEFAULT_PARAMS).energy_j
    eb = estimate_plan(Plan.from_cells(b, res, 0, 0.0), DEFAULT_PARAMS).energy_j
    return f"{ea / eb:.4f}"


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    repeats = 3 if args.quick else 7
    rows = modal_cases(repeats) + repair_cases(repeats)
    report(rows, args.json)


if __name__ == "__main__":
    main()
