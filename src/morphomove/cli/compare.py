"""``morphomove compare [--objectives ...] [--random N] [--seed S] [--flight NAME] [--json OUT]
[--plot OUT.png] [--jobs N] [--backend local|ray|dask] [--address A] [--resume DIR]``.

Plans a suite of scenarios (the built-ins plus ``N`` seeded random worlds of
:mod:`morphomove.world.random_worlds`) with every objective and compares each plan's energy,
time and length under the model of :mod:`morphomove.planning.costs` against the paper's
Algorithm 1 on the same scenario. Every plan is checked with
:func:`~morphomove.planning.validate.validate_plan`. Progress goes to stderr (a bar with ETA on
a terminal, :mod:`morphomove.progress`; a one-line notice when the planning kernels compile);
the summary table to stdout; ``--json`` holds every number per scenario. Exit codes: 0 done;
2 bad arguments.

Each scenario is one ``compare`` trial (:mod:`morphomove.batch.compare`) submitted to the one
batch runner (:func:`morphomove.batch.backends.run_trials`) on ``--jobs`` workers of a backend
(:mod:`morphomove.batch.backends`; default: every core of this machine), each worker loading
the planning kernels once before its first plan; the rows come back in the suite's order, so
the JSON is the same for any ``--jobs`` and backend except the planning times, which are
measured on a busier machine with more workers (use ``--jobs 1`` to compare planning times).
``--resume DIR`` keeps every planned scenario in DIR (:mod:`morphomove.batch.cache`): run again
with the same DIR, only the scenarios not yet there are planned. The JSON carries
``"schema_version": 2`` (:mod:`morphomove.versioning`).

``--flight NAME`` (a sampling-based ``planner.flight``: ``rrt-connect``, ``rrtstar``,
``informed-rrtstar``, ``bitstar``) adds a second table: on every scenario where the paper's
Algorithm 1 with 3D A* flies, the same planner with its flight legs planned by NAME
(:mod:`morphomove.planning.flight`, the scenario's ``planner.flight_time_s`` and
``flight_seed``), its flight length against the A* plan's after line-of-sight shortcutting
(:func:`~morphomove.planning.shortcut.shortcut_segments`), its planning time and how often it
found a plan (:func:`compare_flight`, :func:`summarise_flight`); ``--json`` has them under
``flight``.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from morphomove import roles
from morphomove.cli import add_batch_options, check_output_paths, non_negative_int
from morphomove.cli.batch_run import add_resume_option, run_batch
from morphomove.cli.options import MAX_RANDOM_WORLDS, random_worlds_count
from morphomove.errors import ScenarioError

if TYPE_CHECKING:
    from morphomove.batch.trial import TrialResult

REEXPORTED = (
    "ObjectiveSummary",
    "FlightSummary",
    "compare_flight",
    "compare_scenario",
    "summarise",
    "summarise_flight",
    "format_table",
    "format_flight_table",
    "suite_sources",
    "scenario_of",
    "build_suite",
)
"""Names that moved to :mod:`morphomove.batch.compare`, still importable from here (lazily)."""


def __getattr__(name: str) -> Any:
    if name in REEXPORTED:
        from morphomove.batch import compare

        return getattr(compare, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


DEFAULT_OBJECTIVES = ("paper", "energy", "time", "distance")


def register(sub: Any) -> None:
    """Add the ``compare`` sub-command."""
    p = sub.add_parser(
        "compare",
        help="compare planning objectives against the paper's planner over a scenario suite",
        description=(
            "Plan the built-in scenarios plus seeded random worlds with each objective and "
            "compare energy, time, length and planning time against the paper's Algorithm 1."
        ),
    )
    p.add_argument(
        "--objectives",
        default=",".join(DEFAULT_OBJECTIVES),
        help="comma-separated objectives (default: paper,energy,time,distance); "
        "paper is always included as the reference",
    )
    p.add_argument(
        "--random",
        type=random_worlds_count,
        default=30,
        metavar="N",
        help=f"random worlds, 0 to {MAX_RANDOM_WORLDS:,} (30)",
    )
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the random worlds (0)")
    p.add_argument("--no-shortcut", action="store_true", help="turn off line-of-sight shortcutting")
    p.add_argument(
        "--flight",
        type=sampled_flight,
        default=None,
        metavar="NAME",
        help="also compare the paper planner's flight legs planned by this OMPL planner "
        "(rrt-connect, rrtstar, informed-rrtstar, bitstar) against its 3D A* legs",
    )
    add_batch_options(p)
    add_resume_option(p)
    p.add_argument("--json", metavar="OUT", default=None, help="write every number as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a comparison figure")
    p.set_defaults(func=run)


def sampled_flight(text: str) -> str:
    """argparse ``type`` of ``--flight``: a sampling-based value of ``planner.flight`` (not
    ``astar``, the reference); else exit 2 naming the option."""
    from morphomove.cli.plan import flight_planner

    name = flight_planner(text)
    if not roles.FLIGHT_PLANNERS.get(name).sampled:
        raise argparse.ArgumentTypeError(
            "astar is the reference of the flight comparison; choose a sampling-based planner "
            "(rrt-connect, rrtstar, informed-rrtstar, bitstar)"
        )
    return name


def parse_objectives(text: str) -> list[str]:
    """``"energy,time"`` -> ``["paper", "energy", "time"]`` (paper first, always)."""
    from morphomove import roles

    known = roles.PLANNERS.names()
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ScenarioError(
            f"no objective given in {text!r}; list some of {', '.join(known)}",
            "--objectives",
        )
    for n in names:
        if n not in known:
            raise ScenarioError(roles.PLANNERS.unknown(n), "--objectives")
    return ["paper"] + [n for n in dict.fromkeys(names) if n != "paper"]


def _row_line(row: dict[str, Any], objectives: list[str]) -> str:
    """The progress line of one scenario: the paper's energy, the others' ratios to it."""
    parts = []
    ref = row["results"]["paper"]
    for obj in objectives:
        r = row["results"][obj]
        if r["status"] != "ok":
            parts.append(f"{obj} no path")
        elif obj == "paper" or ref["status"] != "ok":
            parts.append(f"{obj} {r['energy_j'] / 1e3:.1f} kJ")
        else:
            parts.append(f"{obj} {r['energy_j'] / ref['energy_j']:.3f}")
    return ", ".join(parts)


def _failed(results: list[TrialResult]) -> None:
    """Raise the first failed trial's error (a plan that did not validate)."""
    from morphomove.batch.trial import TrialFailedError

    for result in results:
        if not result.ok:
            raise TrialFailedError(result)


def _flight_comparison(args: argparse.Namespace, sources: list[str], shortcut: bool) -> Any:
    """``--flight``: the flight comparison's rows and summary, printed; its JSON section."""
    from morphomove.batch.compare import compare_specs, format_flight_table, summarise_flight

    specs = compare_specs(sources, [], shortcut, args.flight)
    results = run_batch(args, specs, "compare --flight", lambda i, r: None)
    _failed(results)
    flight_rows = [r.run for r in results if r.run is not None]
    fs = summarise_flight(flight_rows, args.flight)
    print(format_flight_table(fs))
    return {"summary": fs.to_json(), "scenarios": flight_rows}


def run(args: argparse.Namespace) -> int:
    """Run the comparison; print the table; write JSON / figure."""
    from morphomove.batch.compare import compare_specs, format_table, suite_sources, summarise
    from morphomove.io import write_json
    from morphomove.progress import notice_first_compile
    from morphomove.versioning import versioned

    check_output_paths({"--plot": args.plot, "--json": args.json})
    objectives = parse_objectives(args.objectives)
    flight = getattr(args, "flight", None)
    if flight is not None:
        from morphomove.planning.flight.space import require_ompl

        require_ompl()  # before any work
    sources = suite_sources(args.random, args.seed)
    shortcut = not args.no_shortcut
    notice_first_compile()
    n = len(sources)

    def line(i: int, result: TrialResult) -> str:
        if not result.ok:
            return f"[{i + 1}/{n}] {result.spec.scenario}: failed ({result.message})"
        row = result.run
        return f"[{i + 1}/{n}] {row['name']}: {_row_line(row, objectives)}"

    results = run_batch(args, compare_specs(sources, objectives, shortcut), "compare", line)
    _failed(results)
    rows = [r.run for r in results]
    summary = summarise(rows, objectives)
    print(format_table(summary, len(rows)))
    payload: dict[str, Any] = {
        "status": "ok",
        "objectives": objectives,
        "shortcut": shortcut,
        "seed": args.seed,
        "n_scenarios": len(rows),
        "summary": [s.to_json() for s in summary],
        "scenarios": rows,
    }
    if flight is not None:
        payload["flight"] = _flight_comparison(args, sources, shortcut)
    payload = versioned(payload)
    if args.plot:
        from morphomove.viz.compare_plot import save_compare_plot

        save_compare_plot(payload, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, payload)
        print(f"wrote {args.json}")
    return 0
