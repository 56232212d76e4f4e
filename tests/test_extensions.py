"""How to extend MorphoMove, executable: one new implementation of every role, registered
from outside the package, each run through the command line and the Python API.

The docs page ``docs/guide/extending.md`` ("How to extend") includes the code between the
``--8<--`` markers, so the page shows exactly what these tests run. Each extension is one class
or function and one ``register_*`` call; nothing inside ``src/`` changes. Each test registers
its extension for itself (a fixture) and forgets it afterwards, so the registries end as the
built-ins. The roles, in the data flow's order: a ground planner, a flight planner, a walk
controller, a sensor (what a mission runs with); a trial kind, an experiment, a batch backend
(what a batch runs with); a plant that simulates physics and flies.

The trial-kind and experiment tests run their trials in this process (``--jobs 1``, or the
``serial`` backend below): the workers of the ``local`` backend unpickle a trial function by
its module's name, and this test module, imported by pytest from its path, may not be
importable by that name in a fresh worker.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pytest
import yaml
from numpy.typing import NDArray

from morphomove import roles
from morphomove.batch.backends import open_backend, register_backend, run_trials
from morphomove.batch.bases import WALK_SCENARIO
from morphomove.batch.kinds import KindSetup, TrialRunner, register_trial_kind, spec_label
from morphomove.batch.sweep import make_sweep, run_sweep
from morphomove.batch.trial import (
    TIMING_COLUMNS,
    Outcome,
    TrialResult,
    TrialSpec,
    apply_overrides,
    guarded,
)
from morphomove.cli import main
from morphomove.control.base import FlightState, WalkSettings, register_walk_controller
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.flight import ReferenceLimits, RotorLayout, VehicleParams, mixer_matrix
from morphomove.control.measurements import Measurement, OdometryMeasurement, PoseMeasurement
from morphomove.control.mpc_config import MPCConfig
from morphomove.control.open_loop import nominal_cycle
from morphomove.control.reference import PathReference, point_at
from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.experiment_role import (
    ExperimentOptions,
    ExperimentOutput,
    get_experiment,
    register_experiment,
)
from morphomove.mission.experiments import run_experiment
from morphomove.mission.flight_experiments import run_flight_experiment
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.planning.base import Planner, PlanningProblem, plan, register_planner
from morphomove.planning.energy import energy_model
from morphomove.planning.flight.protocol import FlightLeg, FlightSettings, register_flight_planner
from morphomove.planning.plan import Mode, Plan, Segment
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.rotations import euler_zyx, rot_z, so3_exp
from morphomove.sim.plant import FlightTiming, PlantCapabilities, PlantFailure, RotorPlant
from morphomove.sim.registry import make_plant, plant_declares, register_plant
from morphomove.sim.sensors import (
    DEFAULT_SENSOR,
    IdealSensor,
    PoseSensor,
    Sensing,
    TrueState,
    register_sensor,
)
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
    register_flight_planner("hop", HopFlightPlanner(), "up, across and down")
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


T = TypeVar("T")
R = TypeVar("R")


# --8<-- [start:trial-kind]
def hover_power_trial(spec: TrialSpec) -> TrialResult:
    """One ``hover-power`` trial: the robot's hover shaft power by momentum theory,
    ``P = (m g)^1.5 / sqrt(2 rho A) / FM``, for the robot the overrides make."""
    return guarded(spec, _hover_power)


def _hover_power(spec: TrialSpec) -> Outcome:
    robot = parse_scenario(apply_overrides(WALK_SCENARIO, spec.overrides)).params
    area, fm = robot.rotor_disc_area_m2, robot.rotor_figure_of_merit
    power = robot.weight_n**1.5 / math.sqrt(2 * robot.air_density_kg_m3 * area) / fm
    return "ok", {"hover_power_w": power}, None


@dataclass
class HoverPowerKind:
    """The ``hover-power`` trial kind: sweeps the ``robot:`` section, one trial per cell."""

    name: str = "hover-power"
    runner: TrialRunner | str = hover_power_trial
    sections: tuple[str, ...] = ("robot",)
    metric: str = "hover_power_w"
    seeded: bool = False  # deterministic: one trial, seed 0

    def check(self, setup: KindSetup) -> KindSetup:
        return replace(setup, controllers=("",), seeds=1)

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        return WALK_SCENARIO  # only its robot: section is read

    def label(self, spec: TrialSpec) -> str:
        return spec_label(spec, self.name)


# --8<-- [end:trial-kind]

MASSES = {"kind": "hover-power", "grid": {"robot.mass_kg": [8.0, 10.4, 12.0]}}


def with_hover_power() -> Iterator[str]:
    """Trial kind ``hover-power`` for one test."""
    # --8<-- [start:register-trial-kind]
    register_trial_kind("hover-power", HoverPowerKind(), "hover power by momentum theory")
    # --8<-- [end:register-trial-kind]
    yield "hover-power"
    roles.TRIAL_KINDS.unregister("hover-power")


hover_power = pytest.fixture(with_hover_power, name="hover_power")


def test_a_trial_kind_sweeps_from_the_cli(hover_power, tmp_path):
    spec = _yaml(tmp_path / "masses.yaml", MASSES)
    out = tmp_path / "out"
    assert main(["sweep", spec, "--out", str(out), "--jobs", "1"]) == 0
    summary = _json(out / "summary.json")
    assert summary["kind"] == hover_power and summary["trials"] == 3 and summary["failed"] == 0
    assert summary["metric"] == "hover_power_w"


def test_a_trial_kind_runs_trials_and_sweeps_from_the_api(hover_power, tmp_path):
    specs = [TrialSpec(hover_power, overrides=(("robot.mass_kg", m),)) for m in (8.0, 12.0)]
    with open_backend("local", jobs=1) as backend:
        light, heavy = run_trials(specs, backend)
        run = run_sweep(make_sweep(MASSES), tmp_path / "out", backend)
    assert light.ok and heavy.ok and run.ran == 3 and run.failed == 0
    expected = energy_model(DEFAULT_PARAMS).hover_power_w * (12.0 / DEFAULT_PARAMS.mass_kg) ** 1.5
    assert heavy.metrics["hover_power_w"] == pytest.approx(expected)
    assert light.metrics["hover_power_w"] < heavy.metrics["hover_power_w"]


# --8<-- [start:experiment]
@dataclass
class StepLengthExperiment:
    """``step-length``: the straight line walked at three nominal sub-step lengths, as trials
    of the built-in ``walk`` kind."""

    name: str = "step-length"
    needs_flight: bool = False  # any plant will do
    records: bool = False  # --record does not apply
    steps_m: tuple[float, ...] = (0.06, 0.09, 0.12)

    def check(self, options: ExperimentOptions) -> None:
        if options.causes is not None:
            raise ScenarioError("step-length runs every cause of the level", "--cause")

    def trials(self, options: ExperimentOptions) -> list[TrialSpec]:
        walker = options.controller or "open-loop"
        return [
            TrialSpec(
                kind="walk",
                seed=options.seed,
                controller=walker,
                sim=options.sim,
                experiment="straight-line",
                overrides=(("controller.step_length_m", step),),
                disturbance=options.disturbance,
                sensor=options.sensor,
            )
            for step in self.steps_m
        ]

    def progress(self, index: int, result: TrialResult) -> str:
        return f"step {self.steps_m[index]} m: {result.outcome or result.message}"

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        rows = [
            {"step_length_m": step, "status": r.outcome or "failed", **r.metrics}
            for step, r in zip(self.steps_m, results, strict=True)
        ]
        text = "\n".join(f"{row['step_length_m']} m: {row['status']}" for row in rows)
        ok = all(r.ok for r in results)
        document = {"status": "ok" if ok else "failed", "experiment": self.name, "rows": rows}
        return ExperimentOutput(text, document)


# --8<-- [end:experiment]


def with_step_length() -> Iterator[str]:
    """Experiment ``step-length`` for one test."""
    # --8<-- [start:register-experiment]
    register_experiment("step-length", StepLengthExperiment(), "the line at three step lengths")
    # --8<-- [end:register-experiment]
    yield "step-length"
    roles.EXPERIMENTS.unregister("step-length")


step_length = pytest.fixture(with_step_length, name="step_length")


def test_an_experiment_runs_from_the_cli(step_length, tmp_path, capsys):
    out = tmp_path / "steps.json"
    argv = ["experiment", step_length, "--sim", "kinematic", "--jobs", "1"]
    assert main([*argv, "--json", str(out)]) == 0
    document = _json(out)
    assert document["experiment"] == step_length and document["status"] == "ok"
    assert [row["step_length_m"] for row in document["rows"]] == [0.06, 0.09, 0.12]
    assert main([*argv, "--cause", "stride"]) == 2  # refused by its check, before any work
    assert "step-length runs every cause" in capsys.readouterr().err


def test_an_experiment_runs_from_the_api(step_length):
    experiment = get_experiment(step_length)
    options = ExperimentOptions(step_length, sim="kinematic", disturbance="none")
    experiment.check(options)
    with open_backend("local", jobs=1) as backend:
        results = run_trials(experiment.trials(options), backend)
    rows = experiment.summarise(options, results).document["rows"]
    assert all(row["status"] == "reached" for row in rows)
    cycles = [row["cycles"] for row in rows]
    assert cycles == sorted(cycles, reverse=True) and cycles[0] > cycles[-1]  # longer, fewer


# --8<-- [start:backend]
class SerialBackend:
    """Every trial in this process, one after the other."""

    name = "serial"

    def __init__(self, jobs: int, address: str | None = None) -> None:
        if address is not None:
            raise ScenarioError("the serial backend takes no --address", "--address")
        self.workers = 1  # one at a time, whatever --jobs says

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        for item in items:  # in the items' order, as every backend must
            yield fn(item)

    def close(self) -> None:
        """Nothing to release."""


# --8<-- [end:backend]


def with_serial() -> Iterator[str]:
    """Backend ``serial`` for one test."""
    # --8<-- [start:register-backend]
    register_backend("serial", SerialBackend)
    # --8<-- [end:register-backend]
    yield "serial"
    roles.BACKENDS.unregister("serial")


serial = pytest.fixture(with_serial, name="serial")


def _without_wall_times(value: Any) -> Any:
    """``value`` without the fields measured on the clock (they differ from run to run)."""
    if isinstance(value, dict):
        return {k: _without_wall_times(v) for k, v in value.items() if k not in WALL_TIMES}
    if isinstance(value, list):
        return [_without_wall_times(v) for v in value]
    return value


WALL_TIMES = {*TIMING_COLUMNS, "wall_time_s"}


def test_a_backend_gives_the_json_of_every_other_backend(serial, tmp_path):
    argv = ["experiment", "paper-table", "--sim", "kinematic", "--seeds", "2"]
    ours, local = tmp_path / "serial.json", tmp_path / "local.json"
    assert main([*argv, "--backend", serial, "--json", str(ours)]) == 0
    assert main([*argv, "--backend", "local", "--jobs", "1", "--json", str(local)]) == 0
    assert _without_wall_times(_json(ours)) == _without_wall_times(_json(local))
    assert main([*argv, "--backend", serial, "--address", "host:1"]) == 2


def test_a_backend_runs_trials_from_the_api(serial):
    specs = [TrialSpec("walk", seed, "open-loop") for seed in (0, 1, 2)]
    with open_backend(serial, jobs=4) as backend:
        assert backend.name == serial and backend.workers == 1
        ours = run_trials(specs, backend)
    with open_backend("local", jobs=1) as backend:
        local = run_trials(specs, backend)
    assert [r.spec for r in ours] == specs
    assert [r.metrics for r in ours] == [r.metrics for r in local]


# --8<-- [start:plant]
class Copter:
    """A RotorPlant: kinematic walking, 6-DOF rigid-body flight at the control tick.

    Flight (semi-implicit Euler): the rotor thrusts ``T`` push along body z at the rotor
    positions and twist the body by their reaction torques (the mixer ``B``: wrench ``(F_z,
    tau) = B T``); ``m dv/dt = R (0, 0, F_z) - m g e_z``, ``J dw/dt = tau - w x J w``,
    ``dR/dt = R [w]x``. The feet stand on ``z = 0``: the body centre never sinks below the
    standing height, and while it rests there the ground holds it level and still. The limbs
    are not simulated and a flight checks no obstacle (the kinematic plant checks the walks).
    Each method is the one of :class:`~morphomove.sim.plant.RotorPlant` of the same name.
    """

    TIMING = FlightTiming(
        control_tick_s=0.01,
        sample_period_s=0.1,
        margin_s=10.0,
        touchdown_speed_m_s=0.3,
        thrust_ramp_s=0.3,
        settle_s=0.2,
    )

    def __init__(
        self,
        params: MorphoGearParams,
        seed: int,
        disturbance: str,
        sensor: str | PoseSensor,
        scenario: Any,
        flight_controller: str,
    ) -> None:
        self.params = params
        self.walker = make_plant(  # walking: the kinematic plant, its truth kept as ours
            "kinematic",
            params,
            seed=seed,
            disturbance=disturbance,
            sensor="ideal",
            scenario=scenario,
        )
        n, arm, mass = params.rotor_count, params.rotor_arm_m, params.mass_kg
        az = 2 * np.pi * np.arange(n) / n
        self.rotors = RotorLayout(
            xy_m=arm * np.column_stack([np.cos(az), np.sin(az)]),
            spin=np.array([(-1.0) ** k for k in range(n)]),
            torque_per_thrust_m=0.02,
            thrust_max_n=2.0 * mass * params.gravity_m_s2 / n,  # thrust-to-weight 2
        )
        h = params.body_height_m  # inertia of a solid cylinder of radius arm, height h
        inertia = mass * np.array([(3 * arm**2 + h**2) / 12] * 2 + [arm**2 / 2])
        self.vehicle = VehicleParams(mass, inertia, params.gravity_m_s2)
        self.mixer = mixer_matrix(self.rotors)
        self.sensing = Sensing(sensor, np.random.default_rng(seed), params.gravity_m_s2)
        self.flight_limits = ReferenceLimits()
        self.flight_timing = self.TIMING
        self.stand_height_m = params.body_height_m
        self.heading_hold_rad = 0.0
        self.capabilities = PlantCapabilities(
            "copter",
            clearance_m=self.walker.capabilities.clearance_m,
            sensor=self.sensing.name,
            disturbance=disturbance,
            flight_controller=flight_controller,
            physics=True,
            flight=True,
        )
        self.clock_s, self._offset_s, self._flew = 0.0, 0.0, False
        self.history: list[BodyPose] = []
        self._p, self._v, self._rot, self._w = np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3)

    def _state(self) -> TrueState:
        yaw, roll, pitch = euler_zyx(self._rot)
        return TrueState(
            self.clock_s,
            self._p.copy(),
            self._rot.copy(),
            self._v.copy(),
            self._w.copy(),
            attitude_rad=(yaw, roll, pitch),
        )

    def _stand(self, pose: BodyPose, velocity: NDArray[np.float64]) -> None:
        """Stand at the walked ``pose`` (plan coordinates)."""
        self.clock_s = pose.t_s
        self._p = np.array([pose.x_m, pose.y_m, self.stand_height_m])
        self._v, self._rot, self._w = velocity, rot_z(pose.yaw_rad), np.zeros(3)

    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        start = self.walker.reset(np.array([position_m[0], position_m[1], 0.0]), yaw_rad)
        self.heading_hold_rad, self._offset_s, self._flew = float(yaw_rad), 0.0, False
        self._stand(start, np.zeros(3))
        self.sensing.start(self._state())
        self.history = [self.truth()]
        return self.history[0]

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        if self.feet_in_contact() == 0:
            raise PlantFailure(ExitStatus.CONTROL_FAILED, "cannot walk while airborne")
        if self._flew:  # put the walking plant down where the flight landed
            self.walker.reset(np.array([self._p[0], self._p[1], 0.0]), self.truth().yaw_rad)
            self._offset_s, self._flew = self.clock_s, False
        poses = [replace(p, t_s=p.t_s + self._offset_s) for p in self.walker.walk(command)]
        before = self.truth()
        for a, b in zip([before, *poses], poses, strict=False):  # (previous, next)
            self._stand(b, (b.xyz - a.xyz) / max(b.t_s - a.t_s, 1e-9))
            self.sensing.tick(self._state())
        self._v = np.zeros(3)
        self.history.extend(poses)
        return poses

    def observe(self) -> BodyPose:
        pose = self.sensing.pose()
        return replace(pose, z_m=pose.z_m - self.stand_height_m)

    def truth(self) -> BodyPose:
        yaw, roll, pitch = euler_zyx(self._rot)
        x, y, z = self._p
        return BodyPose(self.clock_s, x, y, z - self.stand_height_m, yaw, roll, pitch)

    def flight_state(self) -> FlightState:
        return self.sensing.flight_state()

    def feet_in_contact(self) -> int:
        return 4 if self._p[2] <= self.stand_height_m + 1e-9 else 0

    def joint_targets_rad(self) -> NDArray[np.float64]:
        return np.zeros((4, 3))  # the limbs are not simulated: a reach moves nothing

    def prepare_flight(self) -> list[BodyPose]:
        return []  # every walk of the kinematic plant ends standing

    def actuate(
        self,
        thrusts_n: NDArray[np.float64],
        dt_s: float,
        *,
        joints_rad: NDArray[np.float64] | None = None,
        what: str = "flying",
    ) -> None:
        thrust = np.clip(thrusts_n, 0.0, self.rotors.thrust_max_n)
        wrench = self.mixer @ thrust
        m, j, g = self.vehicle.mass_kg, self.vehicle.inertia_kg_m2, self.vehicle.gravity_m_s2
        self._v = self._v + dt_s * (self._rot[:, 2] * wrench[0] / m - np.array([0, 0, g]))
        self._w = self._w + dt_s * (wrench[1:] - np.cross(self._w, j * self._w)) / j
        self._p = self._p + dt_s * self._v
        self._rot = self._rot @ so3_exp(self._w * dt_s)
        if self._p[2] <= self.stand_height_m:  # on its feet: the ground holds it
            self._p[2], self._v, self._w = self.stand_height_m, np.zeros(3), np.zeros(3)
            self._rot = rot_z(euler_zyx(self._rot)[0])
        self.clock_s += dt_s
        self._flew = True
        tilt = math.degrees(math.acos(min(1.0, float(self._rot[2, 2]))))
        if not np.all(np.isfinite(self._p)) or np.linalg.norm(self._v) > 20.0:
            raise PlantFailure(ExitStatus.DIVERGED, f"the body diverged while {what}")
        if tilt > 60.0:
            raise PlantFailure(ExitStatus.FELL, f"tilted {tilt:.0f} deg while {what}")
        self.sensing.tick(self._state())

    def rest(self, duration_s: float, what: str) -> None:
        for _ in range(round(duration_s / self.TIMING.control_tick_s)):
            self.actuate(np.zeros(self.rotors.count), self.TIMING.control_tick_s, what=what)

    def sample(self) -> BodyPose:
        self.history.append(self.truth())
        return self.history[-1]


def make_copter(
    params: MorphoGearParams,
    *,
    seed: int,
    disturbance: str = "default",
    sensor: str | PoseSensor = DEFAULT_SENSOR,
    scenario: Any = None,
    flight_controller: str = "cascaded",
    **ignored: Any,
) -> Copter:
    """The plant factory ``make_plant`` calls (``wind`` is ignored: it flies in still air)."""
    return Copter(params, seed, disturbance, sensor, scenario, flight_controller)


# --8<-- [end:plant]


def with_copter() -> Iterator[str]:
    """Plant ``copter`` for one test (the registry as before afterwards)."""
    # --8<-- [start:register-plant]
    register_plant(
        "copter",
        make_copter,
        declares=PlantCapabilities("copter", physics=True, flight=True),
        description="a 6-DOF rigid body on six rotors, walking as the kinematic plant",
    )
    # --8<-- [end:register-plant]
    yield "copter"
    roles.PLANTS.unregister("copter")


copter = pytest.fixture(with_copter, name="copter")


def test_the_copter_declares_physics_and_flight_before_it_is_built(copter):
    declared = plant_declares(copter)
    assert declared.physics and declared.flight and not declared.servos
    plant = make_plant(copter, DEFAULT_PARAMS, seed=0, disturbance="none", sensor="ideal")
    assert isinstance(plant, RotorPlant)
    assert plant.capabilities.flight and plant.capabilities.sensor == "ideal"


def test_a_mission_walks_flies_and_walks_on_it_from_the_cli(copter, tmp_path):
    out = tmp_path / "mission.json"
    assert main(["mission", "paper-barrier", "--sim", copter, "--json", str(out)]) == 0
    document = _json(out)
    assert document["status"] == "reached" and document["sim"] == copter
    assert document["modes_executed"] == ["walk", "fly", "walk"]
    assert document["flight_controller"] == "cascaded"


def test_a_mission_flies_it_on_rotors_from_the_api(copter):
    built: list[Any] = []
    options = MissionOptions(plant=copter, seed=1)
    result = run_mission(
        load_scenario("paper-barrier"), options, MissionHooks(on_plant=built.append)
    )
    assert result.status is ExitStatus.REACHED
    assert result.modes_executed == ["walk", "fly", "walk"]
    (plant,) = built
    assert max(p.z_m for p in plant.history) > 1.2  # over the 1.2 m wall
    tilts = [abs(p.pitch_rad) + abs(p.roll_rad) for p in plant.history]
    assert max(tilts) > 0.01  # a rigid body tilts to accelerate: no path played exactly


def test_the_flight_experiments_fly_it_from_the_cli(copter, tmp_path):
    out, table = tmp_path / "line.json", tmp_path / "table.json"
    argv = ["experiment", "flight-line", "--sim", copter, "--flight-controller", "cascaded"]
    assert main([*argv, "--jobs", "1", "--json", str(out)]) == 0
    document = _json(out)
    assert document["status"] == "reached" and document["sim"] == copter
    assert document["rmse_m"] < 0.05
    argv = ["experiment", "flight-table", "--sim", copter, "--flight-controller", "cascaded"]
    assert main([*argv, "--seeds", "1", "--jobs", "1", "--json", str(table)]) == 0
    rows = _json(table)["rows"]
    assert [row["experiment"] for row in rows] == ["flight-line", "flight-gusts", "flight-reach"]
    assert sum(row["crashes"] for row in rows) == 0


def test_the_flight_experiments_fly_it_from_the_api(copter):
    run = run_flight_experiment("flight-line", "cascaded", copter, 0)
    assert run.status is ExitStatus.REACHED and run.sim == copter
    assert run.metrics.rmse_m < 0.05 and run.metrics.rotor_out_of_limits == 0
    assert run.thrust_max_n == pytest.approx(2 * DEFAULT_PARAMS.weight_n / 6)
    with pytest.raises(ScenarioError, match="physics"):  # the kinematic plant does not fly
        run_flight_experiment("flight-line", "cascaded", "kinematic", 0)


EXTENSIONS = [
    (roles.PLANNERS, with_straight),
    (roles.FLIGHT_PLANNERS, with_hop),
    (roles.WALK_CONTROLLERS, with_creep),
    (roles.SENSORS, with_offset),
    (roles.TRIAL_KINDS, with_hover_power),
    (roles.EXPERIMENTS, with_step_length),
    (roles.BACKENDS, with_serial),
    (roles.PLANTS, with_copter),
]
"""Every role's extension, with the fixture body that registers it for one block."""


def test_list_shows_every_extension_while_it_is_registered_and_none_after(capsys):
    built_ins = {registry.role: registry.names() for registry in roles.ROLES}
    with ExitStack() as stack:
        added = [(r.role, stack.enter_context(contextmanager(add)())) for r, add in EXTENSIONS]
        assert main(["list", "--json"]) == 0
        listing = json.loads(capsys.readouterr().out)["roles"]
        for role, name in added:
            assert name in [entry["name"] for entry in listing[role]], role
    assert len(added) == 8  # one per role this page shows
    assert {registry.role: registry.names() for registry in roles.ROLES} == built_ins
