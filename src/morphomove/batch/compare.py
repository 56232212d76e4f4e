"""``compare`` trials: one scenario of ``morphomove compare`` planned with every objective
(:func:`compare_scenario`), or Algorithm 1's flights by a sampling-based planner against its 3D
A* flights (:func:`compare_flight`), and the suite's summaries (:func:`summarise`,
:func:`summarise_flight`).

A trial's spec names its scenario by source (:func:`suite_sources`: a built-in name, or
``random-suite:SEED:COUNT:INDEX`` for world INDEX of
:func:`~morphomove.world.random_worlds.random_suite`) and carries the objectives (or the
flight planner) and the shortcut setting as :attr:`~morphomove.batch.trial.TrialSpec.options`;
its row (the JSON of one scenario) comes
back as the result's ``run``. The planning kernels are loaded once per worker before the first
plan (:func:`~morphomove.batch.plan.warm_up_planners`), so that no planning time includes the
loading.
"""

from __future__ import annotations

import functools
import statistics
from dataclasses import dataclass, replace
from typing import Any

from morphomove.batch.limits import MAX_RANDOM_WORLDS, check_count
from morphomove.batch.plan import warm_up_planners
from morphomove.batch.trial import Outcome, TrialResult, TrialSpec, guarded
from morphomove.errors import NoPathError
from morphomove.planning.base import plan
from morphomove.planning.shortcut import shortcut_segments
from morphomove.planning.validate import validate_plan
from morphomove.world.random_worlds import random_suite
from morphomove.world.scenario import builtin_names, load_scenario, parse_scenario

RANDOM_SOURCE = "random-suite:"
"""Prefix of a random world's source: ``random-suite:SEED:COUNT:INDEX``."""


def compare_specs(
    sources: list[str], objectives: list[str], shortcut: bool, flight: str | None = None
) -> list[TrialSpec]:
    """The ``compare`` trials of the suite ``sources``: each planned with ``objectives``, or
    (``flight``) Algorithm 1 with its flights planned by ``flight``."""
    what = ("flight", flight) if flight is not None else ("objectives", tuple(objectives))
    return [
        TrialSpec(
            "compare",
            controller="",
            sim="",
            experiment="",
            scenario=source,
            options=(what, ("shortcut", shortcut)),
            keep_run=True,
        )
        for source in sources
    ]


def run_compare_trial(spec: TrialSpec) -> TrialResult:
    """Run one ``compare`` trial (a failure is the result,
    :func:`~morphomove.batch.trial.guarded`)."""
    return guarded(spec, _compare)


def _compare(spec: TrialSpec) -> Outcome:
    if spec.scenario is None:
        raise ValueError("a compare trial needs a scenario")
    warm_up_planners()
    options = dict(spec.options)
    scenario = scenario_of(spec.scenario, bool(options.get("shortcut", True)))
    if "flight" in options:
        flown = compare_flight(scenario, str(options["flight"]))
        return ("ok" if flown is not None else "not_flown"), {}, flown
    row = compare_scenario(scenario, list(options["objectives"]))
    return "ok", {}, row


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


def suite_sources(n_random: int, seed: int) -> list[str]:
    """The suite as sources: the built-in scenarios' names, then ``n_random`` random worlds
    (:func:`~morphomove.world.random_worlds.random_suite` of ``seed``, by
    :data:`RANDOM_SOURCE`); ``n_random`` at most
    :data:`~morphomove.batch.limits.MAX_RANDOM_WORLDS` (else a ScenarioError naming it)."""
    check_count(n_random, 0, MAX_RANDOM_WORLDS, "n_random")
    randoms = [f"{RANDOM_SOURCE}{seed}:{n_random}:{i}" for i in range(n_random)]
    return [*builtin_names(), *randoms]


@functools.lru_cache(maxsize=8)
def _random_suite(seed: int, count: int) -> tuple[dict[str, Any], ...]:
    """The random worlds of ``(count, seed)``, drawn once per worker."""
    return tuple(random_suite(count, seed))


def scenario_of(source: str | dict[str, Any], shortcut: bool) -> Any:
    """The :class:`Scenario` of a :func:`suite_sources` entry or a scenario mapping
    (``shortcut`` False: without line-of-sight shortcutting)."""
    if isinstance(source, str) and source.startswith(RANDOM_SOURCE):
        seed, count, index = (int(v) for v in source[len(RANDOM_SOURCE) :].split(":"))
        source = _random_suite(seed, count)[index]
    if isinstance(source, str):
        scenario = load_scenario(source)
    else:
        scenario = parse_scenario(source, str(source["name"]))
    return scenario if shortcut else scenario.replace(shortcut=False)


def build_suite(n_random: int, seed: int, shortcut: bool) -> list[Any]:
    """The built-in scenarios plus ``n_random`` random worlds, as :class:`Scenario` s."""
    return [scenario_of(s, shortcut) for s in suite_sources(n_random, seed)]


def compare_scenario(scenario: Any, objectives: list[str]) -> dict[str, Any]:
    """Plan one scenario with every objective; ``{"name", "results": {objective: {...}}}``."""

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
