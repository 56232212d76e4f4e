"""How to extend MorphoMove's batches, executable: a trial kind, an experiment and a batch
backend, each registered from outside the package and run through the command line and the
Python API (the other roles: ``tests/test_extensions.py``; the docs page
``docs/guide/extending.md`` includes the code between the ``--8<--`` markers).

The trial-kind and experiment tests run their trials in this process (``--jobs 1``, or the
``serial`` backend below): the workers of the ``local`` backend unpickle a trial function by
its module's name, and this test module, imported by pytest from its path, may not be
importable by that name in a fresh worker.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TypeVar

import pytest
import yaml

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
from morphomove.errors import ScenarioError
from morphomove.mission.experiment_role import (
    ExperimentOptions,
    ExperimentOutput,
    get_experiment,
    register_experiment,
)
from morphomove.planning.energy import energy_model
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.scenario import parse_scenario

T = TypeVar("T")
R = TypeVar("R")


def _json(path: Path) -> dict[str, Any]:
    document: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return document


def _yaml(path: Path, data: dict[str, Any]) -> str:
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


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


EXTENSIONS = [
    (roles.TRIAL_KINDS, with_hover_power),
    (roles.EXPERIMENTS, with_step_length),
    (roles.BACKENDS, with_serial),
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
