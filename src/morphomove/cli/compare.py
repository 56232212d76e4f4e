"""``morphomove compare [--objectives ...] [--random N] [--seed S] [--flight NAME] [--json OUT]
[--plot OUT.png] [--jobs N] [--backend local|ray|dask] [--address A]``.

Plans a suite of scenarios (the built-ins plus ``N`` seeded random worlds of
:mod:`morphomove.world.random_worlds`) with every objective and compares each plan's energy,
time and length under the model of :mod:`morphomove.planning.costs` against the paper's
Algorithm 1 on the same scenario. Every plan is checked with
:func:`~morphomove.planning.validate.validate_plan`. Progress goes to stderr (a bar with ETA on
a terminal, :mod:`morphomove.progress`; a one-line notice when the planning kernels compile);
the summary table to stdout; ``--json`` holds every number per scenario. Exit codes: 0 done;
2 bad arguments.

The scenarios are planned on ``--jobs`` workers of a backend (:mod:`morphomove.batch.backends`;
default: every core of this machine), each worker loading the planning kernels once before its
first plan; the rows come back in the suite's order, so the JSON is the same for any
``--jobs`` except the planning times, which are measured on a busier machine with more
workers (use ``--jobs 1`` to compare planning times).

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
import statistics
from dataclasses import dataclass, replace
from typing import Any

from morphomove.cli import add_batch_options, check_output_paths, non_negative_int
from morphomove.errors import ScenarioError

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
        "--random", type=non_negative_int, default=30, metavar="N", help="random worlds (30)"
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
    p.add_argument("--json", metavar="OUT", default=None, help="write every number as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a comparison figure")
    p.set_defaults(func=run)


@dataclass(frozen=True)
class ObjectiveSummary:
    """Aggregates of one objective over the suite, relative to the paper's plan.

    Attributes
    ----------
    objective : str
    planned : int
        Scenarios with a plan.
    energy_ratio_median, time_ratio_median, length_ratio_median : float
        Medians of ``value / paper value``.
    energy_better_1pct : int
        Scenarios where the energy is at least 1 % below the paper's.
    energy_worse : int
        Scenarios where the energy is above the paper's (by more than 1e-9 relative).
    planning_time_median_s, planning_time_max_s : float
    """

    objective: str
    planned: int
    energy_ratio_median: float
    time_ratio_median: float
    length_ratio_median: float
    energy_better_1pct: int
    energy_worse: int
    planning_time_median_s: float
    planning_time_max_s: float

    def to_json(self) -> dict[str, Any]:
        """Plain dict (NaN, for an objective that never planned, becomes ``None``)."""
        return {
            k: (None if isinstance(v, float) and v != v else v) for k, v in self.__dict__.items()
        }


def sampled_flight(text: str) -> str:
    """argparse ``type`` of ``--flight``: a sampling-based value of ``planner.flight`` (not
    ``astar``, the reference); else exit 2 naming the option."""
    from morphomove.cli.plan import flight_planner

    name = flight_planner(text)
    if name == "astar":
        raise argparse.ArgumentTypeError(
            "astar is the reference of the flight comparison; choose a sampling-based planner "
            "(rrt-connect, rrtstar, informed-rrtstar, bitstar)"
        )
    return name


@dataclass(frozen=True)
class FlightSummary:
    """A sampling-based flight planner over the suite, against Algorithm 1's 3D A* flights.

    Attributes
    ----------
    flight : str
        The ``planner.flight`` compared.
    worlds : int
        Scenarios where Algorithm 1 with 3D A* flies.
    planned : int
        Those where the sampling-based flights found a plan.
    length_ratio_median, length_ratio_max : float
        Flight length over the shortcut A* plan's flight length.
    planning_time_median_s, astar_planning_time_median_s : float
        Whole plans.
    """

    flight: str
    worlds: int
    planned: int
    length_ratio_median: float
    length_ratio_max: float
    planning_time_median_s: float
    astar_planning_time_median_s: float

    def to_json(self) -> dict[str, Any]:
        """Plain dict (NaN, when nothing planned, becomes ``None``)."""
        return {
            k: (None if isinstance(v, float) and v != v else v) for k, v in self.__dict__.items()
        }


def _fly_length_m(plan: Any) -> float:
    return float(sum(s.length_m for s in plan.segments if s.mode.value == "fly"))


def compare_flight(scenario: Any, flight: str) -> dict[str, Any] | None:
    """Algorithm 1 on ``scenario`` with 3D A* flights and with ``flight``'s; None when the A*
    plan does not fly. ``{"name", "status", "fly_length_m", "astar_fly_length_m",
    "length_ratio", "planning_time_s", "astar_planning_time_s"}`` (the A* flight after
    line-of-sight shortcutting; ``status`` ``"no_path"`` when the sampled flights found none).
    """
    from morphomove.errors import NoPathError
    from morphomove.planning.base import plan
    from morphomove.planning.shortcut import shortcut_segments
    from morphomove.planning.validate import validate_plan

    reference = scenario.replace(objective="paper", flight="astar")
    a = plan(reference)
    if "fly" not in a.modes:
        return None
    a_fly = _fly_length_m(replace(a, segments=shortcut_segments(a.segments, reference.grid)))
    row: dict[str, Any] = {
        "name": scenario.name,
        "astar_fly_length_m": a_fly,
        "astar_planning_time_s": float(a.planning_time_s),
    }
    sampled = reference.replace(flight=flight)
    try:
        p = plan(sampled)
    except NoPathError:
        return {**row, "status": "no_path"}
    validate_plan(p, reference.grid, scenario.start, scenario.goal, index=sampled.index)
    fly = _fly_length_m(p)
    return {
        **row,
        "status": "ok",
        "fly_length_m": fly,
        "length_ratio": fly / a_fly if a_fly > 0 else 1.0,
        "planning_time_s": float(p.planning_time_s),
    }


def summarise_flight(rows: list[dict[str, Any]], flight: str) -> FlightSummary:
    """The :class:`FlightSummary` of :func:`compare_flight`'s rows."""
    ok = [r for r in rows if r["status"] == "ok"]
    nan = float("nan")
    ratios = [r["length_ratio"] for r in ok]
    return FlightSummary(
        flight=flight,
        worlds=len(rows),
        planned=len(ok),
        length_ratio_median=statistics.median(ratios) if ratios else nan,
        length_ratio_max=max(ratios) if ratios else nan,
        planning_time_median_s=statistics.median(r["planning_time_s"] for r in ok) if ok else nan,
        astar_planning_time_median_s=(
            statistics.median(r["astar_planning_time_s"] for r in rows) if rows else nan
        ),
    )


def format_flight_table(s: FlightSummary) -> str:
    """The flight comparison as a fixed-width table."""
    return "\n".join(
        [
            f"{s.worlds} scenarios where Algorithm 1 flies; flight length = {s.flight} / "
            "shortcut 3D A*",
            f"{'flight':<16} {'planned':>7} {'len med':>8} {'len max':>8} "
            f"{'plan med [s]':>13} {'A* med [s]':>11}",
            f"{s.flight:<16} {s.planned:>7d} {s.length_ratio_median:>8.3f} "
            f"{s.length_ratio_max:>8.3f} {s.planning_time_median_s:>13.4f} "
            f"{s.astar_planning_time_median_s:>11.4f}",
        ]
    )


def parse_objectives(text: str) -> list[str]:
    """``"energy,time"`` -> ``["paper", "energy", "time"]`` (paper first, always)."""
    from morphomove.planning.base import planner_names

    known = planner_names()
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ScenarioError(
            f"no objective given in {text!r}; list some of {', '.join(known)}",
            "--objectives",
        )
    for n in names:
        if n not in known:
            raise ScenarioError(
                f"unknown objective {n!r}; available: {', '.join(known)}",
                "--objectives",
            )
    return ["paper"] + [n for n in dict.fromkeys(names) if n != "paper"]


def suite_sources(n_random: int, seed: int) -> list[str | dict[str, Any]]:
    """The suite as picklable sources: the built-in scenarios' names, then the mappings of
    ``n_random`` random worlds (:func:`~morphomove.world.random_worlds.random_suite`)."""
    from morphomove.world.random_worlds import random_suite
    from morphomove.world.scenario import builtin_names

    return [*builtin_names(), *random_suite(n_random, seed)]


def scenario_of(source: str | dict[str, Any], shortcut: bool) -> Any:
    """The :class:`Scenario` of a :func:`suite_sources` entry (``shortcut`` False: without
    line-of-sight shortcutting)."""
    from morphomove.world.scenario import load_scenario, parse_scenario

    if isinstance(source, str):
        scenario = load_scenario(source)
    else:
        scenario = parse_scenario(source, str(source["name"]))
    return scenario if shortcut else scenario.replace(shortcut=False)


def build_suite(n_random: int, seed: int, shortcut: bool) -> list[Any]:
    """The built-in scenarios plus ``n_random`` random worlds, as :class:`Scenario` s."""
    return [scenario_of(s, shortcut) for s in suite_sources(n_random, seed)]


Job = tuple[str | dict[str, Any], list[str], bool]
"""One scenario of the comparison as sent to a worker: its source, the objectives (or, for
the flight comparison, ``[flight]``) and whether to shortcut."""


def compare_job(job: Job) -> dict[str, Any]:
    """:func:`compare_scenario` of one scenario, in whichever process runs it (the planning
    kernels loaded there once first, so that no planning time includes the loading)."""
    from morphomove.batch.plan import warm_up_planners

    warm_up_planners()
    source, objectives, shortcut = job
    return compare_scenario(scenario_of(source, shortcut), objectives)


def compare_flight_job(job: Job) -> dict[str, Any] | None:
    """:func:`compare_flight` of one scenario (as :func:`compare_job`)."""
    from morphomove.batch.plan import warm_up_planners

    warm_up_planners()
    source, (flight,), shortcut = job
    return compare_flight(scenario_of(source, shortcut), flight)


def compare_scenario(scenario: Any, objectives: list[str]) -> dict[str, Any]:
    """Plan one scenario with every objective; ``{"name", "results": {objective: {...}}}``."""
    from morphomove.errors import NoPathError
    from morphomove.planning.base import plan
    from morphomove.planning.validate import validate_plan

    results: dict[str, Any] = {}
    for obj in objectives:
        try:
            p = plan(scenario, obj)
        except NoPathError:
            results[obj] = {"status": "no_path"}
            continue
        validate_plan(p, scenario.grid, scenario.start, scenario.goal)
        results[obj] = {
            "status": "ok",
            "energy_j": float(p.extras["energy_j"]),
            "time_s": float(p.extras["time_s"]),
            "length_m": float(p.length_m),
            "planning_time_s": float(p.planning_time_s),
            "expanded_nodes": int(p.expanded_nodes),
            "modes": p.modes,
        }
    return {"name": scenario.name, "results": results}


def summarise(rows: list[dict[str, Any]], objectives: list[str]) -> list[ObjectiveSummary]:
    """Per-objective aggregates relative to ``paper`` (scenarios where both planned)."""
    out = []
    for obj in objectives:
        er, tr, lr, pt = [], [], [], []
        better = worse = 0
        for row in rows:
            ref, r = row["results"].get("paper", {}), row["results"].get(obj, {})
            if r.get("status") != "ok":
                continue
            pt.append(r["planning_time_s"])
            if ref.get("status") != "ok":
                continue
            e = r["energy_j"] / ref["energy_j"]
            er.append(e)
            tr.append(r["time_s"] / ref["time_s"])
            lr.append(r["length_m"] / ref["length_m"] if ref["length_m"] > 0 else 1.0)
            better += e <= 0.99
            worse += e > 1.0 + 1e-9
        nan = float("nan")
        out.append(
            ObjectiveSummary(
                objective=obj,
                planned=len(pt),
                energy_ratio_median=statistics.median(er) if er else nan,
                time_ratio_median=statistics.median(tr) if tr else nan,
                length_ratio_median=statistics.median(lr) if lr else nan,
                energy_better_1pct=better,
                energy_worse=worse,
                planning_time_median_s=statistics.median(pt) if pt else nan,
                planning_time_max_s=max(pt) if pt else nan,
            )
        )
    return out


def format_table(summary: list[ObjectiveSummary], n: int) -> str:
    """The summary as a fixed-width table (ratios are objective / paper, medians)."""
    lines = [
        f"{n} scenarios; ratios = objective / paper (median); better = energy >= 1 % below paper",
        f"{'objective':<10} {'planned':>7} {'energy':>8} {'time':>8} {'length':>8} "
        f"{'better':>7} {'worse':>6} {'plan med [s]':>13} {'plan max [s]':>13}",
    ]
    for s in summary:
        lines.append(
            f"{s.objective:<10} {s.planned:>7d} {s.energy_ratio_median:>8.3f} "
            f"{s.time_ratio_median:>8.3f} {s.length_ratio_median:>8.3f} "
            f"{s.energy_better_1pct:>7d} {s.energy_worse:>6d} "
            f"{s.planning_time_median_s:>13.4f} {s.planning_time_max_s:>13.4f}"
        )
    return "\n".join(lines)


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


def run(args: argparse.Namespace) -> int:
    """Run the comparison; print the table; write JSON / figure."""
    from morphomove.batch.backends import open_backend
    from morphomove.io import write_json
    from morphomove.progress import ProgressReporter, notice_first_compile

    check_output_paths({"--plot": args.plot, "--json": args.json})
    objectives = parse_objectives(args.objectives)
    flight = getattr(args, "flight", None)
    if flight is not None:
        from morphomove.planning.flight.space import require_ompl

        require_ompl()  # before any work
    sources = suite_sources(args.random, args.seed)
    shortcut = not args.no_shortcut
    notice_first_compile()
    rows = []
    with (
        open_backend(args.backend, args.jobs, args.address) as backend,
        ProgressReporter("compare", total=len(sources)) as bar,
    ):
        jobs = [(s, objectives, shortcut) for s in sources]
        for n, row in enumerate(backend.map(compare_job, jobs), 1):
            rows.append(row)
            bar.step(f"[{n}/{len(sources)}] {row['name']}: {_row_line(row, objectives)}")
    summary = summarise(rows, objectives)
    print(format_table(summary, len(rows)))
    payload: dict[str, Any] = {
        "status": "ok",
        "objectives": objectives,
        "shortcut": not args.no_shortcut,
        "seed": args.seed,
        "n_scenarios": len(rows),
        "summary": [s.to_json() for s in summary],
        "scenarios": rows,
    }
    if flight is not None:
        flight_rows = []
        with (
            open_backend(args.backend, args.jobs, args.address) as backend,
            ProgressReporter("compare --flight", total=len(sources)) as bar,
        ):
            jobs = [(s, [flight], shortcut) for s in sources]
            for flown in backend.map(compare_flight_job, jobs):
                if flown is not None:
                    flight_rows.append(flown)
                bar.advance()
        fs = summarise_flight(flight_rows, flight)
        print(format_flight_table(fs))
        payload["flight"] = {"summary": fs.to_json(), "scenarios": flight_rows}
    if args.plot:
        from morphomove.viz.compare_plot import save_compare_plot

        save_compare_plot(payload, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        write_json(args.json, payload)
        print(f"wrote {args.json}")
    return 0
