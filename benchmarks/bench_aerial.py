"""Sampling-based flight legs (OMPL) against Algorithm 1's voxel 3D A*, and worlds too large
for a voxel grid.

Cases (ours: Algorithm 1 with ``planner.flight`` an OMPL planner; peer: ``flight: astar``, the
voxel-grid 3D A*, in the same process on the same scenario):

* ``fly-<planner>``: over the compare suite (the built-in scenarios plus the seeded random
  worlds of ``morphomove compare``) where 3D A* flies, every world planned with OMPL seeds
  1..S at a 0.5 s budget per leg. Reported: success (plans / tries), the median over worlds of
  the median flight length over seeds against the flight length of the A* plan after
  line-of-sight shortcutting (:func:`morphomove.planning.shortcut.shortcut_segments`), and the
  median planning times (``ours_s``, ``peer_s``), how many plans came out the same when
  planned again with the same seed, and how many had a leg stopped by the time budget rather
  than by its iteration count. Targets: success on every world where A* flies; median length
  within 5 % of the shortcut A* legs.
* ``site-100m-0.25m``: a 100 x 100 x 20 m site with 240 boxes (:func:`random_site`, seed 0) at
  0.25 m, where the voxel grid still fits (400 x 400 x 80 = 12.8 M cells): OMPL (RRT-Connect)
  vs 3D A*, side by side.
* ``site-100m-0.05m``: the same site at 0.05 m (1.6 G voxels: no grid), planned with RRT-Connect
  on the ground layer alone (``plan_gridless``); the peer column is the voxel A* at 0.25 m, the
  finest scale it fits. Target: a complete walk-fly-walk plan in <= 2 s, peak resident memory
  of a process that only plans it (``ru_maxrss``, measured in a subprocess) under 1 GiB.

Every plan is checked by ``validate_plan`` (exactly against the boxes for the OMPL ones).
Usage: ``python benchmarks/bench_aerial.py [--json OUT] [--quick]``.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

from common import Row, machine
from morphomove import roles
from morphomove.cli.compare import build_suite
from morphomove.errors import NoPathError
from morphomove.io import write_json
from morphomove.planning.algorithm1 import plan_bimodal_grid, plan_gridless
from morphomove.planning.base import plan
from morphomove.planning.flight.planners import FlightSettings
from morphomove.planning.shortcut import shortcut_segments
from morphomove.planning.validate import validate_plan
from morphomove.world.scenario import parse_scenario
from morphomove.world.sites import random_site
from morphomove.world.spatial import BoxIndex

PLANNERS = tuple(n for n in roles.FLIGHT_PLANNERS.names() if FlightSettings(n).sampled)
"""The sampling-based flight planners registered (every one but the grid's ``astar``)."""
BUDGET_S = 0.5


def _fly_length(segments: Any) -> float:
    return float(sum(s.length_m for s in segments if s.mode.value == "fly"))


def _suite(quick: bool) -> list[Any]:
    """The compare suite's worlds where Algorithm 1 (3D A*) flies, with the paper objective."""
    suite = [s.replace(objective="paper") for s in build_suite(4 if quick else 30, 0, True)]
    return [s for s in suite if "fly" in plan_bimodal_grid(s.grid, s.start, s.goal).modes]


def flight_rows(quick: bool) -> tuple[list[Row], list[dict[str, Any]]]:
    """The ``fly-<planner>`` rows and their per-world details."""
    worlds = _suite(quick)
    seeds = range(1, 2 if quick else 4)
    planners = ("rrt-connect", "bitstar") if quick else PLANNERS
    peer: dict[str, tuple[float, float]] = {}
    for sc in worlds:
        t0 = time.perf_counter()
        p = plan_bimodal_grid(sc.grid, sc.start, sc.goal)
        dt = time.perf_counter() - t0
        peer[sc.name] = (_fly_length(shortcut_segments(p.segments, sc.grid)), dt)
    rows, details = [], []
    for name in planners:
        ratios, times, ok, tries, same, timed_out = [], [], 0, 0, 0, 0
        for sc in worlds:
            lengths = []
            for seed in seeds:
                tries += 1
                s2 = sc.replace(flight=name, flight_time_s=BUDGET_S, flight_seed=seed)
                try:
                    p = plan(s2)
                except NoPathError:
                    continue
                index = BoxIndex.build(sc.boxes, sc.spec.planner.inflation_m)
                validate_plan(p, sc.grid, sc.start, sc.goal, index=index)
                ok += 1
                lengths.append(_fly_length(p.segments))
                times.append(p.planning_time_s)
                timed_out += bool(p.extras["flight_timed_out"])
                again = plan(s2)  # the same seed: the same plan unless the budget decided
                same += len(again.segments) == len(p.segments) and all(
                    np.array_equal(x.points, y.points)
                    for x, y in zip(again.segments, p.segments, strict=True)
                )
            if lengths:
                ratio = statistics.median(lengths) / peer[sc.name][0]
                ratios.append(ratio)
                details.append({"planner": name, "world": sc.name, "fly_len_ratio": ratio})
        row = Row(
            f"fly-{name}",
            statistics.median(times),
            "astar-voxel",
            statistics.median(t for _, t in peer.values()),
        )
        rows.append(row)
        details.append(
            {
                "case": row.case,
                "worlds": len(worlds),
                "success": f"{ok}/{tries}",
                "same_plan_again": f"{same}/{ok}",
                "timed_out": f"{timed_out}/{ok}",
                "fly_len_ratio_median": statistics.median(ratios),
                "fly_len_ratio_max": max(ratios),
            }
        )
    return rows, details


def _site(resolution_m: float) -> Any:
    return parse_scenario(random_site(np.random.default_rng(0)).to_scenario(resolution_m))


def site_rows() -> tuple[list[Row], list[dict[str, Any]]]:
    """The ``site-100m-*`` rows."""
    coarse = _site(0.25)
    t0 = time.perf_counter()
    a = plan_bimodal_grid(coarse.grid, coarse.start, coarse.goal)
    astar_s = time.perf_counter() - t0
    validate_plan(a, coarse.grid, coarse.start, coarse.goal)
    o = plan(coarse.replace(flight="rrt-connect", flight_time_s=BUDGET_S))
    index = BoxIndex.build(coarse.boxes)
    validate_plan(o, coarse.grid, coarse.start, coarse.goal, index=index)
    site = random_site(np.random.default_rng(0))
    fine, ground, index = plan_gridless(
        site.size_m, 0.05, site.boxes, site.start_m, site.goal_m, FlightSettings("rrt-connect")
    )
    validate_plan(fine, ground, site.start_m, site.goal_m, index=index)
    rss = _child_rss_mib()
    rows = [
        Row("site-100m-0.25m", o.planning_time_s, "astar-voxel-0.25m", astar_s),
        Row("site-100m-0.05m", fine.planning_time_s, "astar-voxel-0.25m", astar_s),
    ]
    details = [
        {
            "case": "site-100m-0.25m",
            "boxes": len(site.boxes),
            "voxels": int(np.prod(coarse.grid.shape)),
            "modes_ours": o.modes,
            "modes_peer": a.modes,
            "length_ours_m": o.length_m,
            "length_peer_m": a.length_m,
        },
        {
            "case": "site-100m-0.05m",
            "boxes": len(site.boxes),
            "ground_cells": int(np.prod(ground.shape)),
            "modes": fine.modes,
            "length_m": fine.length_m,
            "flight_time_s": fine.extras["flight_time_s"],
            "peak_rss_mib": rss,
        },
    ]
    return rows, details


def _child_rss_mib() -> float:
    """Peak resident memory of a fresh process that plans the 0.05 m site [MiB]."""
    out = subprocess.run(
        [sys.executable, __file__, "--memory-child"],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    return float(json.loads(out.stdout.strip().splitlines()[-1])["peak_rss_mib"])


def _memory_child() -> None:
    site = random_site(np.random.default_rng(0))
    plan_gridless(
        site.size_m, 0.05, site.boxes, site.start_m, site.goal_m, FlightSettings("rrt-connect")
    )
    print(json.dumps({"peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def main() -> None:
    if "--memory-child" in sys.argv:
        _memory_child()
        return
    import argparse

    p = argparse.ArgumentParser(description="OMPL flights vs voxel 3D A*")
    p.add_argument("--json", metavar="OUT")
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    rows, details = flight_rows(args.quick)
    more, more_details = site_rows()
    rows += more
    details += more_details
    print(f"machine: {machine()}")
    print(f"{'case':<22} {'ours [s]':>12} {'peer':<18} {'peer [s]':>12} {'ratio':>8}")
    for r in rows:
        print(f"{r.case:<22} {r.ours_s:>12.6f} {r.peer:<18} {r.peer_s:>12.6f} {r.ratio:>8.3g}")
    for d in details:
        print(json.dumps(d))
    if args.json:
        write_json(
            args.json,
            {"machine": machine(), "rows": [r.to_json() for r in rows], "details": details},
        )


if __name__ == "__main__":
    main()
