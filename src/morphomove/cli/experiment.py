"""``morphomove experiment NAME [--controller mpc|open-loop] [--flight-controller NAME]
[--sim S] [--seed N] [--seeds K] [--disturbance L] [--sensor S] [--cause C]
[--penalise cycle_end|all] [--set KEY=VALUE ...] [--jobs N] [--backend B] [--address A]
[--resume DIR] [--json OUT] [--plot OUT.png] [--record OUT]``: the paper's path-following
experiments (Section VI) and the flight experiments.

NAME is a registered experiment (:mod:`morphomove.mission.experiment_role`, the built-ins in
:mod:`morphomove.batch.experiments`): ``straight-line`` (Table III, Fig. 7), ``complex-xy``
(Fig. 8), ``paper-table`` (Table III over ``--seeds K`` seeds, the paper's figures beside
ours), ``ablation``, the flight experiments ``flight-line``, ``flight-gusts``,
``flight-reach`` and ``flight-table`` (every flight experiment over ``--seeds`` seeds). The
command dispatches through the registry: the experiment gives its trials, which run as one
batch (:func:`morphomove.batch.backends.run_trials`) on ``--jobs N`` workers (default: every
core) of ``--backend local|ray|dask`` (``--address``: a running cluster), kept in ``--resume
DIR`` (:mod:`morphomove.batch.cache`); their output is the same for any of these. The flight
experiments need a plant that declares flight (``--sim``, default: the first registered one,
:func:`morphomove.sim.registry.plant_kinds_with`); the others default to ``kinematic``.
Without ``--controller`` both walk controllers run; without ``--flight-controller`` every
registered flight controller flies. ``--set KEY=VALUE`` sets a scenario key in every trial
(:func:`morphomove.batch.overrides.add_overrides`: appended to each trial's
:attr:`~morphomove.batch.trial.TrialSpec.overrides`, so it is in the spec hash); the keys a
trial reads are checked before any work (the walks: ``robot.*``, ``controller.*``,
``simulator.*``; the flights: ``simulator.*``), and the JSON's ``overrides`` records them. A
summary goes to stdout, a progress line per run to
stderr (a bar with ETA on a terminal, :mod:`morphomove.progress`). ``--json`` carries
``"schema_version": 2``. ``--record OUT`` writes a ROS 2 bag of every run into the new
directory OUT (:func:`morphomove.record.recorder.record_experiments`). Exit 0 when the runs
completed (whatever their errors); 2 for bad input.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from morphomove.cli import (
    add_batch_options,
    add_flight_controller_option,
    add_plant_options,
    walk_controller,
)
from morphomove.cli.batch_run import add_resume_option, run_batch
from morphomove.cli.options import (
    MAX_SEEDS,
    OPTION_KEYS,
    add_set_option,
    seeds_count,
    set_overrides,
)
from morphomove.mission.experiment_role import FLIGHT_EXPERIMENT_NAMES

if TYPE_CHECKING:
    from morphomove.batch.trial import Override
    from morphomove.mission.experiment_role import Experiment, ExperimentOptions, ExperimentOutput

FLIGHT_NAMES = FLIGHT_EXPERIMENT_NAMES
"""The built-in flight experiments (as
:data:`morphomove.mission.flight_experiments.FLIGHT_EXPERIMENTS`, named without importing an
experiment module, so that building the parser stays light; a test keeps them equal)."""

FLIGHT_TABLE = "flight-table"
"""Every flight experiment over ``--seeds`` seeds."""

DEFAULT_WALK_PLANT = "kinematic"
"""``--sim`` of the walk experiments when not given."""


def register(sub: Any) -> None:
    """Add the ``experiment`` sub-command."""
    p = sub.add_parser(
        "experiment",
        help="run the paper's path-following experiments (with / without MPC)",
        description=(
            "Walk the straight line (Table III) or the complex xy path with the MPC and the "
            "open-loop baseline, or print Table III over several seeds (NAME = paper-table). "
            "Every experiment's runs are trials of one batch (--jobs, --backend, --address; "
            "--resume DIR keeps each finished run in DIR, and a run again with the same DIR "
            "runs only the missing ones); its JSON is the same for any of these."
        ),
    )
    p.add_argument(
        "name",
        metavar="NAME",
        help="a registered experiment: straight-line, complex-xy, paper-table, ablation, or a "
        "flight experiment on a plant that flies: " + ", ".join(FLIGHT_NAMES) + " (flight-table: "
        "all of them over --seeds seeds)",
    )
    p.add_argument(
        "--controller",
        type=lambda text: ",".join(walk_controller(c) for c in text.split(",")),
        default=None,
        help="run only this walk controller (mpc, open-loop or another registered one; "
        "default: both)",
    )
    add_plant_options(
        p,
        DEFAULT_WALK_PLANT,
        "plant: a registered plant kind (default: kinematic; the flight experiments: the first "
        "plant that declares flight, the twin)",
    )
    p.set_defaults(sim=None)  # None: the experiment's default plant
    add_flight_controller_option(p, "flight experiments; default: every registered one")
    p.add_argument(
        "--seeds",
        type=seeds_count,
        default=10,
        help=f"paper-table, ablation, flight-table: number of seeds, 1 to {MAX_SEEDS:,} (10)",
    )
    p.add_argument(
        "--cause",
        action="append",
        default=None,
        metavar="CAUSE",
        help="turn on only this disturbance cause of --disturbance (e.g. zero_offset on the "
        "twin); ablation: the causes to tabulate, repeatable (default: every cause of the plant)",
    )
    p.add_argument(
        "--penalise",
        choices=("cycle_end", "all"),
        default=None,
        help="the MPC's stage cost: the predicted positions at the gait-cycle ends (cycle_end, "
        "the default) or every predicted sub-step, the paper's literal cost (all)",
    )
    add_set_option(
        p,
        "set in every trial's scenario (the walks read robot, controller and simulator keys, "
        "the flights simulator keys) and in its spec hash; not simulator.disturbance (the "
        "level is --disturbance), nor with the option that sets the same key (--horizon, "
        "--sensor, --penalise)",
    )
    add_batch_options(p)
    add_resume_option(p)
    p.add_argument("--json", metavar="OUT", default=None, help="write the results as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure")
    p.add_argument(
        "--record",
        metavar="OUT",
        default=None,
        help="write a ROS 2 bag of each run into the new directory OUT (OUT/mpc, "
        "OUT/open-loop; straight-line and complex-xy only; the 'record' extra)",
    )
    p.set_defaults(func=run)


def _overrides(args: argparse.Namespace) -> tuple[Override, ...]:
    """The trials' ``controller:`` settings from ``--penalise`` and ``--horizon``."""
    out: tuple[Override, ...] = (("controller.penalise", args.penalise or "cycle_end"),)
    if args.horizon is not None:
        out += (("controller.horizon", args.horizon),)
    return out


def _options(args: argparse.Namespace, experiment: Experiment) -> ExperimentOptions:
    """The experiment's options from ``args``; the plant checked against what it needs."""
    from morphomove.mission.experiment_role import (
        ExperimentOptions,
        check_flight_plant,
        default_flight_plant,
    )

    if experiment.needs_flight:
        sim = args.sim or default_flight_plant()
        check_flight_plant(sim, "--sim")  # a plant that does not fly: exit 2, before any work
    else:
        sim = args.sim or DEFAULT_WALK_PLANT
    return ExperimentOptions(
        name=args.name,
        sim=sim,
        seed=args.seed,
        seeds=args.seeds,
        disturbance=args.disturbance,
        sensor=args.sensor,
        controller=args.controller,
        flight_controller=args.flight_controller,
        causes=tuple(args.cause) if args.cause is not None else None,
        overrides=_overrides(args),
        plot=args.plot is not None,
    )


def _check_record(args: argparse.Namespace, experiment: Experiment, outputs: dict) -> None:
    """``--record``: only for an experiment that records its runs; a new directory; the
    'record' extra installed (else exit 2 with its pip command)."""
    import importlib.util

    from morphomove.errors import MissingExtraError, ScenarioError
    from morphomove.record.bag import check_record_path

    if not experiment.records:
        raise ScenarioError(f"not for {args.name}: record one walk experiment", "--record")
    if any(importlib.util.find_spec(m) is None for m in RECORD_MODULES):
        raise MissingExtraError("--record", "record")
    check_record_path(args.record, outputs)


RECORD_MODULES = ("mcap", "rosbags", "zstandard")
"""What ``--record`` imports (the 'record' extra)."""


SHADOWED = ("horizon", "sensor", "penalise")
"""The options of ``experiment`` that set a scenario key (:data:`OPTION_KEYS`): not with a
``--set`` of it."""


def _sets(args: argparse.Namespace) -> tuple[Override, ...]:
    """The ``--set`` overrides; not ``simulator.disturbance``, which the experiments' level
    (``--disturbance``, default ``default``) always sets."""
    from morphomove.errors import ScenarioError
    from morphomove.world.overrides import overlapping

    sets = set_overrides(args, {dest: OPTION_KEYS[dest] for dest in SHADOWED})
    for key, _ in sets:
        if overlapping(key, "simulator.disturbance"):
            raise ScenarioError(
                "the experiments' level is --disturbance (default: default); use it",
                f"--set {key}",
            )
    return sets


def _write(
    args: argparse.Namespace, output: ExperimentOutput, sets: tuple[Override, ...] = ()
) -> None:
    """``--plot``, ``--json`` (with ``schema_version``), ``--record``; a ``wrote`` line each."""
    from morphomove.io import write_json
    from morphomove.versioning import versioned

    bag = None
    if args.record is not None:  # a directory, rendered first and renamed after the files
        from morphomove.record.recorder import record_experiments

        bag = record_experiments(list(output.runs), args.record)
    try:
        if args.plot:
            if output.plot is None:
                from morphomove.viz.experiment_plot import save_experiment_plot

                save_experiment_plot(list(output.runs), args.plot)
            else:
                output.plot(args.plot)
            print(f"wrote {args.plot}")
        if args.json:
            from morphomove.world.overrides import thaw

            overrides = {key: thaw(value) for key, value in sets}  # --set, as every trial ran
            write_json(args.json, versioned({**output.document, "overrides": overrides}))
            print(f"wrote {args.json}")
        if bag is not None:
            print(f"wrote {bag.commit()} (a rosbag2 per run)")
    finally:
        if bag is not None:
            bag.discard()


def run(args: argparse.Namespace) -> int:
    """Run the experiment's trials as one batch, print its summary, write the outputs."""
    from morphomove.batch.overrides import add_overrides
    from morphomove.cli import check_output_paths
    from morphomove.mission.experiment_role import get_experiment

    outputs = {"--plot": args.plot, "--json": args.json}
    check_output_paths(outputs)
    sets = _sets(args)
    experiment = get_experiment(args.name)  # an unknown name: the registry's message, exit 2
    options = _options(args, experiment)
    if args.record is not None:
        _check_record(args, experiment, outputs)
    experiment.check(options)
    specs = add_overrides(experiment.trials(options), sets)  # every trial, before any work
    results = run_batch(args, specs, args.name, experiment.progress)
    output = experiment.summarise(options, results)
    print(output.text)
    _write(args, output, sets)
    return 0
