"""The paper's tables over seeds as batches: Table III (:func:`paper_table`) and the ablation
of the disturbance causes (:func:`ablation`).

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
from morphomove.batch.trial import Override, TrialFailedError, TrialResult, TrialSpec
from morphomove.mission.ablation import Ablation, ablation_rows, row_disturbance
from morphomove.mission.experiments import CONTROLLERS, ExperimentRun, PaperTable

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
) -> TrialSpec:
    """One walk of Table III's straight line, its whole run kept for the tables."""
    return TrialSpec(
        "walk",
        seed,
        controller,
        sim,
        "straight-line",
        overrides=tuple(overrides),
        disturbance=disturbance,
        sensor=sensor,
        cause=cause,
        keep_run=True,
    )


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
        if progress is None:
            return
        m = result.metrics
        if not result.ok:
            progress(f"{prefixes[index]}: failed ({result.message})")
        else:
            progress(
                f"{prefixes[index]}: RMSE {float(m['rmse_m']) * 100:.2f} cm, "
                f"max {float(m['max_error_m']) * 100:.2f} cm"
                + (f" ({result.outcome})" if with_outcome else "")
            )

    results = run_trials(specs, backend or in_process(), report)
    runs = []
    for result in results:
        if not result.ok:
            raise TrialFailedError(result)
        assert result.run is not None  # keep_run
        runs.append(result.run)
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
    """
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
