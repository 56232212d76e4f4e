"""The optimal (cell, mode) search against a reference Dijkstra (scipy) on the same graph."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from morphomove.errors import NoPathError
from morphomove.planning.base import PlanningProblem
from morphomove.planning.costs import EnergyModel, edge_costs, energy_model, estimate_plan
from morphomove.planning.optimal import OptimalPlanner, modal_search
from morphomove.planning.plan import Plan
from morphomove.planning.validate import validate_plan
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.grid import VoxelGrid
from morphomove.world.scenario import load_scenario

RES = 0.1


def _plan_modal(grid, start_m, goal_m, params, objective, shortcut=True) -> Plan:
    return OptimalPlanner(objective).plan(PlanningProblem(grid, start_m, goal_m, params, shortcut))


def _piece(model: EnergyModel, objective: str, dh: float, dz: float, walk: bool) -> float:
    """Objective cost of one move, straight from the model (independent of EdgeCosts)."""
    length = math.hypot(dh, dz)
    if walk:
        e, t = length * model.walk_energy_j_per_m, length / model.walk_speed_m_s
    else:
        t = max(dh / model.fly_speed_m_s, abs(dz) / model.climb_speed_m_s)
        e = model.fly_power_w * t + model.climb_energy_j_per_m * max(dz, 0.0)
    return {"energy": e, "time": t, "distance": length}[objective]


def reference_cost(occ: np.ndarray, start: tuple, goal: tuple, objective: str) -> float:
    """Dijkstra (scipy.sparse.csgraph) on the (cell, mode) graph built edge by edge."""
    model = energy_model(DEFAULT_PARAMS)
    nx, ny, nz = occ.shape
    idx = np.arange(occ.size).reshape(occ.shape)
    rows, cols, w = [], [], []
    sw = {"energy": model.takeoff_energy_j, "time": model.takeoff_time_s, "distance": 0.0}
    lw = {"energy": model.landing_energy_j, "time": model.landing_time_s, "distance": 0.0}
    for i, j, k in itertools.product(range(nx), range(ny), range(nz)):
        if occ[i, j, k]:
            continue
        if k == 0:
            for di, dj in itertools.product((-1, 0, 1), repeat=2):
                a, b = i + di, j + dj
                if (di, dj) == (0, 0) or not (0 <= a < nx and 0 <= b < ny) or occ[a, b, 0]:
                    continue
                if di and dj and (occ[a, j, 0] or occ[i, b, 0]):
                    continue
                rows.append(idx[i, j, 0])
                cols.append(idx[a, b, 0])
                w.append(_piece(model, objective, RES * math.hypot(di, dj), 0.0, True))
            if nz > 1 and not occ[i, j, 1]:
                rows.append(idx[i, j, 0])
                cols.append(idx[i, j, 1])
                w.append(sw[objective] + _piece(model, objective, 0.0, 1.5 * RES, False))
            continue
        for d in itertools.product((-1, 0, 1), repeat=3):
            if d == (0, 0, 0):
                continue
            a, b, e = i + d[0], j + d[1], k + d[2]
            if not (0 <= a < nx and 0 <= b < ny and 1 <= e < nz):
                continue
            spans = itertools.product(*[(0, x) if x else (0,) for x in d])
            if any(occ[i + x, j + y, k + z] for x, y, z in spans):
                continue
            rows.append(idx[i, j, k])
            cols.append(idx[a, b, e])
            w.append(_piece(model, objective, RES * math.hypot(d[0], d[1]), RES * d[2], False))
        if k == 1 and not occ[i, j, 0]:
            rows.append(idx[i, j, 1])
            cols.append(idx[i, j, 0])
            w.append(lw[objective] + _piece(model, objective, 0.0, -1.5 * RES, False))
    graph = coo_matrix((w, (rows, cols)), shape=(occ.size, occ.size)).tocsr()
    dist = dijkstra(graph, directed=True, indices=idx[start])
    return float(dist[idx[goal]])


@st.composite
def worlds(draw: st.DrawFn) -> tuple[np.ndarray, tuple, tuple]:
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    shape = (draw(st.integers(3, 7)), draw(st.integers(3, 7)), draw(st.integers(1, 4)))
    occ = rng.random(shape) < draw(st.floats(0.0, 0.45))
    # walls across the ground make flying necessary often
    if draw(st.booleans()) and shape[0] > 2:
        occ[shape[0] // 2, :, : draw(st.integers(1, shape[2]))] = True
    free = np.argwhere(~occ)
    if len(free) < 2:
        occ[0, 0, 0] = occ[-1, -1, 0] = False
        free = np.argwhere(~occ)
    ground = free[free[:, 2] == 0]
    pool = ground if len(ground) >= 2 and draw(st.booleans()) else free
    a, b = rng.choice(len(pool), size=2, replace=len(pool) < 2)
    return occ, tuple(int(v) for v in pool[a]), tuple(int(v) for v in pool[b])


@pytest.mark.parametrize("objective", ["energy", "time", "distance"])
@settings(max_examples=60, deadline=None)
@given(world=worlds())
def test_search_is_optimal_against_reference_dijkstra(objective: str, world: tuple) -> None:
    occ, start, goal = world
    costs = edge_costs(energy_model(DEFAULT_PARAMS), objective)
    res = modal_search(occ, RES, start, goal, costs)
    ref = reference_cost(occ, start, goal, objective)
    if not math.isfinite(ref):
        assert not res.found
        return
    assert res.found
    # exact up to the cross-track tie-break (at most 1e-9 of a cell cost per cell off the line)
    assert res.cost == pytest.approx(ref, rel=1e-7, abs=1e-9)
    # the path is a chain of graph moves from start to goal through free cells
    assert tuple(res.path[0]) == start and tuple(res.path[-1]) == goal
    assert not occ[tuple(res.path.T)].any()
    steps = np.abs(np.diff(res.path, axis=0))
    assert steps.max(initial=0) <= 1


@pytest.mark.parametrize("objective", ["energy", "time", "distance"])
@settings(max_examples=40, deadline=None)
@given(world=worlds())
def test_plans_are_valid_and_estimate_equals_search_cost(objective: str, world: tuple) -> None:
    occ, start, goal = world
    occ = occ.copy()
    occ.setflags(write=False)
    grid = VoxelGrid(occ, RES, tuple(float(n) * RES for n in occ.shape))  # type: ignore[arg-type]
    s_m = tuple(grid.cell_to_world(start) * [1, 1, start[2] != 0])
    g_m = tuple(grid.cell_to_world(goal) * [1, 1, goal[2] != 0])
    if not math.isfinite(reference_cost(occ, start, goal, objective)):
        with pytest.raises(NoPathError):
            _plan_modal(grid, s_m, g_m, DEFAULT_PARAMS, objective)
        return
    raw = _plan_modal(grid, s_m, g_m, DEFAULT_PARAMS, objective, shortcut=False)
    short = _plan_modal(grid, s_m, g_m, DEFAULT_PARAMS, objective, shortcut=True)
    for p in (raw, short):
        validate_plan(p, grid, s_m, g_m)
    key = {"energy": "energy_j", "time": "time_s", "distance": None}[objective]
    value = raw.length_m if key is None else raw.extras[key]
    assert value == pytest.approx(raw.extras["search_cost"], rel=1e-9, abs=1e-9)
    # shortcutting never makes the objective worse
    short_value = short.length_m if key is None else short.extras[key]
    assert short_value <= value * (1 + 1e-9) + 1e-9


BUILTINS = ["paper-barrier", "pen", "two-walls", "detour", "open-field"]


@pytest.mark.parametrize("name", BUILTINS)
def test_builtins_energy_never_worse_than_paper(name: str) -> None:
    from morphomove.planning.algorithm1 import plan_bimodal_grid

    sc = load_scenario(name)
    paper = estimate_plan(plan_bimodal_grid(sc.grid, sc.start, sc.goal), sc.params)
    for objective in ("energy", "time", "distance"):
        plan = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, objective)
        validate_plan(plan, sc.grid, sc.start, sc.goal)
        if objective == "energy":
            assert plan.extras["energy_j"] <= paper.energy_j * (1 + 1e-9)
        if objective == "time":
            assert plan.extras["time_s"] <= paper.time_s * (1 + 1e-9)


def test_no_path_raises() -> None:
    occ = np.zeros((4, 4, 2), dtype=bool)
    occ[2, :, :] = True
    occ.setflags(write=False)
    grid = VoxelGrid(occ, RES, (0.4, 0.4, 0.2))
    with pytest.raises(NoPathError):
        _plan_modal(grid, (0.05, 0.05, 0.0), (0.35, 0.35, 0.0), DEFAULT_PARAMS, "energy")


def test_plan_json_has_objective_and_costs() -> None:
    sc = load_scenario("paper-barrier")
    out = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, "time").to_json()
    assert out["objective"] == "time"
    assert out["energy_j"] > 0 and out["time_s"] > 0
    assert Plan.from_json(out).objective == "time"


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    kind=st.sampled_from(["wall", "gaps", "pen", "barrier", "clutter"]),
)
def test_energy_objective_never_worse_than_paper_on_random_worlds(seed: int, kind: str) -> None:
    from morphomove.planning.algorithm1 import plan_bimodal_grid
    from morphomove.world.random_worlds import random_scenario
    from morphomove.world.scenario import parse_scenario

    sc = parse_scenario(random_scenario(np.random.default_rng(seed), kind, resolution_m=0.2))
    paper = estimate_plan(plan_bimodal_grid(sc.grid, sc.start, sc.goal), sc.params)
    for shortcut in (False, True):
        ours = _plan_modal(sc.grid, sc.start, sc.goal, sc.params, "energy", shortcut=shortcut)
        assert ours.extras["energy_j"] <= paper.energy_j * (1 + 1e-9)
