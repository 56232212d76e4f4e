"""Parameter sweeps: a grid or a random sample over dotted scenario keys, times seeds.

A sweep file (``morphomove sweep SPEC.yaml``)::

    kind: walk                 # a trial kind: walk (an experiment path), plan (a scenario),
                               # flight (a flight experiment) or another registered one
    experiment: straight-line  # walk: straight-line (default) or complex-xy
    controllers: [mpc, open-loop]   # walk: default [mpc]; flight: flight controllers
    sim: kinematic             # walk: default kinematic; flight: default a plant that flies
    seeds: 10                  # trial seeds per cell: SeedSequence(seed).spawn(seeds)
    seed: 0                    # the root seed (sweep --seed overrides it)
    fixed:                     # set in every trial
      simulator.sensor: ideal
    grid:                      # every combination, in the file's order
      controller.horizon: [2, 3, 5]
      simulator.disturbance: [none, default, rough]

or, instead of ``grid``, a random sample (drawn from ``SeedSequence([seed, 1])``)::

    random:
      samples: 50
      params:
        controller.r: {loguniform: [0.02, 2.0]}
        controller.horizon: {integers: [2, 8]}     # both ends included
        simulator.disturbance: {choice: [default, rough]}

The keys are paths into the scenario schema (:mod:`morphomove.world.schema`), under the
sections the trial kind reads (:attr:`~morphomove.batch.kinds.TrialKind.sections`): ``walk``
trials take ``robot.*``, ``controller.*`` and ``simulator.*``; ``plan`` trials (``scenario:`` a
built-in name or a file) take ``world.*``, ``start``, ``goal``, ``planner.*``, ``robot.*`` and
``controller.*``; ``flight`` trials take ``simulator.*``. The kind also says how the seeds
spawn (a plan is deterministic: one seed) and the headline metric
(:attr:`~morphomove.batch.kinds.TrialKind.metric`). Every value and every cell is validated
before the first trial runs (:func:`load_sweep`): a bad key or value is an error naming it
(exit 2). A cell is one combination of values; every cell runs the same seeds (common random
numbers: the cells' differences are not the seeds').
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from morphomove.batch.backends import Backend, stream
from morphomove.batch.kinds import KindSetup, TrialKind, kind_of, trial_runner
from morphomove.batch.out_folder import FolderLock
from morphomove.batch.overrides import check_key, check_overrides, validate
from morphomove.batch.seeds import sampler, spawn_seeds
from morphomove.batch.store import SUMMARY_JSON, ResultStore, result_row
from morphomove.batch.summary import summarise
from morphomove.batch.sweep_spec import MAX_TRIALS, SweepSpec, draw
from morphomove.batch.trial import Override, TrialResult, TrialSpec, freeze, thaw
from morphomove.errors import ScenarioError
from morphomove.io import hold_signals
from morphomove.versioning import versioned
from morphomove.world.overrides import overlapping
from morphomove.world.yaml_files import read_yaml_file

OnCheck = Callable[[int, int], None]
"""Told ``(cells checked, cells)`` while a sweep's cells are validated (a long sample)."""


@dataclass(frozen=True)
class Trial:
    """One trial of a sweep: its place (``index``, ``cell``), the cell's values and the spec."""

    index: int
    cell: int
    params: tuple[Override, ...]
    spec: TrialSpec


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: its file, its kind's settings (defaults filled in), the root seed,
    the swept keys, the cells, every trial, in order, the fixed overrides of every trial (the
    file's ``fixed:`` with ``sweep --set`` applied) and the ``--set`` ones alone."""

    spec: SweepSpec
    setup: KindSetup
    root_seed: int
    keys: tuple[str, ...]
    cells: tuple[tuple[Override, ...], ...]
    trials: tuple[Trial, ...]
    fixed: tuple[Override, ...] = ()
    overrides: tuple[Override, ...] = ()

    @property
    def metric(self) -> str:
        """The headline metric (summary table, plot): the kind's (``rmse_m``, ``energy_j``)."""
        return kind_of(self.spec.kind).metric


def load_sweep(
    path: str | Path,
    seed: int | None = None,
    overrides: Sequence[Override] = (),
    on_check: OnCheck | None = None,
) -> Sweep:
    """Read and validate sweep file ``path`` with the bounded YAML loader
    (:func:`~morphomove.world.yaml_files.read_yaml_file`: size, aliases, depth, duplicate keys);
    ``seed`` (``sweep --seed``) replaces its root seed, ``overrides`` (``sweep --set``) are
    fixed in every trial, ``on_check`` hears of the cells' validation (:func:`make_sweep`).

    Raises
    ------
    ScenarioError
        (exit 2) For a missing or unreadable file, invalid YAML, an unknown field, a bad key
        or value (naming it), a cell whose scenario does not validate, or an override that
        the file sweeps.
    """
    data = read_yaml_file(path, "sweep file", "SPEC")
    return make_sweep(data, seed, overrides, on_check)


def make_sweep(
    data: Any,
    seed: int | None = None,
    overrides: Sequence[Override] = (),
    on_check: OnCheck | None = None,
) -> Sweep:
    """The :class:`Sweep` of the sweep file's mapping ``data`` (as :func:`load_sweep`).

    ``overrides`` are set in every trial as the file's ``fixed:`` keys are, replacing a fixed
    key they overlap (the command line over the file); a key the file sweeps (``grid:``,
    ``random:``) is an error naming it. The number of trials is checked against
    :data:`MAX_TRIALS` from the counts alone, before any cell is built; ``on_check(done,
    cells)`` is told how the validation of the cells goes.
    """
    if not isinstance(data, dict):
        raise ScenarioError("a sweep file is a mapping (kind, grid or random, seeds...)", "SPEC")
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"]) or "SPEC"
        raise ScenarioError(err["msg"], loc) from None
    root = spec.seed if seed is None else seed
    kind = kind_of(spec.kind)  # an unknown kind: the registry's message, on ``kind``
    setup = kind.check(
        KindSetup(spec.experiment, spec.scenario, spec.controllers, spec.sim, spec.seeds)
    )
    controllers = setup.controllers or ("",)
    n_seeds = spec.seeds if kind.seeded else 1
    n = trial_count(spec) // spec.seeds * n_seeds * len(controllers)
    if n > MAX_TRIALS:
        where = "grid" if spec.grid else "random.samples" if spec.random else "seeds"
        raise ScenarioError(f"{n:,} trials is more than {MAX_TRIALS:,}", where)
    fixed, cells = _checked_cells(spec, kind, setup, root, tuple(overrides), on_check)
    swept = tuple(spec.grid) if spec.grid else tuple(spec.random.params if spec.random else ())
    seeds = spawn_seeds(root, spec.seeds) if kind.seeded else [0]
    trials: list[Trial] = []
    for c, cell in enumerate(cells):
        for controller in controllers:
            for s in seeds:
                trial = TrialSpec(
                    spec.kind,
                    s,
                    controller,
                    setup.sim or "",
                    setup.experiment or "",
                    setup.scenario,
                    (*fixed, *cell),
                )
                trials.append(Trial(len(trials), c, cell, trial))
    return Sweep(spec, setup, root, swept, tuple(cells), tuple(trials), fixed, tuple(overrides))


def trial_count(spec: SweepSpec) -> int:
    """Cells x seeds of ``spec`` (one controller), from the counts alone: a grid's cells are
    the product of its axes' lengths, computed, not built."""
    if spec.random is not None:
        cells = spec.random.samples
    else:
        cells = math.prod(len(values) for values in spec.grid.values())
    return cells * spec.seeds


def _checked_cells(
    spec: SweepSpec,
    kind: TrialKind,
    setup: KindSetup,
    root: int,
    overrides: tuple[Override, ...] = (),
    on_check: OnCheck | None = None,
) -> tuple[tuple[Override, ...], list[tuple[Override, ...]]]:
    """The fixed overrides (the file's, then ``overrides``) and the cells of ``spec``, every
    key and value validated against the scenario of ``kind`` (each value alone first, so that
    the error names its key)."""
    base = kind.base_data(setup)
    keys = [*spec.fixed, *spec.grid, *(spec.random.params if spec.random else {})]
    for key in keys:
        check_key(key, kind)
    doubled = sorted(set(spec.fixed) & set(spec.grid))
    if doubled:
        raise ScenarioError(f"{doubled[0]!r} is both fixed and swept", f"grid.{doubled[0]}")
    if spec.grid and spec.random is not None:
        raise ScenarioError("give a grid or a random sample, not both", "random")
    fixed = _file_fixed(spec, kind, base, overrides)
    for key, value in fixed:
        validate(base, ((key, value),), f"fixed.{key}")
    fixed = (*fixed, *overrides)
    for key, values in spec.grid.items():
        if not values:
            raise ScenarioError("give at least one value", f"grid.{key}")
        for value in values:
            validate(base, (*fixed, (key, freeze(value))), f"grid.{key}")
    cells = _cells(spec, root)
    for i, cell in enumerate(cells):
        validate(base, (*fixed, *cell), _cell_key(cell))
        if on_check is not None and (i % CHECK_REPORT_EVERY == 0 or i + 1 == len(cells)):
            on_check(i + 1, len(cells))
    return fixed, cells


CHECK_REPORT_EVERY = 1000
"""Cells validated between two ``on_check`` reports."""


def _file_fixed(
    spec: SweepSpec, kind: TrialKind, base: dict[str, Any], overrides: tuple[Override, ...]
) -> tuple[Override, ...]:
    """The file's ``fixed:`` overrides without those that ``overrides`` (``--set``) replace,
    each ``--set`` checked first (:func:`~morphomove.batch.overrides.check_overrides`)."""
    swept = (*spec.grid, *(spec.random.params if spec.random else {}))
    check_overrides(overrides, kind, base, swept)
    return tuple(
        (k, freeze(v))
        for k, v in spec.fixed.items()
        if not any(overlapping(k, key) for key, _ in overrides)
    )


def _cell_key(cell: tuple[Override, ...]) -> str:
    return "cell " + ", ".join(f"{k}={v}" for k, v in cell) if cell else "fixed"


def _cells(spec: SweepSpec, root: int) -> list[tuple[Override, ...]]:
    """The cells of the grid (every combination, file order) or of the random sample."""
    if spec.random is not None:
        rng = sampler(root)
        out = []
        for _ in range(spec.random.samples):
            cell = []
            for key, dist in spec.random.params.items():
                cell.append((key, freeze(draw(rng, dist))))
            out.append(tuple(cell))
        return out
    if not spec.grid:
        return [()]
    keys = list(spec.grid)
    return [
        tuple((k, freeze(v)) for k, v in zip(keys, values, strict=True))
        for values in itertools.product(*spec.grid.values())
    ]


OnTrial = Callable[[Trial, TrialResult], None]
"""Called with each trial and its result as it comes back (in the order the trials end)."""


def pending(sweep: Sweep, done: Collection[str]) -> list[Trial]:
    """The trials of ``sweep`` whose spec hash is not among ``done`` (a resumed sweep)."""
    return [t for t in sweep.trials if t.spec.spec_hash not in done]


@dataclass(frozen=True)
class SweepRun:
    """What :func:`run_sweep` did: trials ``resumed`` from the folder, trials ``ran`` now,
    how many of all ``failed``, the ``summary`` and the files written."""

    resumed: int
    ran: int
    failed: int
    summary: dict[str, Any]
    paths: list[Path]


def summary_document(sweep: Sweep, rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """The ``summary.json`` document of ``sweep`` with results-table ``rows``."""
    rows = list(rows)
    spec, setup = sweep.spec, sweep.setup
    document = {
        "status": "ok",
        "kind": spec.kind,
        "experiment": setup.experiment,
        "scenario": setup.scenario,
        "sim": setup.sim,
        "seed": sweep.root_seed,
        "seeds": spec.seeds,
        "keys": list(sweep.keys),
        "fixed": {k: thaw(v) for k, v in sweep.fixed},
        "overrides": {k: thaw(v) for k, v in sweep.overrides},
        "metric": sweep.metric,
        "trials": len(rows),
        "failed": sum(r["status"] != "ok" for r in rows),
        "cells": summarise(rows, sweep.keys),
    }
    return versioned(document)


def run_sweep(
    sweep: Sweep,
    folder: str | Path,
    backend: Backend,
    on_trial: OnTrial | None = None,
    on_resume: Callable[[int], None] | None = None,
    resume: bool = True,
) -> SweepRun:
    """Run the trials of ``sweep`` not yet in ``folder`` on ``backend`` and write the results
    there (:mod:`morphomove.batch.store`: the table, ``summary.json``).

    ``folder`` is held for the run (:class:`~morphomove.batch.out_folder.FolderLock`: a second
    run into it is refused, exit 2) and checked writable before any trial; the rows resumed
    from it are checked before any trial too (the table's columns, each row's kind, controller
    and seed against its spec hash: exit 2 for a table that is not this sweep's). ``resume`` False:
    the trials already in ``folder`` are not read but run again (their rows replaced).
    ``on_resume(n)`` is told how many finished trials were found in ``folder`` (skipped),
    ``on_trial(trial, result)`` each result as it comes back (in the order they finish). Each
    finished trial is appended to the store's write-ahead file as it comes back, and an
    interrupt (or any error) writes every finished trial to the tables before it propagates,
    so the next run resumes from there.
    """
    with FolderLock(folder):
        store = ResultStore(folder, sweep.keys)
        place = {t.spec.spec_hash: (t.index, t.cell) for t in sweep.trials}
        resumed = store.load(place) if resume else 0
        store.check_rows({t.spec.spec_hash: _identity(t) for t in sweep.trials})
        if on_resume is not None:
            on_resume(resumed)
        todo = pending(sweep, store.rows.keys())
        try:
            store.start()
            ran = _run_into(store, todo, backend, on_trial)
            summary = summary_document(sweep, store.rows.values())
            paths = store.flush({SUMMARY_JSON: summary})
        except BaseException:
            with hold_signals():  # a second Ctrl-C does not cut the last write short
                store.flush()
            raise
        finally:
            store.close()
    return SweepRun(resumed, ran, int(summary["failed"]), summary, paths)


def _identity(trial: Trial) -> dict[str, Any]:
    """What a results row of ``trial`` must say it was (:meth:`ResultStore.check_rows`)."""
    spec = trial.spec
    return {"kind": spec.kind, "controller": spec.controller, "seed": spec.seed}


def _run_into(
    store: ResultStore, todo: list[Trial], backend: Backend, on_trial: OnTrial | None
) -> int:
    """Run ``todo`` on ``backend``, each result into ``store`` as it finishes; how many ran."""
    specs = [t.spec for t in todo]
    ran = 0
    for i, result in stream(backend, trial_runner(specs), specs):
        trial = todo[i]
        store.add(result_row(trial.index, trial.cell, trial.params, result))
        ran += 1
        if on_trial is not None:
            on_trial(trial, result)
        if store.due():
            store.flush()
    return ran
