"""The planner role and registry: a new planner is one subclass and one register_planner call."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator

import numpy as np
import pytest

from morphomove import roles
from morphomove.errors import NoPathError, ScenarioError
from morphomove.planning.algorithm1 import Algorithm1Planner
from morphomove.planning.astar import astar_2d
from morphomove.planning.base import (
    Planner,
    PlanningProblem,
    get_planner,
    plan,
    planner_names,
    resume_route,
    warm_up_problem,
)
from morphomove.planning.costs import edge_costs, energy_model
from morphomove.planning.optimal import ModalSearch, OptimalPlanner
from morphomove.planning.plan import Plan
from morphomove.planning.repair import first_blocked_move, repair_path
from morphomove.planning.validate import validate_plan
from morphomove.world.grid import VoxelGrid, rasterise_boxes
from morphomove.world.scenario import parse_scenario

SCENARIO = {
    "world": {"size_m": [8.0, 6.0, 2.0], "resolution_m": 0.1},
    "start": [1.0, 3.0, 0.0],
    "goal": [7.0, 3.0, 0.0],
}
WALL = ((4.0, 1.0, 0.0), (4.2, 5.0, 1.0))


class GroundOnly(Planner):
    """A toy planner: the 8-connected ground A*, never flies."""

    name = "ground-only"

    def __init__(self) -> None:
        self.calls = 0

    def plan(self, problem: PlanningProblem) -> Plan:
        self.calls += 1
        grid = problem.grid
        s = grid.world_to_cell(problem.start_m)
        g = grid.world_to_cell(problem.goal_m)
        r = astar_2d(grid.ground_free, s[:2], g[:2], 8, grid.resolution_m)
        if not r.found:
            raise NoPathError("no walk")
        cells = np.column_stack([r.path, np.zeros(len(r.path), np.int64)])
        return Plan.from_cells(cells, grid.resolution_m, r.expanded, 0.0, self.name)


@pytest.fixture
def toy() -> Iterator[GroundOnly]:
    """The toy planner, registered for one test only (the schema checks roles.PLANNERS)."""
    planner = GroundOnly()
    with roles.PLANNERS.registered(planner.name, planner):
        yield planner


def _with_wall(grid: VoxelGrid, box=WALL) -> VoxelGrid:
    occ = np.array(grid.occupied) | rasterise_boxes(grid.shape, grid.resolution_m, [box])
    occ.setflags(write=False)
    return VoxelGrid(occ, grid.resolution_m, grid.size_m)


def test_builtin_planners_are_registered() -> None:
    assert planner_names() == ["distance", "energy", "paper", "time"]
    assert isinstance(get_planner("paper"), Algorithm1Planner)
    for name in ("energy", "time", "distance"):
        p = get_planner(name)
        assert isinstance(p, OptimalPlanner) and p.name == name


def test_unknown_planner_names_the_key_and_the_choices() -> None:
    with pytest.raises(ScenarioError) as info:
        get_planner("teleport")
    assert info.value.key == "planner.objective"
    assert "'teleport'" in str(info.value) and "distance, energy, paper, time" in str(info.value)
    # the schema refuses it already, with the registry's message
    with pytest.raises(ScenarioError) as info:
        parse_scenario({**SCENARIO, "planner": {"objective": "teleport"}})
    assert info.value.key == "planner.objective"
    assert "unknown planner 'teleport': known are distance, energy, paper, time" in str(info.value)


def test_a_registered_planner_is_accepted_by_the_schema_and_plan(toy: GroundOnly) -> None:
    assert "ground-only" in planner_names()
    sc = parse_scenario({**SCENARIO, "planner": {"objective": "ground-only"}})
    p = plan(sc)
    assert toy.calls == 1 and p.objective == "ground-only" and p.modes == ["walk"]
    assert p.extras["energy_j"] > 0  # plan() adds the cost under the energy model
    validate_plan(p, sc.grid, sc.start, sc.goal)
    assert plan(sc, "paper").objective == "paper"


def test_default_repair_keeps_an_intact_route_and_replans_a_broken_one(toy: GroundOnly) -> None:
    sc = parse_scenario(SCENARIO)
    problem = PlanningProblem.from_scenario(sc)
    first = toy.plan(problem)
    assert first.cells is not None
    at = tuple(float(v) for v in sc.grid.cell_to_world(first.cells[10]))
    here = (at[0], at[1], 0.0)
    kept = toy.repair(PlanningProblem(sc.grid, here, sc.goal, sc.params), first)
    assert kept.method == "intact" and kept.expanded == 0 and kept.plan is not None
    assert np.array_equal(kept.plan.cells, resume_route(sc.grid, first.cells, here))
    assert toy.calls == 1
    walled = _with_wall(sc.grid)
    new = toy.repair(PlanningProblem(walled, here, sc.goal, sc.params), first)
    assert new.method == "scratch" and toy.calls == 2 and new.plan is not None
    assert new.expanded == new.plan.expanded_nodes > 0
    validate_plan(new.plan, walled, here, sc.goal)
    # no route on the updated map: a wall from side to side that the toy cannot fly over
    sealed = _with_wall(sc.grid, ((4.0, 0.0, 0.0), (4.2, 6.0, 1.0)))
    none = toy.repair(PlanningProblem(sealed, here, sc.goal, sc.params), first)
    assert none.plan is None and none.method == "scratch" and none.expanded == 0
    # the robot inside a revealed obstacle: nothing searched
    inside = _with_wall(sc.grid, ((at[0] - 0.2, 0.0, 0.0), (at[0] + 0.2, 6.0, 1.0)))
    stuck = toy.repair(PlanningProblem(inside, here, sc.goal, sc.params), first)
    assert stuck.plan is None and stuck.method == "none" and toy.calls == 3  # not called


def test_algorithm1_repair_keeps_a_free_route_and_replans_a_broken_one() -> None:
    sc = parse_scenario(SCENARIO)
    paper = get_planner("paper")
    problem = PlanningProblem.from_scenario(sc)
    first = paper.plan(problem)
    assert first.cells is not None
    cells = np.asarray(first.cells)
    occ = np.array(sc.grid.occupied)
    assert first_blocked_move(occ, cells, 0) == -1
    at = sc.grid.cell_to_world(cells[5])
    here = (float(at[0]), float(at[1]), 0.0)
    kept = paper.repair(PlanningProblem(sc.grid, here, sc.goal, sc.params), first)
    assert kept.method == "intact" and kept.plan is not None
    assert np.array_equal(kept.plan.cells[1:], cells[5:]) and kept.plan.modes == ["walk"]
    walled = _with_wall(sc.grid)
    wall = np.array(walled.occupied)
    m = first_blocked_move(wall, cells, 5)
    assert m > 5 and wall[tuple(cells[m])]
    new = paper.repair(PlanningProblem(walled, here, sc.goal, sc.params), first)
    assert new.method == "scratch" and new.plan is not None and new.plan.cells is not None
    assert (new.plan.cells[0] == cells[5]).all() and (new.plan.cells[-1] == cells[-1]).all()
    assert first_blocked_move(wall, np.asarray(new.plan.cells), 0) == -1
    assert new.plan.modes == ["walk"] and new.expanded > 0  # round the wall
    # seen from the hover: the new plan starts with the flight and lands beyond the wall
    hover = (3.5, 3.0, 0.55)
    up = paper.repair(PlanningProblem(walled, hover, sc.goal, sc.params), first)
    assert up.plan is not None and up.plan.modes[0] == "fly" and up.plan.modes[-1] == "walk"
    # a jump that is no neighbour move counts as blocked
    jump = np.array([[1, 1, 0], [3, 1, 0]], dtype=np.int64)
    assert first_blocked_move(np.zeros((5, 5, 2), dtype=bool), jump, 0) == 1


def test_optimal_repair_is_the_local_repair_of_the_resumed_route() -> None:
    sc = parse_scenario(SCENARIO)
    energy = get_planner("energy")
    assert isinstance(energy, OptimalPlanner)
    first = energy.plan(PlanningProblem.from_scenario(sc))
    assert first.cells is not None and set(first.extras) >= {"energy_j", "search_cost"}
    walled = _with_wall(sc.grid)
    here = (2.5, 3.0, 0.0)
    rep = energy.repair(PlanningProblem(walled, here, sc.goal, sc.params), first)
    route = resume_route(walled, first.cells, here)
    costs = edge_costs(energy_model(sc.params), "energy")
    ref = repair_path(ModalSearch(walled.shape), np.array(walled.occupied), 0.1, route, 0, costs)
    assert rep.method == ref.method == "repair" and rep.expanded == ref.expanded
    assert rep.plan is not None and np.array_equal(rep.plan.cells, ref.path)
    validate_plan(rep.plan, walled, here, sc.goal)
    kept = energy.repair(PlanningProblem(sc.grid, here, sc.goal, sc.params), first)
    assert kept.method == "intact" and kept.expanded == 0


def test_warm_up_runs_twice_and_leaves_every_planner_planning() -> None:
    problem, _ = warm_up_problem(wall=True)
    for name in planner_names():
        planner = get_planner(name)
        planner.warm_up()
        planner.warm_up()
        p = planner.plan(problem)
        assert p.objective == name
        validate_plan(p, problem.grid, problem.start_m, problem.goal_m)


def test_the_planner_role_imports_no_heavy_library() -> None:
    """The protocol module loads no kernel: numba only when a planner first plans."""
    code = (
        "import sys, morphomove.planning.base, morphomove.planning.flight.protocol\n"
        "heavy = ('numba', 'casadi', 'mujoco', 'ompl', 'matplotlib')\n"
        "print(','.join(m for m in heavy if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
