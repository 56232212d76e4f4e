"""``morphomove experiment NAME [--controller mpc|open-loop] [--sim S] [--seed N]
[--penalise cycle_end|all] [--json OUT] [--plot OUT.png]``: the paper's path-following
experiments (Section VI), and the flight experiments
``morphomove experiment flight-line|flight-gusts|flight-reach --sim twin
[--flight-controller cascaded|mpc] [--seed N] [--json OUT] [--plot OUT.png]``.

NAME is ``straight-line`` (Table III, Fig. 7), ``complex-xy`` (Fig. 8), ``paper-table``
(Table III over ``--seeds K`` seeds, the paper's figures beside ours), ``ablation``, or one of
the flight experiments (:mod:`morphomove.mission.flight_experiments`, twin only). The runs of
``paper-table`` and ``ablation`` are a batch (:mod:`morphomove.batch.tables`) on ``--jobs N``
workers (default: every core) of ``--backend local|ray|dask`` (``--address``: a running
cluster); their output is the same for any of these. Without ``--controller`` both walk
controllers run; without ``--flight-controller`` every registered flight controller flies
(``flight-table``: every flight experiment over ``--seeds`` seeds). A summary goes to stdout,
progress to stderr (``paper-table``: a bar with
ETA on a terminal, :mod:`morphomove.progress`). ``--record OUT`` writes a ROS 2 bag of every
run into the new directory OUT (:func:`morphomove.record.recorder.record_experiments`). Exit 0
when the runs
completed (whatever their errors); 2 for bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from morphomove.cli import (
    add_batch_options,
    add_flight_controller_option,
    add_plant_options,
    positive_int,
    walk_controller,
)

if TYPE_CHECKING:
    from morphomove.batch.trial import Override
    from morphomove.control.base import WalkSettings
    from morphomove.mission.experiments import ExperimentRun
    from morphomove.mission.flight_experiments import FlightExperimentRun

FLIGHT_NAMES = ("flight-line", "flight-gusts", "flight-reach")
"""The flight experiments (:data:`morphomove.mission.flight_experiments.FLIGHT_EXPERIMENTS`,
kept here so that building the parser imports no experiment module; a test keeps them equal)."""

FLIGHT_TABLE = "flight-table"
"""Every flight experiment over ``--seeds`` seeds
(:func:`~morphomove.mission.flight_experiments.flight_table`)."""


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
        "name",
        metavar="NAME",
        help="straight-line, complex-xy, paper-table, ablation, or a flight experiment on the "
        "twin: " + ", ".join(FLIGHT_NAMES) + " (flight-table: all of them over --seeds seeds)",
    )
    p.add_argument(
        "--controller",
        type=walk_controller,
        default=None,
        help="run only this walk controller (mpc, open-loop or another registered one; "
        "default: both)",
    )
    add_plant_options(p, "kinematic")
    add_flight_controller_option(p, "flight experiments; default: every registered one")
    p.add_argument(
        "--seeds",
        type=positive_int,
        default=10,
        help="paper-table, ablation, flight-table: number of seeds (10)",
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
        table = paper_table(
            args.sim,
            args.seeds,
            args.seed,
            args.disturbance or "default",
            _overrides(args),
            progress=bar.step,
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
        table = ablation(
            args.sim,
            args.seeds,
            args.seed,
            args.disturbance or "default",
            args.sensor,
            controllers,
            args.cause,
            _overrides(args),
            progress=bar.step,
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


def _flight_line(run: FlightExperimentRun) -> str:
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


def _flight(args: argparse.Namespace) -> int:
    """A flight experiment with each flight controller (``--flight-controller``: that one)."""
    from morphomove.control.base import flight_controller_names
    from morphomove.errors import ScenarioError
    from morphomove.io import write_json
    from morphomove.mission.flight_experiments import (
        flight_comparison_json,
        run_flight_experiment,
    )

    if args.sim != "twin":
        raise ScenarioError(
            f"the flight experiments fly the MuJoCo twin, not the {args.sim} plant: add --sim twin",
            "--sim",
        )
    for option, given in (("--controller", args.controller), ("--cause", args.cause)):
        if given is not None:
            raise ScenarioError("not for the flight experiments", option)
    if args.name == FLIGHT_TABLE:
        if args.plot:
            raise ScenarioError("not for flight-table (plot one experiment)", "--plot")
        return _flight_table(args)
    controllers = [args.flight_controller] if args.flight_controller else flight_controller_names()
    runs = []
    for ctl in controllers:
        _progress(f"{args.name}: flying with {ctl} on the twin (seed {args.seed})")
        run = run_flight_experiment(
            args.name, ctl, "twin", args.seed, args.disturbance or "default", sensor=args.sensor
        )
        runs.append(run)
        print(_flight_line(run))
    if args.plot:
        from morphomove.viz.flight_plot import save_flight_plot

        save_flight_plot(runs, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, flight_comparison_json(runs))
        print(f"wrote {args.json}")
    return 0


def _flight_table(args: argparse.Namespace) -> int:
    """``NAME = flight-table``: every flight experiment with every flight controller (or
    ``--flight-controller``) over ``--seeds`` seeds from ``--seed``."""
    from morphomove.control.base import flight_controller_names
    from morphomove.io import write_json
    from morphomove.mission.flight_experiments import FLIGHT_EXPERIMENTS, flight_table
    from morphomove.progress import ProgressReporter

    controllers = [args.flight_controller] if args.flight_controller else flight_controller_names()
    total = args.seeds * len(controllers) * len(FLIGHT_EXPERIMENTS)
    with ProgressReporter("flight-table", total=total) as bar:
        table = flight_table(
            args.seeds,
            args.seed,
            args.disturbance or "default",
            controllers,
            progress=bar.step,
            sensor=args.sensor,
        )
    print(table.format())
    if args.json:
        write_json(args.json, table.to_json())
        print(f"wrote {args.json}")
    return 0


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
    if args.name in (*FLIGHT_NAMES, FLIGHT_TABLE):
        if args.record is not None:
            raise ScenarioError("not for the flight experiments", "--record")
        return _flight(args)
    if args.flight_controller is not None:
        raise ScenarioError(
            f"only for the flight experiments ({', '.join(FLIGHT_NAMES)})", "--flight-controller"
        )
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
