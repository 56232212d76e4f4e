"""Regenerate the tables of the documentation's results pages from real runs.

The results pages (``docs/results/*.md``) hold prose written by hand and tables written by this
script, each table between two markers::

    <!-- generated: missions-kinematic -->
    (a blank line, the table, a blank line)
    <!-- end generated -->

Only what lies between the markers is rewritten, so the prose around a table stays as it is
and no number in a generated table drifts from the code. The runs go through the installed
command line (:func:`morphomove.cli.main`, in this process, so numba's kernels load once) with
fixed seeds; wall-clock times are machine-dependent and are kept out of the generated tables
(benchmark tables, which are timings by nature, carry the machine they were measured on).

Regions and where they come from:

``options-COMMAND`` (``docs/guide/cli.md``)
    every option of ``morphomove COMMAND`` and its help text, from the argument parser itself
    (:func:`morphomove.cli.build_parser`).

``paper-table-kinematic``, ``paper-seeds-kinematic``, ``table3-figures-kinematic``,
``table3-compare-kinematic`` (``docs/results/paper.md``)
    ``morphomove experiment paper-table --sim kinematic --seeds 10 --json``; the true-state
    figures with their 95 % intervals and the comparison with the paper and the real robot
    come from :mod:`results_table3`.
``missions-kinematic`` (``docs/results/missions.md``)
    ``morphomove mission NAME --sim kinematic --json`` for every built-in scenario.
``paper-table-twin``, ``missions-twin`` (only with ``--twin``: MuJoCo runs, 3-5 s each)
    the same on the twin (``paper-table`` with 20 seeds).
``error-budget-twin``, ``mpc-cost-twin``, ``ablation-twin`` (``docs/results/twin.md``, with
    ``--twin``)
    Table III by hardware level and sensor, the MPC's two stage costs, and the open-loop drift
    of each imperfection alone (``experiment ablation --seeds 5``).
``decomposition-twin``, ``decomposition-closure-twin`` (``docs/results/decomposition.md``,
    with ``--twin``)
    ``experiment decomposition --seeds 20``: the full factorial over the imperfection groups
    and its variance decomposition (:mod:`results_table3`).
``flight-tuning`` (``docs/results/flight.md``, always: no run)
    the flight controllers' tuning (``tools/tune_flight.py``) from its stored document
    ``docs/results/flight-tuning.json``: candidates, the choice, its objective.
``flight-twin``, ``flight-ratio-twin`` (``docs/results/flight.md``, only with ``--flight``)
    ``morphomove experiment flight-table --sim twin --seeds 20 --json`` (reporting seeds 0-19,
    disjoint from the tuning seeds): every flight experiment with every registered flight
    controller, the 3D RMSE, the cruise's xy and z RMS, the take-off's RMS and overshoot, the
    landing's RMS and the touchdown error, the reach's RMSE (mean ± std over the seeds), the
    largest tilt, rotor commands outside their limits and crashes (summed over the seeds); and
    the MPC/cascaded ratio of each column's mean.
``bench-NAME`` (``docs/results/benchmarks.md``, only with ``--bench``)
    the ``benchmarks/bench_NAME.py --json FILE`` contract, ``{"machine", "rows": [{"case",
    "ours_s", "peer", "peer_s", "ratio"}, ...]}``; the region's name comes from the file name
    (``bench_gait.json`` -> ``bench-gait``).

Usage::

    python tools/make_results.py                   # kinematic tables (a few seconds)
    python tools/make_results.py --twin            # and the twin's (about 30 min more)
    python tools/make_results.py --flight          # the flight experiments' table (~10 min)
    python tools/make_results.py --bench bench_gait.json bench_mpc.json
    python tools/make_results.py --check [--twin]  # exit 1 if a page would change

Regions that a run does not regenerate (the twin's without ``--twin``, the flight table's
without ``--flight``, the benchmarks' without ``--bench``) are left alone and not checked.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import functools
import io
import json
import math
import re
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from morphomove.cli import build_parser
from morphomove.cli import main as morphomove_main
from morphomove.world.scenario import builtin_names

sys.path.insert(0, str(Path(__file__).resolve().parent))  # its sibling, also when loaded by path
from results_table3 import (
    DECOMPOSITION_PAGE,
    decomposition_regions,
    table3_regions,
)

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"
PAPER_PAGE = RESULTS / "paper.md"
MISSIONS_PAGE = RESULTS / "missions.md"
BENCH_PAGE = RESULTS / "benchmarks.md"
CLI_PAGE = ROOT / "docs" / "guide" / "cli.md"
TWIN_PAGE = RESULTS / "twin.md"
FLIGHT_PAGE = RESULTS / "flight.md"

KINEMATIC_SEEDS = 10
TWIN_SEEDS = 20
ABLATION_SEEDS = 5
DECOMPOSITION_SEEDS = 20
DECOMPOSITION_ARGV = [
    "experiment", "decomposition", "--sim", "twin", "--seeds", str(DECOMPOSITION_SEEDS), "--jobs",
    "1",
]  # fmt: skip
FLIGHT_SEEDS = 20
"""Reporting seeds 0-19 of the flight table (the controllers were tuned on 1000-1019)."""

FLIGHT_TUNING = RESULTS / "flight-tuning.json"
"""The tuning procedure's stored document (``tools/tune_flight.py``)."""

_REGION = re.compile(
    r"(<!-- generated: (?P<name>[a-z0-9-]+) -->\n)(?P<body>.*?)(<!-- end generated -->)",
    re.DOTALL,
)


def run_json(argv: list[str]) -> tuple[int, dict[str, Any]]:
    """Run ``morphomove ARGV --json TMP`` in this process; return its exit code and the JSON.

    The command's own progress and summary lines are swallowed (they hold wall times). A
    command line already run in this process is not run again (the twin's tables share runs).
    """
    key = tuple(argv)
    if key not in _RUNS:
        _RUNS[key] = _run_json(argv)
    return _RUNS[key]


_RUNS: dict[tuple[str, ...], tuple[int, dict[str, Any]]] = {}


def _run_json(argv: list[str]) -> tuple[int, dict[str, Any]]:
    """:func:`run_json` without the memo."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.json"
        sink = io.StringIO()
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            code = morphomove_main([*argv, "--json", str(out)])
        if not out.exists():
            raise SystemExit(
                f"morphomove {' '.join(argv)} wrote no JSON (exit {code}):\n{sink.getvalue()}"
            )
        return code, json.loads(out.read_text())


def _cm(metres: float) -> str:
    return f"{100.0 * metres:.2f} cm"


def _signed_cm(metres: float) -> str:
    return f"{100.0 * metres:+.2f} cm"


def _mean_std_cm(stats: dict[str, float]) -> str:
    return f"{100.0 * stats['mean']:.2f} ± {100.0 * stats['std']:.2f} cm"


def paper_table(sim: str, seeds: int) -> dict[str, str]:
    """Table III (mean ± std over the seeds) and the per-seed results of one plant."""
    _, d = run_json(_table_argv(sim, seeds, "default", "mocap", "cycle_end"))
    paper, ours = d["paper"], d["ours"]
    lines = [
        f"Straight line 0 -> 3.6 m, {sim} plant, seeds {d['seeds'][0]}-{d['seeds'][-1]} "
        "(mean ± std; cross-track errors at the gait-cycle ends).",
        "",
        "| | paper RMSE | ours RMSE | paper max | ours max |",
        "|---|---|---|---|---|",
    ]
    for label, key in (("Without MPC", "open-loop"), ("With MPC", "mpc")):
        lines.append(
            f"| {label} | {_cm(paper[key]['rmse_m'])} | {_mean_std_cm(ours[key]['rmse_m'])} "
            f"| {_cm(paper[key]['max_error_m'])} | {_mean_std_cm(ours[key]['max_error_m'])} |"
        )
    pi, oi = paper["improvement_percent"], d["improvement_percent"]
    lines.append(
        f"| Percentage improvement with MPC | {pi['rmse']:.2f} % | {oi['rmse']:.2f} % "
        f"| {pi['max_error']:.2f} % | {oi['max_error']:.2f} % |"
    )
    runs: dict[tuple[int, str], dict[str, Any]] = {
        (r["seed"], r["controller"]): r for r in d["per_seed"]
    }
    per_seed = [
        "| seed | MPC RMSE | MPC max | MPC end along the path | open-loop RMSE | open-loop max "
        "| open-loop end along the path | open-loop goal distance | open-loop status |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for seed in d["seeds"]:
        m, o = runs[(seed, "mpc")], runs[(seed, "open-loop")]
        per_seed.append(
            f"| {seed} | {_cm(m['rmse_m'])} | {_cm(m['max_error_m'])} "
            f"| {_signed_cm(m['along_track_final_m'])} | {_cm(o['rmse_m'])} "
            f"| {_cm(o['max_error_m'])} | {_signed_cm(o['along_track_final_m'])} "
            f"| {_cm(o['goal_distance_m'])} | {o['status']} |"
        )
    return {
        f"paper-table-{sim}": "\n".join(lines),
        f"paper-seeds-{sim}": "\n".join(per_seed),
        **table3_regions(sim, d),
    }


ERROR_BUDGET_ROWS: tuple[tuple[str, str, str, int], ...] = (
    ("idealised twin", "none", "ideal", 5),
    ("imperfections, true pose", "default", "ideal", 20),
    ("imperfections, motion capture (the defaults)", "default", "mocap", 20),
    ("imperfections, on-board sensing", "default", "onboard", 20),
    ("rough hardware, motion capture", "rough", "mocap", 10),
)
"""Rows of the twin's Table III by hardware and sensing: label, ``--disturbance``, ``--sensor``
and the number of seeds (the idealised twin is deterministic up to its initial pose, so five)."""


SERIAL = ("--jobs", "1")
"""The tables' batches run in their own process: :func:`prefetch` already runs the commands
side by side, one per core, and the output is the same for any ``--jobs``."""


def _table_argv(sim: str, seeds: int, disturbance: str, sensor: str, penalise: str) -> list[str]:
    """``experiment paper-table`` with every option that picks the row spelled out (the same
    command line is run once: :func:`run_json`)."""
    return [
        "experiment",
        "paper-table",
        "--sim",
        sim,
        "--seeds",
        str(seeds),
        "--disturbance",
        disturbance,
        "--sensor",
        sensor,
        "--penalise",
        penalise,
        *SERIAL,
    ]


def twin_argvs(sim: str = "twin") -> list[list[str]]:
    """Every command line the twin's tables run, for :func:`prefetch`."""
    argvs = [_table_argv(sim, TWIN_SEEDS, "default", "mocap", "cycle_end")]
    argvs += [_table_argv(sim, k, d, s, "cycle_end") for _, d, s, k in ERROR_BUDGET_ROWS]
    argvs.append(_table_argv(sim, TWIN_SEEDS, "default", "mocap", "all"))
    argvs.append(["experiment", "ablation", "--sim", sim, "--seeds", str(ABLATION_SEEDS), *SERIAL])
    argvs.append(DECOMPOSITION_ARGV)
    argvs += [["mission", name, "--sim", sim, "--seed", "0"] for name in builtin_names()]
    return argvs


def prefetch(argvs: Sequence[list[str]], jobs: int) -> None:
    """Run the ``argvs`` not yet run in ``jobs`` worker processes (each its own ``morphomove``)
    so that the tables reading them later find them in the memo of :func:`run_json`."""
    todo = [a for a in dict.fromkeys(map(tuple, argvs)) if a not in _RUNS]
    if jobs <= 1 or len(todo) <= 1:
        return
    todo.sort(key=lambda a: -int(a[a.index("--seeds") + 1]) if "--seeds" in a else 0)
    with concurrent.futures.ProcessPoolExecutor(jobs) as pool:
        for argv, result in zip(todo, pool.map(_run_json, map(list, todo)), strict=True):
            _RUNS[argv] = result


def _stat_cm(stats: dict[str, Any], ctl: str, key: str) -> str:
    return _mean_std_cm(stats[ctl][key])


def error_budget(sim: str, seeds: int) -> dict[str, str]:
    """Table III on one plant by hardware imperfections and pose sensing, and the MPC's cost.

    Every row is ``experiment paper-table --sim SIM --seeds K --disturbance D --sensor S``;
    cross-track errors at the cycle ends (the headline) and over every sample, sideways.
    """
    head = (
        "| hardware and sensing | open-loop RMSE | open-loop max | MPC RMSE | MPC max "
        "| MPC RMSE, every sample | MPC end along the path |"
    )
    rows = [head, "|---|---|---|---|---|---|---|"]
    for label, disturbance, sensor, k in ERROR_BUDGET_ROWS:
        _, d = run_json(_table_argv(sim, k, disturbance, sensor, "cycle_end"))
        o = d["ours"]
        rows.append(
            f"| {label} (`--disturbance {disturbance} --sensor {sensor}`, {k} seeds) "
            f"| {_stat_cm(o, 'open-loop', 'rmse_m')} | {_stat_cm(o, 'open-loop', 'max_error_m')} "
            f"| {_stat_cm(o, 'mpc', 'rmse_m')} | {_stat_cm(o, 'mpc', 'max_error_m')} "
            f"| {_stat_cm(o, 'mpc', 'substep_rmse_m')} "
            f"| {_stat_cm(o, 'mpc', 'along_track_final_m')} |"
        )
    cost = [
        "| MPC stage cost | RMSE, cycle ends | max, cycle ends | RMSE, every sample "
        "| max, every sample |",
        "|---|---|---|---|---|",
    ]
    for label, penalise in (
        ("cycle ends only (default, `penalise: cycle_end`)", "cycle_end"),
        ("every predicted sub-step (the paper's literal cost, `penalise: all`)", "all"),
    ):
        _, d = run_json(_table_argv(sim, seeds, "default", "mocap", penalise))
        o = d["ours"]
        cost.append(
            f"| {label} | {_stat_cm(o, 'mpc', 'rmse_m')} | {_stat_cm(o, 'mpc', 'max_error_m')} "
            f"| {_stat_cm(o, 'mpc', 'substep_rmse_m')} "
            f"| {_stat_cm(o, 'mpc', 'substep_max_error_m')} |"
        )
    return {f"error-budget-{sim}": "\n".join(rows), f"mpc-cost-{sim}": "\n".join(cost)}


def ablation_table(sim: str, seeds: int) -> dict[str, str]:
    """``experiment ablation``: the open-loop drift of each disturbance cause alone."""
    _, d = run_json(["experiment", "ablation", "--sim", sim, "--seeds", str(seeds), *SERIAL])
    rows = [
        "| cause | open-loop RMSE | open-loop max | open-loop end along the path |",
        "|---|---|---|---|",
    ]
    fixed = {"none": "none (the ideal plant)", "all": "all (the `default` level)"}
    causes = sorted(
        (r for r in d["rows"] if r not in fixed),
        key=lambda r: -d["rows"][r]["open-loop"]["rmse_m"]["mean"],
    )
    for row in [*fixed, *causes]:
        o = d["rows"][row]["open-loop"]
        label = fixed.get(row, f"`{row}` alone")
        rows.append(
            f"| {label} | {_mean_std_cm(o['rmse_m'])} | {_mean_std_cm(o['max_error_m'])} "
            f"| {_mean_std_cm(o['along_track_final_m'])} |"
        )
    return {f"ablation-{sim}": "\n".join(rows)}


def missions(sim: str) -> dict[str, str]:
    """Every built-in scenario's mission on one plant, seed 0."""
    lines = [
        "| scenario | status | modes executed | sightings | simulated | walk RMSE "
        "| walk max | goal distance |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in builtin_names():
        _, d = run_json(["mission", name, "--sim", sim, "--seed", "0"])
        simulated_s = d["trajectory"][-1][0]
        methods = ", ".join(r["method"] for r in d["replans"]) or "-"
        lines.append(
            f"| `{name}` | {d['status']} | {', '.join(d['modes_executed'])} | {methods} "
            f"| {simulated_s:.1f} s | {_cm(d['rmse_m'])} | {_cm(d['max_error_m'])} "
            f"| {_cm(d['goal_distance_m'])} |"
        )
    return {f"missions-{sim}": "\n".join(lines)}


FLIGHT_ARGV = ["experiment", "flight-table", "--sim", "twin", "--seeds", str(FLIGHT_SEEDS)]
"""The flight table's command line (every registered flight controller)."""


FLIGHT_COLUMNS = (
    ("rmse_m", "RMSE"),
    ("xy_rmse_m", "xy RMS (cruise)"),
    ("z_rmse_m", "z RMS (cruise)"),
    ("takeoff_rmse_m", "take-off RMS"),
    ("takeoff_overshoot_m", "take-off overshoot"),
    ("landing_rmse_m", "landing RMS"),
    ("touchdown_error_m", "touchdown error"),
    ("reach_rmse_m", "RMSE during the reach"),
)
"""The flight table's metric columns (JSON key, heading), as ``FlightTable.rows`` gives them."""


def flight_table() -> dict[str, str]:
    """``experiment flight-table``: every flight experiment and controller over the seeds, and
    the MPC/cascaded ratio of each column's mean."""
    _, d = run_json(FLIGHT_ARGV)
    return flight_tables(d)


def flight_tables(d: dict[str, Any]) -> dict[str, str]:
    """The flight table's regions from its ``--json`` document ``d``."""
    heads = " | ".join(h for _, h in FLIGHT_COLUMNS)
    lines = [
        f"| experiment | controller | {heads} | max tilt | rotor commands out of limits "
        "| crashes |",
        "|---|---|" + "---|" * (len(FLIGHT_COLUMNS) + 3),
    ]
    for row in d["rows"]:
        cells = " | ".join(
            "-" if row.get(k) is None else _mean_std_cm(row[k]) for k, _ in FLIGHT_COLUMNS
        )
        lines.append(
            f"| `{row['experiment']}` | {row['controller']} | {cells} "
            f"| {math.degrees(row['max_tilt_rad']):.1f} deg | {row['rotor_out_of_limits']} "
            f"| {row['crashes']} |"
        )
    ratio_lines = [f"| experiment | {heads} |", "|---|" + "---|" * len(FLIGHT_COLUMNS)]
    for ratio in d.get("ratios", []):
        cells = " | ".join(
            "-" if ratio.get(k) is None else f"{ratio[k]:.2f}" for k, _ in FLIGHT_COLUMNS
        )
        ratio_lines.append(f"| `{ratio['experiment']}` | {cells} |")
    return {"flight-twin": "\n".join(lines), "flight-ratio-twin": "\n".join(ratio_lines)}


def flight_tuning() -> dict[str, str]:
    """The tuning procedure's choice per controller, from its stored document (no run)."""
    doc = json.loads(FLIGHT_TUNING.read_text())
    lines = [
        "| controller | candidates | chosen (rounded to 3 digits) | objective on seeds "
        f"{doc['tuning_seeds'][0]}-{doc['tuning_seeds'][-1]} | the previous defaults' objective |",
        "|---|---|---|---|---|",
    ]
    for name, entry in doc["controllers"].items():
        cands, chosen = entry["candidates"], entry["chosen"]
        params = ", ".join(f"{k} {v:g}" for k, v in chosen["parameters"].items())
        screen = [c for c in cands if c["stage"] != "final"]
        first = screen[0]
        lines.append(
            f"| {name} | {len(screen)} | {params} | {_cm(chosen['objective_m'])} "
            f"| {_cm(first['objective_m'])} (screen: seed {_seed_span(first['seeds'])}) |"
        )
    return {"flight-tuning": "\n".join(lines)}


def _seed_span(seeds: Sequence[int]) -> str:
    return f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])


def _option_cell(action: argparse.Action) -> str:
    if not action.option_strings:
        return f"`{action.metavar or action.dest.upper()}`"
    names = ", ".join(action.option_strings)
    if action.nargs == 0:
        return f"`{names}`"
    metavar = action.metavar or (
        "{" + ",".join(map(str, action.choices)) + "}" if action.choices else action.dest.upper()
    )
    return f"`{names} {metavar}`"


def cli_options() -> dict[str, str]:
    """One table per sub-command: every option and its help text, from the parser itself (a
    group of sub-commands, ``ros2``, one per member: ``options-ros2-robot``)."""
    return _option_tables(build_parser(), "options-")


def _option_tables(parser: argparse.ArgumentParser, prefix: str) -> dict[str, str]:
    (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    tables = {}
    for name, command in sub.choices.items():
        if any(isinstance(a, argparse._SubParsersAction) for a in command._actions):
            tables.update(_option_tables(command, f"{prefix}{name}-"))
            continue
        lines = ["| option | meaning |", "|---|---|"]
        for action in command._actions:
            if isinstance(action, argparse._HelpAction) or action.help == argparse.SUPPRESS:
                continue
            text = (action.help or "") % {"default": action.default, "prog": command.prog}
            escaped = text.replace("|", "\\|")
            lines.append(f"| {_option_cell(action)} | {escaped} |")
        tables[f"{prefix}{name}"] = "\n".join(lines) if len(lines) > 2 else "No options."
    return tables


def _significant(value: float) -> str:
    return f"{value:.3g}"


def bench_table(path: Path) -> dict[str, str]:
    """One benchmark JSON file as a table; the region is named after the file."""
    d = json.loads(path.read_text())
    name = "bench-" + path.stem.removeprefix("bench_").replace("_", "-")
    rows = d["rows"]
    if rows and all(r["peer"] == "real-time" for r in rows):
        lines = [
            "| case | wall [s] | simulated [s] | ratio | times real time |",
            "|---|---|---|---|---|",
        ]
        for r in rows:
            lines.append(
                f"| `{r['case']}` | {_significant(r['ours_s'])} | {_significant(r['peer_s'])} "
                f"| {r['ratio']:.2g} | {1.0 / r['ratio']:.0f} |"
            )
    else:
        # a row's extras beyond the contract (a batch's efficiency, a cluster's start-up)
        known = {"case", "ours_s", "peer", "peer_s", "ratio"}
        extras = [k for k in dict.fromkeys(k for r in rows for k in r) if k not in known]
        lines = [
            "| case | ours [s] | peer | peer [s] | ratio |" + "".join(f" {k} |" for k in extras),
            "|---|---|---|---|---|" + "---|" * len(extras),
        ]
        for r in rows:
            more = "".join(
                f" {_significant(r[k]) if isinstance(r.get(k), int | float) else r.get(k, '-')} |"
                for k in extras
            )
            lines.append(
                f"| {r['case']} | {_significant(r['ours_s'])} | {r['peer']} "
                f"| {_significant(r['peer_s'])} | {_significant(r['ratio'])} |" + more
            )
    lines += ["", f"Measured on: {d['machine']} (timings are machine-dependent)."]
    return {name: "\n".join(lines)}


def fill(text: str, tables: dict[str, str]) -> tuple[str, set[str]]:
    """``text`` with the regions named in ``tables`` rewritten, and the names found."""
    found: set[str] = set()

    def replace(match: re.Match[str]) -> str:
        name = match.group("name")
        if name not in tables:
            return match.group(0)
        found.add(name)
        return f"{match.group(1)}\n{tables[name]}\n\n{match.group(4)}"

    return _REGION.sub(replace, text), found


def generate(twin: bool, bench: Sequence[Path], flight: bool = False) -> dict[Path, dict[str, str]]:
    """The tables to write, per page."""
    jobs: list[tuple[Path, Callable[[], dict[str, str]]]] = [
        (CLI_PAGE, cli_options),
        (PAPER_PAGE, lambda: paper_table("kinematic", KINEMATIC_SEEDS)),
        (MISSIONS_PAGE, lambda: missions("kinematic")),
        (FLIGHT_PAGE, flight_tuning),
    ]
    if twin:
        jobs += [
            (PAPER_PAGE, lambda: paper_table("twin", TWIN_SEEDS)),
            (MISSIONS_PAGE, lambda: missions("twin")),
            (TWIN_PAGE, lambda: error_budget("twin", TWIN_SEEDS)),
            (TWIN_PAGE, lambda: ablation_table("twin", ABLATION_SEEDS)),
            (DECOMPOSITION_PAGE, lambda: decomposition_regions(run_json(DECOMPOSITION_ARGV)[1])),
        ]
    if flight:
        jobs.append((FLIGHT_PAGE, flight_table))
    jobs += [(BENCH_PAGE, functools.partial(bench_table, p)) for p in bench]
    pages: dict[Path, dict[str, str]] = {}
    for page, job in jobs:
        pages.setdefault(page, {}).update(job())
    return pages


def main(argv: Sequence[str] | None = None) -> int:
    """Regenerate (or, with ``--check``, verify) the generated regions; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--twin", action="store_true", help="also run the MuJoCo twin's tables")
    parser.add_argument(
        "--flight", action="store_true", help="also run the flight experiments' table (twin)"
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="run the twin's commands in this many processes first (default 1: one by one)",
    )
    parser.add_argument(
        "--bench",
        nargs="+",
        type=Path,
        default=[],
        metavar="FILE",
        help="benchmark JSON files (benchmarks/bench_NAME.py --json FILE)",
    )
    parser.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if a page would change"
    )
    args = parser.parse_args(argv)
    stale: list[str] = []
    if args.twin or args.flight:
        prefetch(
            (twin_argvs() if args.twin else []) + ([FLIGHT_ARGV] if args.flight else []), args.jobs
        )
    for page, tables in generate(args.twin, args.bench, args.flight).items():
        old = page.read_text()
        new, found = fill(old, tables)
        missing = sorted(set(tables) - found)
        if missing:
            print(f"{page.relative_to(ROOT)}: no region {', '.join(missing)}", file=sys.stderr)
            return 2
        if new == old:
            print(f"{page.relative_to(ROOT)}: up to date ({', '.join(sorted(tables))})")
        elif args.check:
            stale.append(str(page.relative_to(ROOT)))
            print(f"{page.relative_to(ROOT)}: would change", file=sys.stderr)
        else:
            page.write_text(new)
            print(f"{page.relative_to(ROOT)}: rewrote {', '.join(sorted(tables))}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
