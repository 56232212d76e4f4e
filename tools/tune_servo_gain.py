"""Choose the MX-106's Position P Gain for the twin by a stated procedure on the tuning seeds.

The stock Position P Gain of the MX-106 (850, ``KPP = 850 / 128``) leans the twin far over at
full stride. This script picks the gain the ``mx106`` entry runs at
(:attr:`~morphomove.sim.servo.ServoModel.position_p_gain_tuned`) by:

* **Runs**: the paper's Table III experiment on the twin (the 3.6 m straight line, with the
  paper's MPC and open loop), the ``default`` hardware level on the MX-106 at 12 V with the
  gain under test, ``hand`` calibration, motion-capture sensing, the twin as it is (its command
  path included), on the **tuning seeds 1000-1019 only** (the reported figures use seeds
  0-19; no reported seed is looked at here).
* **Grid** (:data:`GAINS`): 850 (stock), 1100, 1400, 1800, 2300, 2900, 3700, 4700, 6000,
  roughly geometric (x1.27 a step), inside the register's 0-16383. (The grid first ended at
  3700; with the servo's damping the back-EMF figure, 3700 fell on a tuning seed, so the grid
  was extended by two steps before any gain was chosen. Where the top of the grid is chosen,
  condition (3) compares it with itself: extend the grid to see whether a stiffer gain tracks
  better.)
* **Rule** (:func:`choose`): the smallest gain of the grid at which (1) no run falls (the
  plant's fall, or a body tilt past :data:`FALL_TILT_DEG`), (2) the largest body tilt of every
  run stays under :data:`MAX_TILT_DEG` (the ``stride`` runs included: the gain carries the
  nominal sub-step, so the followers' bound :meth:`ServoModel.carried_stride_m
  <morphomove.sim.servo.ServoModel.carried_stride_m>` can sit above it), and (3) the MPC's
  mean cycle-end RMSE is within
  :data:`RMSE_TOLERANCE` (10 %) of the stiffest gain's. A gain that meets all three is as
  good as a stiffer one at tracking and stands upright; a smaller gain is kinder to the
  servos (less current for the same error) and closer to the stock setting.

The search walks only what the rule needs (``--full`` walks the whole grid): the stiffest gain
on every seed first (the RMSE bound), then the gains in ascending order, each seed in turn; a
gain is rejected at its first run that falls or tilts past :data:`MAX_TILT_DEG` (its other
seeds are not walked), and the first gain that passes every seed and the RMSE bound is chosen
(the stiffer gains are not walked). The table says which gains were rejected early or not
walked.

Every run is stored as it finishes in :data:`RUNS_JSON` (``--resume`` skips the runs already
there, so an interrupted tuning goes on where it stopped); the summary and the choice go to
:data:`SUMMARY_JSON` and the table to :data:`PAGE` (``docs/results/servo-gain.md``). The runs
are deterministic (seeded twin, no wall-clock input to the decisions).

Usage::

    nice python tools/tune_servo_gain.py --jobs 1
    python tools/tune_servo_gain.py --resume          # go on after an interruption
    python tools/tune_servo_gain.py --gains 850 3700 --seeds 2 --no-write   # a quick look
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"
PAGE = RESULTS / "servo-gain.md"
RUNS_JSON = RESULTS / "servo-gain-runs.json"
SUMMARY_JSON = RESULTS / "servo-gain.json"

GAINS: tuple[int, ...] = (850, 1100, 1400, 1800, 2300, 2900, 3700, 4700, 6000)
"""The Position P Gains tried (register values)."""
TUNING_SEEDS: tuple[int, ...] = tuple(range(1000, 1020))
"""The tuning seeds: disjoint from the reporting seeds 0-19."""
CONTROLLERS: tuple[str, ...] = ("mpc", "open-loop", "stride")
"""The runs of every seed: Table III with the paper's MPC and open loop, and ``stride``: two gait
cycles of sub-steps (+f, -f) a_max from standing at f = :data:`NOMINAL_STRIDE_FRACTION`."""
NOMINAL_STRIDE_FRACTION = 0.67
"""The walk followers' nominal sub-step (the paper's 0.12 m, 0.656 a_max) rounded up to the
grid of ``tools/stride_limit.py``: a gain whose ``stride`` runs stand upright carries it."""
FALL_TILT_DEG = 30.0
"""A run whose body tilted beyond this fell over [deg] (the plant ends a run at 45 deg only;
a twin rolled over its stance diagonal rests on a limb at ~40 deg)."""
MAX_TILT_DEG = 10.0
"""The largest body tilt a chosen gain may show on any run [deg]."""
RMSE_TOLERANCE = 0.10
"""How far above the stiffest gain's MPC mean cycle-end RMSE a chosen gain may be."""


@dataclass(frozen=True)
class Run:
    """One walk: its key, the largest tilt [deg], whether it fell, the cycle-end RMSE and
    every-sample RMSE [m]."""

    gain: int
    seed: int
    controller: str
    tilt_deg: float
    fell: bool
    rmse_m: float
    substep_rmse_m: float

    @property
    def key(self) -> str:
        """The run's key in :data:`RUNS_JSON`."""
        return run_key(self.gain, self.seed, self.controller)


def run_key(gain: int, seed: int, controller: str) -> str:
    """``"gain/seed/controller"``."""
    return f"{gain}/{seed}/{controller}"


def walk(
    gain: int,
    seed: int,
    controller: str,
    servo_changes: dict[str, float] | None = None,
    calibration: str = "hand",
) -> Run:
    """The straight line once on a ``default`` twin on the MX-106 at Position P Gain ``gain``
    (with ``servo_changes`` applied to its model), ``calibration`` zeros, mocap sensing."""
    from morphomove.control.base import make_walk_controller, walk_settings
    from morphomove.mission.experiments import experiment_path
    from morphomove.mission.follower import follow_path
    from morphomove.mission.metrics import tracking_metrics
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.servo import MX106
    from morphomove.sim.twin.imperfections import Imperfections
    from morphomove.sim.twin.plant import TwinPlant
    from morphomove.status import ExitStatus
    from morphomove.world.schema import ControllerSpec

    servo = replace(MX106, position_p_gain_tuned=gain, **(servo_changes or {}))
    imp = Imperfections.level("default", servo, calibration)
    plant = TwinPlant(DEFAULT_PARAMS, seed=seed, imperfections=imp, sensor="mocap", servo=servo)
    if controller == "stride":
        return _stride_run(plant, gain, seed)
    ref = experiment_path("straight-line")
    plant.reset(ref[0], 0.0)
    # bounded by what the servo carries, as every walk follower is (ServoModel.carried_stride_m)
    stride = servo.carried_stride_m(DEFAULT_PARAMS.a_max_m)
    settings = walk_settings(ControllerSpec(), DEFAULT_PARAMS, None, stride)
    walker = make_walk_controller(controller, DEFAULT_PARAMS, settings.mpc)
    log = follow_path(plant, ref, walker, settings)
    tilt = max(math.acos(math.cos(p.roll_rad) * math.cos(p.pitch_rad)) for p in log.poses)
    ends = log.cycle_end_index[1:] if len(log.cycle_end_index) > 1 else log.cycle_end_index
    xy = log.xy
    m = tracking_metrics(xy[ends], xy[1:] if len(xy) > 1 else xy, ref)
    fell = log.status == ExitStatus.FELL or math.degrees(tilt) > FALL_TILT_DEG
    return Run(gain, seed, controller, math.degrees(tilt), fell, m.rmse_m, m.substep_rmse_m)


def _walk_job(job: tuple[int, int, str]) -> Run:
    return walk(*job)


def load_runs(path: Path) -> dict[str, Run]:
    """The runs stored in ``path`` (none when it does not exist)."""
    if not path.exists():
        return {}
    return {k: Run(**v) for k, v in json.loads(path.read_text(encoding="utf-8")).items()}


def save_runs(path: Path, runs: dict[str, Run]) -> None:
    """Store ``runs`` in ``path``, sorted by key (a deterministic file)."""
    data = {k: asdict(runs[k]) for k in sorted(runs)}
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")


def _stride_run(plant: Any, gain: int, seed: int) -> Run:
    """Two gait cycles of (+f, -f) a_max sub-steps from standing on ``plant``
    (:data:`NOMINAL_STRIDE_FRACTION`; :func:`morphomove.sim.twin.stride.stride_run`, as
    ``tools/stride_limit.py`` walks them)."""
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.twin.stride import stride_run

    run = stride_run(plant, NOMINAL_STRIDE_FRACTION * DEFAULT_PARAMS.a_max_m)
    deg = math.degrees(run.tilt_rad)
    return Run(gain, seed, "stride", deg, run.fell or deg > FALL_TILT_DEG, math.nan, math.nan)


def upright(run: Run) -> bool:
    """Whether ``run`` neither fell nor tilted past :data:`MAX_TILT_DEG`."""
    return not run.fell and run.tilt_deg < MAX_TILT_DEG


def search(
    gains: Sequence[int], seeds: Sequence[int], runs: dict[str, Run], path: Path | None
) -> dict[str, Run]:
    """Walk what the rule needs (module docstring): the stiffest gain on every seed, then the
    gains upwards until one passes, each rejected at its first run that is not upright."""
    order = sorted(gains)
    stiffest = order[-1]
    run_all([(stiffest, s, c) for s in seeds for c in CONTROLLERS], runs, path, 1)
    bound = (1.0 + RMSE_TOLERANCE) * summarise(list(runs.values()), stiffest).mpc_rmse_m
    for gain in order[:-1]:
        rejected = False
        for seed in seeds:
            for ctl in CONTROLLERS:
                run = run_all([(gain, seed, ctl)], runs, path, 1)[run_key(gain, seed, ctl)]
                if not upright(run):
                    rejected = True
                    break
            if rejected:
                break
        if not rejected:
            mine = [r for r in runs.values() if r.seed in seeds]
            if summarise(mine, gain).mpc_rmse_m <= bound:
                break
    return runs


def run_all(
    jobs: Iterable[tuple[int, int, str]], runs: dict[str, Run], path: Path | None, workers: int
) -> dict[str, Run]:
    """Walk every job not in ``runs``, storing each in ``path`` as it finishes."""
    todo = [j for j in jobs if run_key(*j) not in runs]

    def done(run: Run) -> None:
        runs[run.key] = run
        if path is not None:
            save_runs(path, runs)
        print(
            f"  {run.key}: tilt {run.tilt_deg:.1f} deg, rmse {run.rmse_m * 100:.2f} cm", flush=True
        )

    if workers <= 1:
        for job in todo:
            done(_walk_job(job))
    else:
        with ProcessPoolExecutor(workers) as pool:
            for run in pool.map(_walk_job, todo):
                done(run)
    return runs


@dataclass(frozen=True)
class GainSummary:
    """One gain over the seeds: its stiffness [N m/rad], falls, the largest tilt [deg], the
    mean cycle-end RMSE of each controller [m] (over the runs that did not fall)."""

    gain: int
    kp_nm_rad: float
    falls: int
    runs: int
    max_tilt_deg: float
    mpc_rmse_m: float
    open_loop_rmse_m: float
    complete: bool = True


def summarise(runs: Sequence[Run], gain: int, expected: int = 0) -> GainSummary:
    """The :class:`GainSummary` of ``gain``'s runs (``complete`` when there are at least
    ``expected`` of them)."""
    from morphomove.sim.servo import MX106

    mine = [r for r in runs if r.gain == gain]

    def mean(ctl: str) -> float:
        ok = [r.rmse_m for r in mine if r.controller == ctl and not r.fell]
        return float(np.mean(ok)) if ok else math.nan

    return GainSummary(
        gain,
        MX106.position_gain_nm_rad(gain),
        sum(r.fell for r in mine),
        len(mine),
        max((r.tilt_deg for r in mine), default=math.nan),
        mean("mpc"),
        mean("open-loop"),
        len(mine) >= expected,
    )


def choose(summaries: Sequence[GainSummary]) -> int | None:
    """The smallest gain meeting the rule of the module docstring (``None``: none does)."""
    stiffest = max(summaries, key=lambda s: s.gain)
    bound = (1.0 + RMSE_TOLERANCE) * stiffest.mpc_rmse_m
    for s in sorted(summaries, key=lambda s: s.gain):
        passes = s.complete and s.falls == 0 and s.max_tilt_deg < MAX_TILT_DEG
        if passes and s.mpc_rmse_m <= bound:
            return s.gain
    return None


def _walked(s: GainSummary, seeds: int) -> str:
    if s.runs == 0:
        return "not walked (a smaller gain passed)"
    if not s.complete:
        return f"rejected after {s.runs} of {seeds * len(CONTROLLERS)} runs"
    return f"{s.runs} runs"


def _cm(value: float) -> str:
    return "-" if math.isnan(value) else f"{value * 100:.2f}"


def page(summaries: Sequence[GainSummary], chosen: int | None, seeds: Sequence[int]) -> str:
    """The Markdown page of the tuning."""
    rows = [
        f"| {s.gain}{' (chosen)' if s.gain == chosen else ''} | {s.kp_nm_rad:.1f} | "
        f"{_walked(s, len(seeds))} | {s.falls} | {s.max_tilt_deg:.1f} | {_cm(s.mpc_rmse_m)} | "
        f"{_cm(s.open_loop_rmse_m)} |"
        for s in summaries
    ]
    choice = f"**{chosen}**" if chosen is not None else "none of the grid"
    return "\n".join(
        [
            "# The MX-106's Position P Gain",
            "",
            "Generated by `tools/tune_servo_gain.py` (its docstring states the procedure); do",
            "not edit by hand. Table III's straight line (3.6 m) on the twin, MPC and open loop,",
            "`default` hardware on the MX-106 at 12 V, `hand` calibration, motion capture, on",
            f"the tuning seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} seeds; the reported figures",
            "use seeds 0-19). RMSE: cross-track error at the gait-cycle ends, mean over the",
            "runs that did not fall; tilt: the largest body tilt of any run.",
            "",
            f"Rule: the smallest gain with no fall, every tilt under {MAX_TILT_DEG:g} deg and an",
            f"MPC mean RMSE within {RMSE_TOLERANCE:.0%} of the stiffest gain's. Chosen: {choice}.",
            "",
            "A gain is rejected at its first run that falls or tilts past the bound, and the",
            "gains above the chosen one are not walked (the search of the script's docstring).",
            "",
            "| Position P Gain | stiffness [N m/rad] | walked | fell (> 30 deg) | "
            "max tilt [deg] | MPC RMSE [cm] | open-loop RMSE [cm] |",
            "|---|---|---|---|---|---|---|",
            *rows,
            "",
        ]
    )


def main(argv: list[str] | None = None) -> int:
    """Walk the grid (or what is left of it), choose the gain, write the JSON and the page."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gains", type=int, nargs="+", default=list(GAINS))
    ap.add_argument("--seeds", type=int, default=len(TUNING_SEEDS), help="the first N (20)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (1)")
    ap.add_argument("--resume", action="store_true", help=f"keep the runs in {RUNS_JSON.name}")
    ap.add_argument("--no-write", action="store_true", help="print, write nothing")
    ap.add_argument("--full", action="store_true", help="walk every gain on every seed")
    args = ap.parse_args(argv)
    seeds = TUNING_SEEDS[: args.seeds]
    path = None if args.no_write else RUNS_JSON
    stored = load_runs(RUNS_JSON) if args.resume else {}
    jobs = [(g, s, c) for g in args.gains for s in seeds for c in CONTROLLERS]
    if args.full:
        runs = run_all(jobs, stored, path, args.jobs)
    else:
        runs = search(args.gains, seeds, stored, path)
    mine = [runs[run_key(*j)] for j in jobs if run_key(*j) in runs]
    expected = len(seeds) * len(CONTROLLERS)
    summaries = [summarise(mine, g, expected) for g in sorted(args.gains)]
    chosen = choose(summaries)
    text = page(summaries, chosen, seeds)
    print(text)
    if args.no_write:
        return 0
    summary: dict[str, Any] = {
        "procedure": "tools/tune_servo_gain.py",
        "seeds": list(seeds),
        "gains": sorted(args.gains),
        "search": "full" if args.full else "ordered",
        "rule": {
            "max_tilt_deg": MAX_TILT_DEG,
            "fall_tilt_deg": FALL_TILT_DEG,
            "rmse_tolerance": RMSE_TOLERANCE,
        },
        "summaries": [asdict(s) for s in summaries],
        "chosen": chosen,
    }
    SUMMARY_JSON.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    PAGE.write_text(text, encoding="utf-8")
    print(f"wrote {PAGE} and {SUMMARY_JSON}")
    return 0 if chosen is not None else 1


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "src"))
    raise SystemExit(main())
