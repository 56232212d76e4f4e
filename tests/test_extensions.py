"""How to extend MorphoMove, executable: one new implementation of every role, from outside
the package, each run through the command line and the Python API.

The docs page ``docs/guide/extending.md`` ("How to extend") includes the code between the
``--8<--`` markers, so the page shows exactly what the tests run. Each extension is one class
or function and one ``register_*`` call; nothing inside ``src/`` changes. Each test registers
its extension for itself (a fixture) and forgets it afterwards, so the registries end as the
built-ins. The roles are in three modules, each under the project's 400 lines: this one (what
a mission runs with: a ground planner, a flight planner, a walk controller, a sensor),
``tests/test_extensions_batch.py`` (a trial kind, an experiment, a batch backend) and
``tests/test_extensions_plant.py`` (a plant that simulates physics and flies).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.typing import NDArray

from morphomove import roles
from morphomove.cli import main
from morphomove.control.base import WalkSettings, register_walk_controller
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.measurements import Measurement, OdometryMeasurement, PoseMeasurement
from morphomove.control.mpc_config import MPCConfig
from morphomove.control.open_loop import nominal_cycle
from morphomove.control.reference import PathReference, point_at
from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.experiments import run_experiment
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.planning.base import Planner, PlanningProblem, plan, register_planner
from morphomove.planning.flight.protocol import FlightLeg, FlightSettings
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.sim.registry import make_plant
from morphomove.sim.sensors import IdealSensor, TrueState, register_sensor
from morphomove.status import ExitStatus
from morphomove.world.scenario import load_scenario, parse_scenario
from morphomove.world.spatial import BoxIndex

CLEAR: dict[str, Any] = {  # a field whose straight line from start to goal is free
    "name": "clear",
    "world": {
        "size_m": [6.0, 4.0, 2.0],
        "resolution_m": 0.1,
        "obstacles": [{"box": {"min": [2.0, 3.0, 0.0], "max": [3.0, 3.5, 0.8]}}],
    },
    "start": [0.5, 0.5, 0.0],
    "goal": [5.5, 2.0, 0.0],
}


def _json(path: Path) -> dict[str, Any]:
    document: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return document


def _yaml(path: Path, data: dict[str, Any]) -> str:
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


# --8<-- [start:planner]
class StraightPlanner(Planner):
    """Walk the straight line from start to goal when every ground cell on it is free."""

    name = "straight"

    def plan(self, problem: PlanningProblem) -> Plan:
        t0 = time.perf_counter()
        grid = problem.grid
        start, goal = np.array(problem.start_m), np.array(problem.goal_m)
        n = max(2, math.ceil(np.linalg.norm(goal - start) / (0.5 * grid.resolution_m)) + 1)
        line = np.linspace(start, goal, n) * np.array([1.0, 1.0, 0.0])
        cells = np.array([grid.world_to_cell(p)[:2] for p in line])
        if not grid.ground_free[cells[:, 0], cells[:, 1]].all():
            raise NoPathError("the straight line is blocked")
        walk = Segment(Mode.WALK, line[[0, -1]])
        return Plan((walk,), 0, time.perf_counter() - t0, self.name)


# --8<-- [end:planner]


def with_straight() -> Iterator[str]:
    """Ground planner ``straight`` for one test."""
    # --8<-- [start:register-planner]
    register_planner("straight", StraightPlanner())
    # --8<-- [end:register-planner]
    yield "straight"
    roles.PLANNERS.unregister("straight")


straight = pytest.fixture(with_straight, name="straight")


def test_a_ground_planner_plans_from_the_cli_and_the_api(straight, tmp_path):
    scenario = _yaml(tmp_path / "clear.yaml", CLEAR)
    out = tmp_path / "plan.json"
    assert main(["plan", scenario, "--objective", straight, "--json", str(out)]) == 0
    document = _json(out)
    assert document["objective"] == straight
    assert [s["mode"] for s in document["segments"]] == ["walk"]
    result = plan(load_scenario(scenario), straight)
    assert result.objective == straight and result.extras["energy_j"] > 0
    assert result.length_m == pytest.approx(math.dist(CLEAR["start"], CLEAR["goal"]))
    assert main(["plan", "paper-barrier", "--objective", straight]) == 3  # the wall: no path


def test_a_ground_planner_plans_a_mission(straight, tmp_path):
    scenario = load_scenario(_yaml(tmp_path / "clear.yaml", CLEAR))
    options = MissionOptions(plant="kinematic", planner=straight, walker="open-loop")
    result = run_mission(scenario, options)
    assert result.status is ExitStatus.REACHED
    assert result.objective == straight and result.modes_executed == ["walk"]


# --8<-- [start:flight-planner]
@dataclass(frozen=True)
class HopFlightPlanner:
    """Flight legs straight up, across above every obstacle, and straight down onto the
    landable ground cell nearest the goal (or to the goal itself when it is in the air)."""

    name: str = "hop"
    sampled: bool = True  # it plans each leg itself, against the exact boxes
    needs_ompl: bool = False

    def iterations(self, time_s: float) -> int:
        return 0  # nothing iterates

    def plan_leg(
        self,
        index: BoxIndex,
        size_m: tuple[float, float, float],
        resolution_m: float,
        start_m: NDArray[np.float64],
        goal_m: NDArray[np.float64],
        landable: NDArray[np.bool_],
        settings: FlightSettings,
    ) -> FlightLeg:
        t0 = time.perf_counter()
        top = float(index.hi[:, 2].max()) if index.n_boxes else 0.0
        cruise = min(max(top, float(goal_m[2])) + 2 * resolution_m, size_m[2] - resolution_m)
        landing: tuple[int, int] | None = None
        end = np.asarray(goal_m, dtype=float)
        if end[2] == 0.0:  # land on the landable cell nearest the goal
            cells = np.argwhere(landable)
            if not len(cells):
                raise NoPathError("nowhere left to land")
            centres = (cells + 0.5) * resolution_m
            best = int(np.argmin(np.linalg.norm(centres - end[:2], axis=1)))
            landing = (int(cells[best][0]), int(cells[best][1]))
            end = np.array([*centres[best], 0.0])
        points = np.array([start_m, [*start_m[:2], cruise], [*end[:2], cruise], end], dtype=float)
        if not index.polyline_free(points):
            raise NoPathError(f"no hop above the obstacles under {size_m[2]} m")
        return FlightLeg(points, landing, time.perf_counter() - t0)


# --8<-- [end:flight-planner]


def with_hop() -> Iterator[str]:
    """Flight planner ``hop`` for one test."""
    # --8<-- [start:register-flight-planner]
    roles.FLIGHT_PLANNERS.register("hop", HopFlightPlanner(), "up, across and down")
    # --8<-- [end:register-flight-planner]
    yield "hop"
    roles.FLIGHT_PLANNERS.unregister("hop")


hop = pytest.fixture(with_hop, name="hop")


def test_a_flight_planner_plans_the_flights_of_the_paper_planner(hop, tmp_path):
    data = load_scenario("paper-barrier").spec.model_dump(mode="json", exclude_unset=True)
    scenario = _yaml(tmp_path / "hop.yaml", {**data, "planner": {"flight": hop}})
    out = tmp_path / "plan.json"
    assert main(["plan", scenario, "--json", str(out)]) == 0
    document = _json(out)
    assert [s["mode"] for s in document["segments"]] == ["walk", "fly", "walk"]
    assert document["flight_planner"] == hop
    flight = plan(load_scenario(scenario)).segments[1].points
    assert flight[1, 2] == flight[2, 2] > 1.2  # the cruise clears the 1.2 m wall
    assert np.allclose(flight[0, :2], flight[1, :2]) and np.allclose(flight[2, :2], flight[3, :2])
    with pytest.raises(ScenarioError, match="did you mean 'hop'"):
        parse_scenario({**data, "planner": {"flight": "hopp"}})


# --8<-- [start:walk-controller]
class CreepWalker:
    """Each gait cycle, the two sub-steps (at most the nominal length) that carry the body to
    the path point two nominal sub-steps ahead of where it believes it is: nominal sub-steps
    along the path, closed loop, no optimisation."""

    closed_loop = True

    def __init__(self, params: MorphoGearParams) -> None:
        self.params = params
        self.solve_times_s: list[float] = []  # it solves nothing

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        self.path, self.settings, self.done = path, settings, False

    def command(self, pose: BodyPose, progress_m: float) -> WalkCommand | None:
        if self.done:
            return None
        ahead = 2 * self.settings.substep_progress_m
        target = point_at(self.path, progress_m + ahead)
        theta = self.params.diagonal_angle_rad
        step = self.settings.step_length_m
        substeps = np.clip(nominal_cycle(target - pose.xy, pose.yaw_rad, theta), -step, step)
        self.done = bool(np.linalg.norm(self.path.end_m - pose.xy) <= ahead)
        return WalkCommand(substeps, final=self.done)


def make_creep_walker(params: MorphoGearParams, mpc_config: MPCConfig) -> CreepWalker:
    """The factory the registry calls; the MPC's settings do not apply to it."""
    return CreepWalker(params)


# --8<-- [end:walk-controller]


def with_creep() -> Iterator[str]:
    """Walk controller ``creep`` for one test."""
    # --8<-- [start:register-walk-controller]
    register_walk_controller("creep", make_creep_walker)
    # --8<-- [end:register-walk-controller]
    yield "creep"
    roles.WALK_CONTROLLERS.unregister("creep")


creep = pytest.fixture(with_creep, name="creep")


def test_a_walk_controller_walks_the_experiments_from_the_cli(creep, tmp_path):
    out = tmp_path / "line.json"
    argv = ["experiment", "straight-line", "--controller", creep, "--sim", "kinematic"]
    assert main([*argv, "--jobs", "1", "--json", str(out)]) == 0
    document = _json(out)
    assert document["controller"] == creep and document["status"] == "reached"
    assert document["mpc_solves"] == 0 and document["rmse_m"] < 0.05


def test_a_walk_controller_walks_experiments_and_missions_from_the_api(creep):
    run = run_experiment("straight-line", creep, "kinematic", seed=0)
    assert run.log.status is ExitStatus.REACHED and run.controller == creep
    assert run.log.solve_times_s == () and run.metrics.rmse_m < 0.05
    mission = run_mission(load_scenario("paper-barrier"), MissionOptions("kinematic", walker=creep))
    assert mission.status is ExitStatus.REACHED
    assert mission.modes_executed == ["walk", "fly", "walk"]


# --8<-- [start:sensor]
class OffsetSensor(IdealSensor):
    """The true state, every position displaced by a fixed offset (a miscalibrated origin)."""

    name = "offset"
    OFFSET_M = np.array([0.04, -0.03, 0.0])

    def start(
        self, truth: TrueState, rng: np.random.Generator, gravity_m_s2: float
    ) -> PoseMeasurement:
        pose = super().start(truth, rng, gravity_m_s2)
        return replace(pose, position_m=pose.position_m + self.OFFSET_M)

    def measure(
        self, truth: TrueState, odometry: OdometryMeasurement | None = None
    ) -> list[Measurement]:
        return [  # the ideal sensor measures poses only
            replace(m, position_m=m.position_m + self.OFFSET_M)
            for m in super().measure(truth, odometry)
            if isinstance(m, PoseMeasurement)
        ]


# --8<-- [end:sensor]


def with_offset() -> Iterator[str]:
    """Sensor ``offset`` for one test."""
    # --8<-- [start:register-sensor]
    register_sensor("offset", OffsetSensor)
    # --8<-- [end:register-sensor]
    yield "offset"
    roles.SENSORS.unregister("offset")


offset = pytest.fixture(with_offset, name="offset")


def test_a_sensor_is_what_the_robot_believes_not_the_truth(offset):
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=0, disturbance="none", sensor=offset)
    plant.reset(np.array([1.0, 2.0, 0.0]))
    assert plant.capabilities.sensor == offset
    assert plant.observe().xyz == pytest.approx([1.04, 1.97, 0.0])
    assert plant.truth().xyz == pytest.approx([1.0, 2.0, 0.0])


def test_a_sensor_senses_a_mission_from_the_cli(offset, tmp_path):
    out = tmp_path / "mission.json"
    argv = ["mission", "paper-barrier", "--sim", "kinematic", "--sensor", offset]
    argv += ["--disturbance", "none", "--controller", "open-loop", "--json", str(out)]
    assert main(argv) == 0  # reached: the robot believes it is at the goal
    document = _json(out)
    assert document["sensor"] == offset
    # the robot stops where it believes the goal is: off the true goal by the offset
    offset_m = float(np.linalg.norm(OffsetSensor.OFFSET_M))
    assert document["goal_distance_m"] == pytest.approx(offset_m, abs=0.01)


EXTENSIONS = [
    (roles.PLANNERS, with_straight),
    (roles.FLIGHT_PLANNERS, with_hop),
    (roles.WALK_CONTROLLERS, with_creep),
    (roles.SENSORS, with_offset),
]


def test_list_shows_every_extension_while_it_is_registered_and_none_after(capsys):
    built_ins = {registry.role: registry.names() for registry in roles.ROLES}
    with ExitStack() as stack:
        added = [(r.role, stack.enter_context(contextmanager(add)())) for r, add in EXTENSIONS]
        assert main(["list", "--json"]) == 0
        listing = json.loads(capsys.readouterr().out)["roles"]
        for role, name in added:
            assert name in [entry["name"] for entry in listing[role]], role
    assert {registry.role: registry.names() for registry in roles.ROLES} == built_ins
