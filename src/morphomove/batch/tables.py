"""The tables over seeds as batches: Table III (:func:`paper_table`), the ablation of the
disturbance causes (:func:`ablation`) and the flight table (:func:`flight_table`: every
flight experiment with every flight controller, ``flight`` trials).

Both walk the straight line of Table III once per seed, controller and plant setting; both
build their trials (:class:`~morphomove.batch.trial.TrialSpec`), run them on a backend through
one loop (:func:`walk_straight_line`) and tabulate the runs in the mission layer
(:meth:`PaperTable.of <morphomove.mission.experiments.PaperTable.of>`,
:meth:`Ablation.of <morphomove.mission.ablation.Ablation.of>`). The results come back in the
trials' order on every backend, so the tables (and their JSON) are the same for any ``--jobs``
and backend. A failed trial stops the table (it needs every run):
:class:`~morphomove.batch.trial.TrialFailedError`, with the exit code of the trial's error.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from morphomove.batch.backends import Backend, in_process, run_trials
from morphomove.batch.limits import MAX_SEEDS, check_count
from morphomove.batch.trial import Override, TrialFailedError, TrialResult, TrialSpec
from morphomove.control.base import check_flight_controller, flight_controller_names
from morphomove.mission.ablation import Ablation, ablation_rows, row_disturbance
from morphomove.mission.experiments import (
    CONTROLLERS,
    FLIGHT_EXPERIMENTS,
    ExperimentRun,
    PaperTable,
)
from morphomove.mission.flight_experiments import FlightExperimentRun, FlightTable

Progress = Callable[[str], None]
"""A sink for one line of text per finished trial."""


def straight_line_trial(
    seed: int,
    controller: str,
    sim: str,
    overrides: Sequence[Override],
    disturbance: str,
    sensor: str | None,
    cause: str | None,
    experiment: str = "straight-line",
) -> TrialSpec:
    """One walk of an experiment path (default Table III's straight line), its whole run kept
    for the tables and figures."""
    return TrialSpec(
        "walk",
        seed,
        controller,
        sim,
        experiment,
        overrides=tuple(overrides),
        disturbance=disturbance,
        sensor=sensor,
        cause=cause,
        keep_run=True,
    )


def walk_line(prefix: str, result: TrialResult, with_outcome: bool = True) -> str:
    """The progress line of a walk trial: ``prefix``, its errors (cm) and (``with_outcome``)
    the walk's status, or its failure."""
    m = result.metrics
    if not result.ok:
        return f"{prefix}: failed ({result.message})"
    return (
        f"{prefix}: RMSE {float(m['rmse_m']) * 100:.2f} cm, "
        f"max {float(m['max_error_m']) * 100:.2f} cm"
        + (f" ({result.outcome})" if with_outcome else "")
    )


def whole_runs(results: Sequence[TrialResult]) -> list[object]:
    """The runs of ``results`` (kept whole: ``keep_run``), in order.

    Raises
    ------
    TrialFailedError
        On the first failed trial (a table needs every run).
    """
    runs = []
    for result in results:
        if not result.ok:
            raise TrialFailedError(result)
        assert result.run is not None  # keep_run
        runs.append(result.run)
    return runs


def walk_straight_line(
    specs: Sequence[TrialSpec],
    backend: Backend | None,
    progress: Progress | None,
    prefixes: Sequence[str],
    with_outcome: bool = True,
) -> list[ExperimentRun]:
    """Run the straight-line trials ``specs`` on ``backend`` (``None``: in this process); one
    ``progress`` line per trial as it comes back, in order: its ``prefixes`` entry, the errors
    and (``with_outcome``) the walk's status.

    Raises
    ------
    TrialFailedError
        On the first failed trial.
    """

    def report(index: int, result: TrialResult) -> None:
        if progress is not None:
            progress(walk_line(prefixes[index], result, with_outcome))

    results = run_trials(specs, backend or in_process(), report)
    runs: list[ExperimentRun] = [r for r in whole_runs(results) if isinstance(r, ExperimentRun)]
    return runs


def paper_table(
    sim: str = "kinematic",
    seeds: int = 10,
    first_seed: int = 0,
    disturbance: str = "default",
    overrides: Sequence[Override] = (),
    progress: Progress | None = None,
    sensor: str | None = None,
    cause: str | None = None,
    backend: Backend | None = None,
) -> PaperTable:
    """Run ``straight-line`` with both controllers for seeds ``first_seed .. first_seed + K - 1``
    (Table III).

    Parameters
    ----------
    sim, disturbance, sensor, cause : the plant (as in
        :func:`~morphomove.mission.experiments.run_experiment`)
    overrides : ``(dotted key, value)`` pairs of the ``robot:`` and ``controller:`` sections
        (``("controller.penalise", "all")``); none: the schema's defaults
    progress : called with one line of text per run (seed, controller, errors)
    backend : where the runs go (:mod:`morphomove.batch.backends`; ``None``: this process)

    Raises
    ------
    ScenarioError
        On ``seeds`` outside 1 to :data:`~morphomove.batch.limits.MAX_SEEDS`, on
        ``first_seed`` that is not a non-negative integer.
    """
    check_count(seeds, 1, MAX_SEEDS, "seeds")
    check_count(first_seed, 0, 2**62, "first_seed")
    seed_list = list(range(first_seed, first_seed + seeds))
    specs = [
        straight_line_trial(seed, ctl, sim, overrides, disturbance, sensor, cause)
        for seed in seed_list
        for ctl in CONTROLLERS
    ]
    prefixes = [f"seed {s.seed} {s.controller}" for s in specs]
    runs = walk_straight_line(specs, backend, progress, prefixes)
    return PaperTable.of(sim, seed_list, runs, sensor)


def ablation(
    sim: str = "twin",
    seeds: int = 5,
    first_seed: int = 0,
    level: str = "default",
    sensor: str | None = None,
    controllers: Sequence[str] = ("open-loop",),
    causes: Sequence[str] | None = None,
    overrides: Sequence[Override] = (),
    progress: Progress | None = None,
    backend: Backend | None = None,
) -> Ablation:
    """Walk ``straight-line`` for seeds ``first_seed .. first_seed + seeds - 1`` with each
    controller: ideal, every cause of ``level`` on, then each of ``causes`` (``None``: every
    cause the plant offers, :func:`~morphomove.sim.registry.plant_causes`) alone.

    ``overrides``, ``progress``, ``backend``: as in :func:`paper_table`.

    Raises
    ------
    ScenarioError
        Unknown plant, level, sensor or cause (from the plant registry).
    """
    rows = ablation_rows(sim, causes)
    seed_list = list(range(first_seed, first_seed + seeds))
    specs = []
    prefixes = []
    for row in rows:
        disturbance, cause = row_disturbance(row, level)
        for ctl in controllers:
            for seed in seed_list:
                specs.append(
                    straight_line_trial(seed, ctl, sim, overrides, disturbance, sensor, cause)
                )
                prefixes.append(f"{row} seed {seed} {ctl}")
    runs = walk_straight_line(specs, backend, progress, prefixes, with_outcome=False)
    return Ablation.of(sim, level, sensor, seed_list, controllers, rows, runs)


def flight_line(result: TrialResult) -> str:
    """The progress line of a flight trial: experiment, controller, seed, RMSE and status."""
    spec = result.spec
    head = f"{spec.experiment} {spec.controller} seed {spec.seed}"
    if not result.ok:
        return f"{head}: failed ({result.message})"
    return f"{head}: RMSE {float(result.metrics['rmse_m']) * 100:.2f} cm ({result.outcome})"


def flight_table_specs(
    sim: str,
    seeds: Sequence[int],
    disturbance: str,
    controllers: Sequence[str],
    experiments: Sequence[str] = FLIGHT_EXPERIMENTS,
    sensor: str | None = None,
) -> list[TrialSpec]:
    """The ``flight`` trials of the flight table: each experiment, controller and seed, in
    that order, runs kept whole."""
    return [
        TrialSpec(
            "flight",
            seed,
            ctl,
            sim,
            name,
            disturbance=disturbance,
            sensor=sensor,
            keep_run=True,
        )
        for name in experiments
        for ctl in controllers
        for seed in seeds
    ]


def flight_table(
    sim: str,
    seeds: int = 10,
    first_seed: int = 0,
    disturbance: str = "default",
    controllers: Sequence[str] | None = None,
    experiments: Sequence[str] = FLIGHT_EXPERIMENTS,
    progress: Progress | None = None,
    sensor: str | None = None,
    backend: Backend | None = None,
) -> FlightTable:
    """Every experiment of ``experiments`` with every flight controller (``None``: every
    registered one) for seeds ``first_seed .. first_seed + seeds - 1`` on plant ``sim`` (one
    that declares flight), sensing with ``sensor``, as a batch on ``backend`` (``None``: this
    process); ``progress`` gets one line per run, in order.

    Raises
    ------
    ScenarioError
        An unknown flight controller (before any run).
    TrialFailedError
        On the first failed trial.
    """
    ctls = list(controllers) if controllers is not None else flight_controller_names()
    for ctl in ctls:
        check_flight_controller(ctl, "flight_controller")
    seed_list = list(range(first_seed, first_seed + seeds))
    specs = flight_table_specs(sim, seed_list, disturbance, ctls, experiments, sensor)

    def report(index: int, result: TrialResult) -> None:
        if progress is not None:
            progress(flight_line(result))

    results = run_trials(specs, backend or in_process(), report)
    runs = [r for r in whole_runs(results) if isinstance(r, FlightExperimentRun)]
    return FlightTable(seed_list, disturbance, runs)
