"""Sampling-based flight legs (OMPL) in Algorithm 1: exact validity, seeds, exits 2 and 3."""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pytest

from morphomove import roles
from morphomove.cli import main
from morphomove.errors import InvalidPlanError, NoPathError, ScenarioError
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.planning.algorithm1 import plan_gridless
from morphomove.planning.base import PlanningProblem, get_planner, plan
from morphomove.planning.flight.landing import lower_landing
from morphomove.planning.flight.leg import FlightLeg, OmplFlightPlanner
from morphomove.planning.flight.planners import FLIGHT_PLANNERS, FlightSettings
from morphomove.planning.flight.refine import tighten_path
from morphomove.planning.flight.space import require_ompl
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.planning.repair import route_is_free, with_revealed
from morphomove.planning.validate import validate_plan
from morphomove.status import ExitStatus
from morphomove.world.random_worlds import random_scenario
from morphomove.world.scenario import load_scenario, parse_scenario
from morphomove.world.sites import main as sites_main
from morphomove.world.sites import random_site
from morphomove.world.spatial import BoxIndex

pytest.importorskip("ompl")

SEALED = """\
world:
  size_m: [4.0, 4.0, 2.0]
  resolution_m: 0.1
  obstacles:   # four walls up to the ceiling around the goal
    - box: {min: [2.5, 2.5, 0.0], max: [3.5, 2.6, 2.0]}
    - box: {min: [2.5, 3.4, 0.0], max: [3.5, 3.5, 2.0]}
    - box: {min: [2.5, 2.5, 0.0], max: [2.6, 3.5, 2.0]}
    - box: {min: [3.4, 2.5, 0.0], max: [3.5, 3.5, 2.0]}
start: [0.5, 0.5, 0.0]
goal: [3.0, 3.0, 0.0]
planner: {flight: rrt-connect, flight_time_s: 0.2}
"""


def _index(sc) -> BoxIndex:
    return BoxIndex.build(sc.boxes, sc.spec.planner.inflation_m)


def _flights(p: Plan) -> list[Segment]:
    return [s for s in p.segments if s.mode is Mode.FLY]


@dataclass(frozen=True)
class _Recorded(OmplFlightPlanner):
    """An OMPL flight planner that records the legs it plans."""

    legs: list[FlightLeg] = field(default_factory=list, compare=False)

    def plan_leg(self, *args, **kwargs) -> FlightLeg:
        leg = super().plan_leg(*args, **kwargs)
        self.legs.append(leg)
        return leg


def _legs_of(monkeypatch, rates: dict[str, float] | None = None) -> list[FlightLeg]:
    """The legs Algorithm 1 plans from now on: every OMPL planner re-registered (in a copy of
    the registry, for this test only) as a recording one, at ``rates`` iterations per second
    where given (a factor on the registered rate under the key ``"*"``)."""
    legs: list[FlightLeg] = []
    registry = roles.FLIGHT_PLANNERS.copy()
    monkeypatch.setattr(roles, "FLIGHT_PLANNERS", registry)
    rates = rates or {}
    for name in registry.names():
        planner = registry.get(name)
        if not isinstance(planner, OmplFlightPlanner):
            continue
        rate = rates.get(name, planner.iterations_per_s * rates.get("*", 1.0))
        fields = {**asdict(planner), "iterations_per_s": rate}
        registry.register(name, _Recorded(**fields, legs=legs), replace=True)
    return legs


def test_the_flight_names_are_the_registered_ones() -> None:
    assert FLIGHT_PLANNERS == ("astar", "rrt-connect", "rrtstar", "informed-rrtstar", "bitstar")
    assert list(FLIGHT_PLANNERS) == roles.FLIGHT_PLANNERS.names()
    assert not FlightSettings("astar").sampled and FlightSettings("bitstar").sampled


def test_an_unknown_flight_planner_gets_the_registry_message() -> None:
    with pytest.raises(ScenarioError, match="did you mean 'rrt-connect'") as err:
        FlightSettings("rrt-conect").flight_planner()
    assert err.value.key == "planner.flight"


class _StraightHop:
    """A user flight planner: up, straight over to the goal's column, down (no OMPL)."""

    name = "straight-hop"
    sampled = True
    needs_ompl = False

    def iterations(self, time_s: float) -> int:
        return 0

    def plan_leg(self, index, size_m, resolution_m, start_m, goal_m, landable, settings):
        top = size_m[2] - resolution_m / 2
        points = np.array([start_m, [*start_m[:2], top], [*goal_m[:2], top], goal_m], float)
        cell = (int(goal_m[0] // resolution_m), int(goal_m[1] // resolution_m))
        return FlightLeg(points, cell, 0.0)


def test_a_registered_flight_planner_plans_the_paper_planners_flights(monkeypatch) -> None:
    registry = roles.FLIGHT_PLANNERS.copy()
    registry.register("straight-hop", _StraightHop(), "up, across, down")
    monkeypatch.setattr(roles, "FLIGHT_PLANNERS", registry)
    sc = load_scenario("paper-barrier")
    problem = replace(PlanningProblem.from_scenario(sc), index=_index(sc))
    problem = replace(problem, flight=FlightSettings("straight-hop"))
    p = get_planner("paper").plan(problem)
    assert p.modes[:2] == ["walk", "fly"] and p.extras["flight_planner"] == "straight-hop"
    np.testing.assert_allclose(p.segments[-1].points[-1][:2], sc.goal[:2], atol=0.1)


@pytest.mark.parametrize("flight", ["rrt-connect", "rrtstar", "informed-rrtstar", "bitstar"])
def test_every_planner_flies_over_the_paper_barrier_exactly_validated(flight) -> None:
    sc = load_scenario("paper-barrier").replace(flight=flight, flight_time_s=0.1)
    p = plan(sc)
    validate_plan(p, sc.grid, sc.start, sc.goal, index=_index(sc))
    assert p.modes == ["walk", "fly", "walk"]
    assert p.cells is None and p.extras["flight_planner"] == flight
    # it lands beyond the barrier (x = 4.0 .. 4.2 in the paper's world), as Algorithm 1 does
    fly = _flights(p)[0].points
    assert fly[0, 2] == 0.0 and fly[-1, 2] == 0.0 and fly[-1, 0] > fly[0, 0]
    assert fly[1:-1, 2].min() > 0.0


@pytest.mark.parametrize("seed", range(6))
def test_rrt_connect_plans_on_random_worlds_pass_the_exact_checks(seed) -> None:
    rng = np.random.default_rng(seed)
    kind = ("wall", "gaps", "pen", "barrier", "clutter")[seed % 5]
    sc = parse_scenario(random_scenario(rng, kind)).replace(
        objective="paper", flight="rrt-connect", flight_time_s=0.5
    )
    astar = plan(sc.replace(flight="astar"))
    sampled = plan(sc)
    report = validate_plan(sampled, sc.grid, sc.start, sc.goal, index=_index(sc))
    assert report.n_segments == len(sampled.segments)
    # flies exactly where Algorithm 1 has to: both walk only, or both fly
    assert ("fly" in astar.modes) == ("fly" in sampled.modes)


def test_same_seed_same_plan_and_another_seed_another_plan() -> None:
    sc = load_scenario("two-walls").replace(objective="paper", flight="rrt-connect")
    a, b = plan(sc), plan(sc)
    c = plan(sc.replace(flight_seed=7))
    assert [s.mode for s in a.segments] == [s.mode for s in b.segments]
    assert all(
        np.array_equal(x.points, y.points) for x, y in zip(a.segments, b.segments, strict=False)
    )
    assert not all(
        len(x.points) == len(y.points) and np.array_equal(x.points, y.points)
        for x, y in zip(a.segments, c.segments, strict=False)
    )


@pytest.mark.parametrize("flight", ["rrt-connect", "rrtstar", "informed-rrtstar", "bitstar"])
def test_same_seed_same_plan_for_every_sampled_planner(flight, monkeypatch) -> None:
    # a quarter of the measured rates: the counts end far within the budget on a busy machine
    sc = load_scenario("two-walls").replace(objective="paper", flight=flight)
    legs = _legs_of(monkeypatch, {"*": 0.25})
    a = plan(sc)
    b = plan(sc)
    assert [s.mode for s in a.segments] == [s.mode for s in b.segments]
    for x, y in zip(a.segments, b.segments, strict=True):
        np.testing.assert_array_equal(x.points, y.points)
    assert legs and not any(leg.timed_out for leg in legs)
    half = len(legs) // 2
    assert [leg.iterations for leg in legs[:half]] == [leg.iterations for leg in legs[half:]]


@pytest.mark.parametrize(
    ("flight", "count"), [("rrtstar", 20), ("informed-rrtstar", 20), ("bitstar", 200)]
)
def test_the_anytime_planners_stop_on_their_iteration_count(flight, count, monkeypatch) -> None:
    # counts at which each holds a solution over paper-barrier (BIT* iterations are edges)
    sc = load_scenario("paper-barrier").replace(flight=flight, flight_time_s=0.5)
    legs = _legs_of(monkeypatch, {flight: count / 0.5})
    p = plan(sc)
    validate_plan(p, sc.grid, sc.start, sc.goal, index=_index(sc))
    (leg,) = legs
    assert FlightSettings(flight, 0.5).iterations() == count
    assert leg.iterations == count + 1 and not leg.timed_out  # the next evaluation stops it


def test_an_anytime_planner_without_a_solution_at_its_count_goes_on(monkeypatch) -> None:
    sc = load_scenario("paper-barrier").replace(flight="bitstar", flight_time_s=0.5)
    legs = _legs_of(monkeypatch, {"bitstar": 2.0})  # one edge: no solution yet
    assert "fly" in plan(sc).modes
    (leg,) = legs
    assert leg.iterations > 2 and not leg.timed_out


def test_the_time_budget_bounds_a_count_that_does_not_fit(monkeypatch) -> None:
    sc = load_scenario("paper-barrier").replace(flight="rrtstar", flight_time_s=0.05)
    legs = _legs_of(monkeypatch, {"rrtstar": 1e9})  # far more than fit in 0.05 s
    plan(sc)
    (leg,) = legs
    assert leg.timed_out and leg.iterations < sc.spec.planner.flight_time_s * 1e9


def test_a_goal_in_the_air_ends_the_flight_there() -> None:
    sc = load_scenario("paper-barrier").replace(flight="rrt-connect")
    goal = (sc.goal[0], sc.goal[1], 1.05)
    p = plan(sc.replace(goal=list(goal)))
    validate_plan(p, sc.grid, sc.start, goal, index=_index(sc))
    assert p.modes[-1] == "fly"


def test_the_exact_check_catches_a_flight_through_a_box() -> None:
    sc = load_scenario("paper-barrier").replace(flight="rrt-connect")
    p = plan(sc)
    n = p.modes.index("fly")
    fly = p.segments[n].points
    straight = np.array(
        [fly[0], [fly[0, 0], fly[0, 1], 0.1], [fly[-1, 0], fly[-1, 1], 0.1], fly[-1]]
    )
    bad = Plan((*p.segments[:n], Segment(Mode.FLY, straight), *p.segments[n + 1 :]), 0, 0.0)
    with pytest.raises(InvalidPlanError, match="enters a box"):
        validate_plan(bad, sc.grid, sc.start, sc.goal, index=_index(sc))


def test_a_sealed_goal_is_exit_3_naming_the_budget(tmp_path, capsys) -> None:
    path = tmp_path / "sealed.yaml"
    path.write_text(SEALED)
    assert main(["plan", str(path)]) == 3
    err = capsys.readouterr().err
    assert "found no path within planner.flight_time_s = 0.2 s" in err
    assert "Traceback" not in err and "leak" not in err


@pytest.mark.parametrize(
    ("line", "key"),
    [
        ("planner: {flight: teleport}", "planner.flight"),
        ("planner: {flight: rrt-connect, flight_time_s: 0.0}", "planner.flight_time_s"),
        ("planner: {flight: rrt-connect, flight_time_s: 1.0e+6}", "planner.flight_time_s"),
        ("planner: {flight: rrt-connect, flight_time_s: '1'}", "planner.flight_time_s"),
        ("planner: {flight: rrt-connect, flight_seed: 0}", "planner.flight_seed"),
        ("planner: {flight: bitstar, objective: energy}", "planner.flight"),
    ],
)
def test_bad_flight_settings_exit_2_naming_the_key(tmp_path, capsys, line, key) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(SEALED.replace("planner: {flight: rrt-connect, flight_time_s: 0.2}", line))
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"error: {key}: " in err and "Traceback" not in err


def test_the_cli_flight_option_overrides_the_scenario(capsys) -> None:
    assert main(["plan", "paper-barrier", "--objective", "paper", "--flight", "rrt-connect"]) == 0
    assert "fly" in capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        main(["plan", "paper-barrier", "--flight", "teleport"])
    assert info.value.code == 2
    assert "argument --flight: unknown flight planner 'teleport'" in capsys.readouterr().err


def test_without_ompl_a_sampled_flight_is_exit_2_naming_the_key(monkeypatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ompl", None)
    with pytest.raises(ScenarioError, match="OMPL, which is not installed"):
        require_ompl()
    assert main(["plan", "paper-barrier", "--objective", "paper", "--flight", "bitstar"]) == 2
    assert "error: planner.flight: " in capsys.readouterr().err
    assert main(["plan", "paper-barrier", "--objective", "paper"]) == 0  # astar needs no OMPL


HIDDEN_WALL = ((3.5, 0.0, 1.2), (3.8, 4.0, 2.0))
"""A hidden wall on top of paper-barrier's (1.2 m -> 2.0 m), across every flight over it."""


def test_a_repair_replans_a_blocked_flight_with_the_same_sampled_planner() -> None:
    sc = load_scenario("paper-barrier").replace(flight="rrt-connect")
    problem = PlanningProblem.from_scenario(sc)
    first = get_planner("paper").plan(problem)
    known = replace(problem, revealed=(HIDDEN_WALL,))
    grid, index = with_revealed(problem.grid, problem.index, known.revealed)
    assert not route_is_free(first, grid, index)  # the wall cuts the first flight
    rep = get_planner("paper").repair(known, first)
    assert rep.method == "scratch" and rep.plan is not None
    assert rep.plan.cells is None  # sampled flights, not a 3D A* grid route
    assert rep.plan.extras["flight_planner"] == "rrt-connect"
    validate_plan(rep.plan, grid, sc.start, sc.goal, index=index)
    assert max(s.points[:, 2].max() for s in rep.plan.segments) > 2.0  # over the taller wall


def test_a_repair_keeps_a_free_sampled_route_from_the_robot_on() -> None:
    sc = load_scenario("paper-barrier").replace(flight="rrt-connect")
    problem = PlanningProblem.from_scenario(sc)
    first = get_planner("paper").plan(problem)
    here = (2.025, 2.025, 0.0)  # a cell centre on the first walk
    rep = get_planner("paper").repair(replace(problem, start_m=here), first)
    assert rep.method == "intact" and rep.plan is not None
    np.testing.assert_allclose(rep.plan.segments[0].points[0], here, atol=1e-9)
    np.testing.assert_allclose(rep.plan.segments[-1].points[-1], first.segments[-1].points[-1])
    validate_plan(rep.plan, problem.grid, here, sc.goal, index=problem.index)


def test_a_site_plans_walk_fly_walk_without_a_voxel_grid() -> None:
    site = random_site(np.random.default_rng(2), (30.0, 30.0, 10.0), 60)
    settings = FlightSettings("rrt-connect", 0.5, 3)
    p, ground, index = plan_gridless(
        site.size_m, 0.05, site.boxes, site.start_m, site.goal_m, settings
    )
    assert ground.shape == (600, 600, 1)  # area, not volume
    validate_plan(p, ground, site.start_m, site.goal_m, index=index)
    assert p.modes[0] == "walk" and "fly" in p.modes and p.modes[-1] == "walk"


def test_nowhere_to_land_is_no_path() -> None:
    site = random_site(np.random.default_rng(0), (10.0, 10.0, 6.0), 1)
    # the barrier grown over the whole far half, the goal under it: no ground to land on
    (lo, hi) = site.boxes[0]
    boxes = (((lo[0], 0.0, 0.0), (10.0, 10.0, hi[2])),)
    with pytest.raises(NoPathError, match="no landable ground"):
        plan_gridless(
            site.size_m, 0.1, boxes, site.start_m, (8.0, 5.0, 0.0), FlightSettings("rrt-connect")
        )


def test_the_cli_plans_a_fine_site_file_without_a_3d_grid(tmp_path, capsys) -> None:
    site_path, out = tmp_path / "site.yaml", tmp_path / "plan.json"
    assert sites_main(["--seed", "0", "--out", str(site_path)]) == 0
    sc = load_scenario(site_path)
    assert sc.spec.world.resolution_m == 0.05 and len(sc.boxes) == 240
    assert not sc.needs_voxel_grid  # 2000 x 2000 ground cells, not 1.6 G voxels
    assert main(["plan", str(site_path), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [s["mode"] for s in data["segments"]] == ["walk", "fly", "walk"]
    capsys.readouterr()
    # an objective that searches the 3D grid is refused naming the limit, exit 2
    assert main(["plan", str(site_path), "--objective", "energy"]) == 2
    err = capsys.readouterr().err
    assert "planner.flight" in err


def test_an_objective_that_needs_the_3d_grid_names_the_cell_limit(tmp_path, capsys) -> None:
    site = random_site(np.random.default_rng(0), (20.0, 20.0, 8.0), 20)
    data = site.to_scenario(0.05, flight="rrt-connect")
    assert data["world"]["max_cells"] == 400 * 400  # the ground layer's cells
    path = tmp_path / "site.yaml"
    data["planner"] = {"objective": "energy"}
    path.write_text(json.dumps(data))
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert "world.max_cells" in err and "sampling-based planner.flight" in err


@pytest.mark.parametrize("flight", FLIGHT_PLANNERS)
def test_every_flight_over_the_paper_barrier_is_nearly_the_shortest(flight) -> None:
    # the wall spans x 3.5..3.8 and is 1.2 m high; the take-off cell's centre is x = 3.475:
    # any flight climbs 1.2 m, crosses at least 0.325 m and descends 1.2 m
    sc = load_scenario("paper-barrier").replace(flight=flight, flight_time_s=0.2)
    p = plan(sc)
    fly = sum(s.length_m for s in p.segments if s.mode is Mode.FLY)
    assert fly <= 1.03 * (1.2 + 0.325 + 1.2)


def test_tightening_pulls_a_detour_taut_and_stays_free() -> None:
    index = BoxIndex.build([((1.0, -5.0, 0.0), (2.0, 5.0, 1.0))])  # a wall across x 1..2
    detour = np.array([[0.0, 0.0, 0.5], [0.0, 3.0, 2.0], [3.0, 3.0, 2.0], [3.0, 0.0, 0.5]])
    taut = tighten_path(detour, index, 0.1, 4)
    assert index.polyline_free(taut)
    np.testing.assert_allclose(taut[[0, -1]], detour[[0, -1]])
    length = np.linalg.norm(np.diff(taut, axis=0), axis=1).sum()
    assert length < 0.85 * np.linalg.norm(np.diff(detour, axis=0), axis=1).sum()  # corners cut


def test_the_landing_point_goes_down_as_far_as_its_segment_is_free() -> None:
    index = BoxIndex.build([((1.0, -1.0, 0.0), (2.0, 1.0, 1.0))])
    path = np.array([[1.5, 0.0, 1.2], [3.0, 0.0, 1.8]])  # last point beyond the box
    low = lower_landing(path, index, 0.05)
    assert index.segment_free(low[0], low[-1])
    np.testing.assert_allclose(low[-1, :2], path[-1, :2])  # straight down
    # bounded by the box's far top edge (2, ., 1): the line from (1.5, 1.2) through it
    # reaches x = 3 at z = 1.2 - 0.2 / 0.5 * 1.5 = 0.6
    assert low[-1, 2] == pytest.approx(0.6, abs=0.01)


def _small_site(tmp_path, hidden: bool = False):
    site = random_site(np.random.default_rng(0), (20.0, 20.0, 8.0), 20)
    data = site.to_scenario(0.05, flight="rrt-connect")  # max_cells: the ground layer's
    if hidden:  # a low wall across the first walk, seen 1.5 m ahead
        wall = {"box": {"min": [4.0, 9.0, 0.0], "max": [4.2, 11.0, 0.5]}}
        data["world"]["hidden_obstacles"] = [wall]
    path = tmp_path / "site.yaml"
    path.write_text(json.dumps(data))
    return path


def test_a_mission_runs_on_a_site_too_large_for_its_3d_grid(tmp_path, capsys) -> None:
    # 400 x 400 x 160 voxels would exceed world.max_cells (the ground layer's 400 x 400): the
    # mission's known map is the ground layer, its flights checked against the box index
    path, out = _small_site(tmp_path), tmp_path / "run.json"
    assert main(["mission", str(path), "--sim", "kinematic", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["status"] == "reached"
    assert data["modes_executed"] == ["walk", "fly", "walk"]


def test_a_mission_on_such_a_site_repairs_around_a_hidden_wall(tmp_path) -> None:
    sc = load_scenario(_small_site(tmp_path, hidden=True))
    result = run_mission(sc, MissionOptions(plant="kinematic"))
    assert result.status is ExitStatus.REACHED
    assert len(result.replans) >= 1 and len(result.plans) >= 2
    # the kinematic plant is built from the true world: it stops at the wall unless the
    # repaired route goes around or over it
    first, last = result.plans[0], result.plans[-1]
    assert first.length_m != last.length_m


@pytest.mark.slow
def test_the_generated_100_m_site_runs_as_a_mission(tmp_path, capsys) -> None:
    site_path, out = tmp_path / "site.yaml", tmp_path / "run.json"
    assert sites_main(["--seed", "0", "--out", str(site_path)]) == 0
    assert main(["mission", str(site_path), "--sim", "kinematic", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["status"] == "reached" and data["modes_executed"] == ["walk", "fly", "walk"]


def test_compare_flight_adds_the_sampled_flight_column(tmp_path, capsys) -> None:
    out = tmp_path / "compare.json"
    args = ["compare", "--random", "0", "--objectives", "paper", "--flight", "rrt-connect"]
    assert main([*args, "--json", str(out)]) == 0
    assert "flight length = rrt-connect / shortcut 3D A*" in capsys.readouterr().out
    flight = json.loads(out.read_text())["flight"]
    summary = flight["summary"]
    assert summary["worlds"] >= 3 and summary["planned"] == summary["worlds"]
    assert summary["length_ratio_median"] < 1.05
    assert {r["name"] for r in flight["scenarios"]} >= {"paper-barrier", "two-walls"}
    with pytest.raises(SystemExit) as info:
        main(["compare", "--flight", "astar"])
    assert info.value.code == 2
    assert "astar is the reference" in capsys.readouterr().err
