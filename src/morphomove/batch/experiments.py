"""The built-in experiments of ``morphomove experiment NAME``
(:class:`~morphomove.mission.experiment_role.Experiment` objects, registered by
:mod:`morphomove.mission.experiment_role`).

Each submits its trials to the one batch runner and summarises their results:

* ``straight-line``, ``complex-xy`` (:class:`WalkExperiment`): the path walked once per walk
  controller (both the paper compares, or ``--controller``), ``walk`` trials;
* ``paper-table`` (:class:`PaperTableExperiment`): Table III over seeds
  (:class:`~morphomove.mission.experiments.PaperTable`) for each walk controller of
  ``--controller`` (a comma-separated list; default the two the paper compares);
* ``ablation`` (:class:`AblationExperiment`): each disturbance cause alone
  (:class:`~morphomove.mission.ablation.Ablation`), a second view beside
* ``decomposition`` (:data:`DECOMPOSITION`, :mod:`morphomove.batch.decomposition`): the full
  factorial over the imperfection groups and its variance decomposition;
* ``flight-line``, ``flight-gusts``, ``flight-reach`` (:class:`FlightExperiment`): flown once
  per flight controller, ``flight`` trials, on a plant that declares flight;
* ``flight-table`` (:class:`FlightTableExperiment`): every flight experiment over seeds
  (:class:`~morphomove.mission.flight_experiments.FlightTable`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from morphomove import roles
from morphomove.batch.decomposition import DECOMPOSITION as _DECOMPOSITION
from morphomove.batch.limits import MAX_SEEDS, check_count
from morphomove.batch.run_config import DEFAULT_DISTURBANCE, simulator_config
from morphomove.batch.tables import (
    flight_line,
    flight_table_specs,
    straight_line_trial,
    walk_line,
    whole_runs,
)
from morphomove.batch.trial import TrialResult, TrialSpec
from morphomove.control.base import flight_controller_names
from morphomove.errors import ScenarioError
from morphomove.mission.ablation import IDEAL, Ablation, ablation_rows, row_disturbance
from morphomove.mission.experiment_role import ExperimentOptions, ExperimentOutput
from morphomove.mission.experiments import (
    CONTROLLERS,
    FLIGHT_EXPERIMENTS,
    ExperimentRun,
    PaperTable,
    comparison_json,
)
from morphomove.mission.flight_experiments import (
    FlightExperimentRun,
    FlightTable,
    flight_comparison_json,
)
from morphomove.mission.metrics import improvement_percent


def _refuse(options: ExperimentOptions, name: str, **given: object) -> None:
    """Raise on the first of ``given`` (``{option: value}``) that is set: not for ``name``."""
    for option, value in given.items():
        if value is not None:
            flag = "--" + option.replace("_", "-")
            raise ScenarioError(f"not for {name}", flag)


def _one_cause(options: ExperimentOptions) -> str | None:
    if options.causes is not None and len(options.causes) > 1:
        raise ScenarioError(
            f"one cause at a time outside the ablation, got {', '.join(options.causes)}",
            "--cause",
        )
    return options.causes[0] if options.causes else None


def walk_controllers(options: ExperimentOptions) -> list[str]:
    """The walk controllers to run: ``--controller`` (one name or a comma-separated list, e.g.
    ``mpc,open-loop,mpc-heading``), else both the paper compares (:data:`CONTROLLERS`).

    Raises
    ------
    ScenarioError
        On ``--controller`` for an unregistered name or a name given twice.
    """
    if not options.controller:
        return list(CONTROLLERS)
    names = [c.strip() for c in options.controller.split(",") if c.strip()]
    for name in names:
        if name not in roles.WALK_CONTROLLERS:
            raise ScenarioError(roles.WALK_CONTROLLERS.unknown(name), "--controller")
    if len(set(names)) != len(names):
        raise ScenarioError(f"a controller is named twice: {options.controller}", "--controller")
    return names


def _walk_text(run: ExperimentRun) -> str:
    m = run.metrics
    f = run.figures
    return (
        f"{run.name} {run.controller:<9}: cross-track RMSE {m.rmse_m * 100:.2f} cm, "
        f"max {m.max_error_m * 100:.2f} cm, final {m.final_error_m * 100:.2f} cm "
        f"(cycle ends; every sample incl. the gait zig-zag: "
        f"RMSE {m.substep_rmse_m * 100:.2f} cm), {len(run.log.substeps_m)} cycles, "
        f"ended {m.along_track_final_m * 100:+.2f} cm along the path's end, "
        f"goal distance {m.goal_distance_m * 100:.2f} cm, heading drift "
        f"{f.heading_drift_deg_per_m:+.2f} deg/m (max |heading| {f.max_abs_heading_deg:.1f} deg), "
        f"{f.time_to_goal_s:.1f} s, {run.log.status.value}"
    )


@dataclass(frozen=True)
class WalkExperiment:
    """A walk experiment path with each walk controller (module docstring)."""

    name: str
    needs_flight: bool = False
    records: bool = True

    def check(self, options: ExperimentOptions) -> None:
        """No flight controller; at most one cause."""
        _refuse(options, "the walk experiments", flight_controller=options.flight_controller)
        _one_cause(options)

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """One walk per controller (``--controller``, else both the paper compares)."""
        controllers = walk_controllers(options)
        cause = _one_cause(options)
        level = options.disturbance or DEFAULT_DISTURBANCE
        return [
            straight_line_trial(
                options.seed, ctl, options.sim, options.overrides, level, options.sensor, cause,
                experiment=self.name,
            )
            for ctl in controllers
        ]  # fmt: skip

    def progress(self, index: int, result: TrialResult) -> str:
        """``straight-line mpc seed 0: RMSE ... (reached)``."""
        spec = result.spec
        return walk_line(f"{spec.experiment} {spec.controller} seed {spec.seed}", result)

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        """A line per run and, with both controllers, the improvement with MPC."""
        runs = [r for r in whole_runs(results) if isinstance(r, ExperimentRun)]
        lines = [_walk_text(r) for r in runs]
        by = {r.controller: r.metrics for r in runs}
        if len(runs) == 2 and "mpc" in by and "open-loop" in by:
            rmse = improvement_percent(by["open-loop"].rmse_m, by["mpc"].rmse_m)
            peak = improvement_percent(by["open-loop"].max_error_m, by["mpc"].max_error_m)
            lines.append(f"improvement with MPC: RMSE {rmse:.2f} %, max error {peak:.2f} %")
        return ExperimentOutput("\n".join(lines), comparison_json(runs), runs)


def _seeds(options: ExperimentOptions) -> list[int]:
    check_count(options.seeds, 1, MAX_SEEDS, "seeds")
    return list(range(options.seed, options.seed + options.seeds))


@dataclass(frozen=True)
class PaperTableExperiment:
    """Table III over seeds (module docstring)."""

    name: str = "paper-table"
    needs_flight: bool = False
    records: bool = False

    def check(self, options: ExperimentOptions) -> None:
        """No flight controller; at most one cause; registered walk controllers."""
        _refuse(options, self.name, flight_controller=options.flight_controller)
        _one_cause(options)
        walk_controllers(options)

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """The straight line with each controller (``--controller``: one or a comma-separated
        list; else both the paper compares) for every seed."""
        level = options.disturbance or DEFAULT_DISTURBANCE
        return [
            straight_line_trial(
                seed, ctl, options.sim, options.overrides, level, options.sensor,
                _one_cause(options),
            )
            for seed in _seeds(options)
            for ctl in walk_controllers(options)
        ]  # fmt: skip

    def progress(self, index: int, result: TrialResult) -> str:
        """``seed 0 mpc: RMSE ... (reached)``."""
        return walk_line(f"seed {result.spec.seed} {result.spec.controller}", result)

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        """The table; the figure of the runs of ``--seed``."""
        runs = [r for r in whole_runs(results) if isinstance(r, ExperimentRun)]
        table = PaperTable.of(
            options.sim, _seeds(options), runs, options.sensor, simulator_config(options)
        )
        first = [r for r in table.runs if r.seed == options.seed]
        return ExperimentOutput(table.format(), table.to_json(), first)


def _ablation_row(spec: TrialSpec) -> str:
    if spec.cause is not None:
        return spec.cause
    return IDEAL if spec.disturbance == IDEAL else "all"


@dataclass(frozen=True)
class AblationExperiment:
    """The straight line with each disturbance cause alone (module docstring)."""

    name: str = "ablation"
    needs_flight: bool = False
    records: bool = False

    def check(self, options: ExperimentOptions) -> None:
        """No flight controller; known causes of the plant."""
        _refuse(options, self.name, flight_controller=options.flight_controller)
        ablation_rows(options.sim, options.causes)  # an unknown cause: exit 2 before any work

    def _controllers(self, options: ExperimentOptions) -> list[str]:
        return walk_controllers(options) if options.controller else ["open-loop"]

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """Every row (ideal, all, each cause), controller (open loop unless ``--controller``)
        and seed."""
        level = options.disturbance or DEFAULT_DISTURBANCE
        specs = []
        for row in ablation_rows(options.sim, options.causes):
            disturbance, cause = row_disturbance(row, level)
            for ctl in self._controllers(options):
                for seed in _seeds(options):
                    specs.append(
                        straight_line_trial(
                            seed, ctl, options.sim, options.overrides, disturbance,
                            options.sensor, cause,
                        )
                    )  # fmt: skip
        return specs

    def progress(self, index: int, result: TrialResult) -> str:
        """``heading seed 0 open-loop: RMSE ...``."""
        spec = result.spec
        prefix = f"{_ablation_row(spec)} seed {spec.seed} {spec.controller}"
        return walk_line(prefix, result, with_outcome=False)

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        """The ablation table and its figure."""
        runs = [r for r in whole_runs(results) if isinstance(r, ExperimentRun)]
        level = options.disturbance or DEFAULT_DISTURBANCE
        rows = ablation_rows(options.sim, options.causes)
        controllers = self._controllers(options)
        table = Ablation.of(
            options.sim, level, options.sensor, _seeds(options), controllers, rows, runs
        )
        doc = table.to_json()

        def plot(path: str) -> None:
            from morphomove.viz.ablation_plot import save_ablation_plot

            save_ablation_plot(doc, path)

        return ExperimentOutput(table.format(), doc, table.runs, plot)


def _flight_controllers(options: ExperimentOptions) -> list[str]:
    return [options.flight_controller] if options.flight_controller else flight_controller_names()


def _flight_text(run: FlightExperimentRun) -> str:
    m = run.metrics
    reach = (
        "" if m.reach_rmse_m is None else f", during the reach RMSE {m.reach_rmse_m * 100:.2f} cm"
    )
    return (
        f"{run.name} {run.controller:<9}: position RMSE {m.rmse_m * 100:.2f} cm, "
        f"max {m.max_error_m * 100:.2f} cm (true pose, every sample){reach}, "
        f"max tilt {math.degrees(m.max_tilt_rad):.2f} deg, "
        f"{m.rotor_out_of_limits} rotor commands out of limits, "
        f"{'crashed' if m.crashed else 'no crash'}, {run.status.value}"
    )


def _refuse_walk_options(options: ExperimentOptions) -> None:
    _refuse(options, "the flight experiments", controller=options.controller, cause=options.causes)


@dataclass(frozen=True)
class FlightExperiment:
    """A flight experiment with each flight controller (module docstring)."""

    name: str
    needs_flight: bool = True
    records: bool = False

    def check(self, options: ExperimentOptions) -> None:
        """No walk controller, no cause."""
        _refuse_walk_options(options)

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """One flight per flight controller (``--flight-controller``, else every one)."""
        level = options.disturbance or DEFAULT_DISTURBANCE
        return flight_table_specs(
            options.sim, [options.seed], level, _flight_controllers(options), [self.name],
            options.sensor,
        )  # fmt: skip

    def progress(self, index: int, result: TrialResult) -> str:
        """``flight-line cascaded seed 0: RMSE ... (reached)``."""
        return flight_line(result)

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        """A line per run; the document of :func:`flight_comparison_json`; the flight figure."""
        runs = [r for r in whole_runs(results) if isinstance(r, FlightExperimentRun)]

        def plot(path: str) -> None:
            from morphomove.viz.flight_plot import save_flight_plot

            save_flight_plot(runs, path)

        text = "\n".join(_flight_text(r) for r in runs)
        return ExperimentOutput(text, flight_comparison_json(runs), runs, plot)


@dataclass(frozen=True)
class FlightTableExperiment:
    """Every flight experiment over seeds (module docstring)."""

    name: str = "flight-table"
    needs_flight: bool = True
    records: bool = False

    def check(self, options: ExperimentOptions) -> None:
        """No walk controller, no cause, no figure."""
        _refuse_walk_options(options)
        if options.plot:
            raise ScenarioError("not for flight-table (plot one experiment)", "--plot")

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """Every flight experiment, flight controller and seed."""
        level = options.disturbance or DEFAULT_DISTURBANCE
        return flight_table_specs(
            options.sim, _seeds(options), level, _flight_controllers(options),
            FLIGHT_EXPERIMENTS, options.sensor,
        )  # fmt: skip

    def progress(self, index: int, result: TrialResult) -> str:
        """``flight-line cascaded seed 0: RMSE ... (reached)``."""
        return flight_line(result)

    def summarise(
        self, options: ExperimentOptions, results: Sequence[TrialResult]
    ) -> ExperimentOutput:
        """The flight table (:class:`~morphomove.mission.flight_experiments.FlightTable`) on
        the plant flown."""
        runs = [r for r in whole_runs(results) if isinstance(r, FlightExperimentRun)]
        table = FlightTable(_seeds(options), options.disturbance or DEFAULT_DISTURBANCE, runs)
        doc = {**table.to_json(), "sim": options.sim}
        return ExperimentOutput(table.format(), doc, runs)


STRAIGHT_LINE = WalkExperiment("straight-line")
COMPLEX_XY = WalkExperiment("complex-xy")
PAPER_TABLE = PaperTableExperiment()
ABLATION = AblationExperiment()
FLIGHT_LINE = FlightExperiment("flight-line")
FLIGHT_GUSTS = FlightExperiment("flight-gusts")
FLIGHT_REACH = FlightExperiment("flight-reach")
FLIGHT_TABLE = FlightTableExperiment()
DECOMPOSITION = _DECOMPOSITION
"""The factorial over the imperfection groups (:mod:`morphomove.batch.decomposition`)."""
