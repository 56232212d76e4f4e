"""``morphomove experiment NAME [--controller mpc|open-loop] [--sim S] [--seed N]
[--penalise cycle_end|all] [--json OUT] [--plot OUT.png]``: the paper's path-following
experiments (Section VI).

NAME is ``straight-line`` (Table III, Fig. 7), ``complex-xy`` (Fig. 8), ``paper-table``
(Table III over ``--seeds K`` seeds, the paper's figures beside ours) or ``ablation``. The runs of
``paper-table`` and ``ablation`` are a batch (:mod:`morphomove.batch.tables`) on ``--jobs N``
workers (default: every core) of ``--backend local|ray|dask`` (``--address``: a running
cluster); their output is the same for any of these. Without ``--controller``
both controllers run. A summary goes to stdout, progress to stderr (``paper-table``: a bar with
ETA on a terminal, :mod:`morphomove.progress`). ``--record OUT`` writes a ROS 2 bag of every
run into the new directory OUT (:func:`morphomove.record.recorder.record_experiments`). Exit 0
when the runs
completed (whatever their errors); 2 for bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from morphomove.cli import add_batch_options, add_plant_options, positive_int, walk_controller

if TYPE_CHECKING:
    from morphomove.batch.trial import Override
    from morphomove.control.base import WalkSettings
    from morphomove.mission.experiments import ExperimentRun


def register(sub: Any) -> None:
    """Add the ``experiment`` sub-command."""
    p = sub.add_parser(
        "experiment",
        help="run the paper's path-following experiments (with / without MPC)",
        description=(
            "Walk the straight line (Table III) or the complex xy path with the MPC and the "
            "open-loop baseline, or print Table III over several seeds (NAME = paper-table)."
        ),
    )
    p.add_argument(
        "name", metavar="NAME", help="straight-line, complex-xy, paper-table or ablation"
    )
    p.add_argument(
        "--controller",
        type=walk_controller,
        default=None,
        help="run only this walk controller (mpc, open-loop or another registered one; "
        "default: both)",
    )
    add_plant_options(p, "kinematic")
    p.add_argument(
        "--seeds", type=positive_int, default=10, help="paper-table: number of seeds (10)"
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
        default="cycle_end",
        help="the MPC's stage cost: the predicted positions at the gait-cycle ends (cycle_end, "
        "the default) or every predicted sub-step, the paper's literal cost (all)",
    )
    add_batch_options(p)  # paper-table and ablation
    p.add_argument("--json", metavar="OUT", default=None, help="write the results as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure")
    p.add_argument(
        "--record",
        metavar="OUT",
        default=None,
        help="write a ROS 2 bag of each run into the new directory OUT (OUT/mpc, "
        "OUT/open-loop; not for paper-table; the 'record' extra)",
    )
    p.set_defaults(func=run)


def _line(run: ExperimentRun) -> str:
    m = run.metrics
    return (
        f"{run.name} {run.controller:<9}: cross-track RMSE {m.rmse_m * 100:.2f} cm, "
        f"max {m.max_error_m * 100:.2f} cm, final {m.final_error_m * 100:.2f} cm "
        f"(cycle ends; every sample incl. the gait zig-zag: "
        f"RMSE {m.substep_rmse_m * 100:.2f} cm), {len(run.log.substeps_m)} cycles, "
        f"ended {m.along_track_final_m * 100:+.2f} cm along the path's end, "
        f"goal distance {m.goal_distance_m * 100:.2f} cm, {run.log.status.value}"
    )


def _progress(text: str) -> None:
    """A progress line, to stderr."""
    print(text, file=sys.stderr, flush=True)


def _write_outputs(
    args: argparse.Namespace,
    plotted: Sequence[ExperimentRun],
    document: Callable[[], dict[str, Any]],
    plot: Callable[[str], None] | None = None,
) -> None:
    """``--plot``: ``plot(path)`` (default: the figure of the ``plotted`` runs); ``--json``:
    ``document()``; a ``wrote`` line for each."""
    from morphomove.io import write_json

    if args.plot:
        if plot is None:
            from morphomove.viz.experiment_plot import save_experiment_plot

            save_experiment_plot(plotted, args.plot)
        else:
            plot(args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, document())
        print(f"wrote {args.json}")


def _overrides(args: argparse.Namespace) -> tuple[Override, ...]:
    """The trials' ``controller:`` settings from ``--penalise`` and ``--horizon``."""
    out: tuple[Override, ...] = (("controller.penalise", args.penalise),)
    if args.horizon is not None:
        out += (("controller.horizon", args.horizon),)
    return out


def _paper_table(args: argparse.Namespace) -> int:
    """``NAME = paper-table``: print Table III over ``--seeds`` seeds, plot the runs of
    ``--seed``."""
    from morphomove.batch.backends import open_backend
    from morphomove.batch.tables import paper_table
    from morphomove.mission.experiments import CONTROLLERS
    from morphomove.progress import ProgressReporter

    with (
        open_backend(args.backend, args.jobs, args.address) as backend,
        ProgressReporter("paper-table", total=args.seeds * len(CONTROLLERS)) as bar,
    ):

        def progress(text: str) -> None:  # one call per seed x controller
            bar.say(text)
            bar.advance()

        table = paper_table(
            args.sim,
            args.seeds,
            args.seed,
            args.disturbance or "default",
            _overrides(args),
            progress=progress,
            sensor=args.sensor,
            cause=args.cause[0] if args.cause else None,
            backend=backend,
        )
    print(table.format())
    first = [r for r in table.runs if r.seed == args.seed]
    _write_outputs(args, first, table.to_json)
    return 0


def _ablation(args: argparse.Namespace) -> int:
    """``NAME = ablation``: the straight line with each disturbance cause alone, over
    ``--seeds`` seeds from ``--seed`` (open loop unless ``--controller``)."""
    from morphomove.batch.backends import open_backend
    from morphomove.batch.tables import ablation
    from morphomove.mission.ablation import ablation_rows
    from morphomove.progress import ProgressReporter

    rows = ablation_rows(args.sim, args.cause)  # an unknown cause: exit 2 before any work
    controllers = [args.controller] if args.controller else ["open-loop"]
    total = len(rows) * args.seeds * len(controllers)
    with (
        open_backend(args.backend, args.jobs, args.address) as backend,
        ProgressReporter("ablation", total=total) as bar,
    ):

        def progress(text: str) -> None:  # one call per run
            bar.say(text)
            bar.advance()

        table = ablation(
            args.sim,
            args.seeds,
            args.seed,
            args.disturbance or "default",
            args.sensor,
            controllers,
            args.cause,
            _overrides(args),
            progress=progress,
            backend=backend,
        )
    print(table.format())
    doc = table.to_json()

    def plot(path: str) -> None:
        from morphomove.viz.ablation_plot import save_ablation_plot

        save_ablation_plot(doc, path)

    _write_outputs(args, table.runs, lambda: doc, plot)
    return 0


def _experiments(args: argparse.Namespace, settings: WalkSettings) -> list[ExperimentRun]:
    """Run experiment ``NAME`` with each controller, printing a summary line per run."""
    from morphomove.control.base import make_walk_controller
    from morphomove.mission.experiments import CONTROLLERS, experiment_path, run_experiment
    from morphomove.robot import DEFAULT_PARAMS

    experiment_path(args.name)  # unknown name -> exit 2
    controllers = [args.controller] if args.controller else list(CONTROLLERS)
    runs = []
    for ctl in controllers:
        _progress(f"{args.name}: walking with {ctl} on the {args.sim} plant (seed {args.seed})")
        r = run_experiment(
            args.name,
            ctl,
            args.sim,
            args.seed,
            args.disturbance or "default",
            DEFAULT_PARAMS,
            walker=make_walk_controller(ctl, DEFAULT_PARAMS, settings.mpc),
            settings=settings,
            sensor=args.sensor,
            cause=args.cause[0] if args.cause else None,
        )
        runs.append(r)
        print(_line(r))
    return runs


def run(args: argparse.Namespace) -> int:
    """Run the experiment(s), print the summary, write the outputs."""
    from morphomove.cli import check_output_paths
    from morphomove.control.base import walk_settings
    from morphomove.errors import ScenarioError
    from morphomove.mission.experiments import comparison_json
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.registry import plant_kinds
    from morphomove.world.schema import ControllerSpec

    outputs = {"--plot": args.plot, "--json": args.json}
    check_output_paths(outputs)
    if args.record is not None:
        from morphomove.record.bag import check_record_path

        if args.name in ("paper-table", "ablation"):
            raise ScenarioError("record one experiment: straight-line or complex-xy", "--record")
        check_record_path(args.record, outputs)
    settings = walk_settings(ControllerSpec(penalise=args.penalise), DEFAULT_PARAMS, args.horizon)
    if args.sim not in plant_kinds():  # before any work (building a twin plant is not free)
        raise ScenarioError(
            f"unknown simulator {args.sim!r}; choose one of {', '.join(plant_kinds())}", "sim"
        )
    if args.name == "ablation":
        return _ablation(args)
    if args.cause is not None and len(args.cause) > 1:
        raise ScenarioError(
            f"one cause at a time outside the ablation, got {', '.join(args.cause)}", "--cause"
        )
    if args.name == "paper-table":
        return _paper_table(args)
    runs = _experiments(args, settings)
    if len(runs) == 2:
        doc = comparison_json(runs)
        imp = doc["improvement_percent"]
        print(f"improvement with MPC: RMSE {imp['rmse']:.2f} %, max error {imp['max_error']:.2f} %")
    bag = None
    if args.record is not None:  # a directory, rendered first and renamed after the files
        from morphomove.record.recorder import record_experiments

        bag = record_experiments(runs, args.record)
    try:
        _write_outputs(args, runs, lambda: comparison_json(runs))
        if bag is not None:
            print(f"wrote {bag.commit()} (a rosbag2 per run)")
    finally:
        if bag is not None:
            bag.discard()
    return 0
