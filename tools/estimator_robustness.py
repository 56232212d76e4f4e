"""How much the twin's MPC depends on the estimator's noise guess: the guess x1/3, x1, x3.

The Kalman filter's noise model is a documented guess (:class:`~morphomove.control.kalman.
KalmanConfig`: round figures of the sensors' class, not the noise the simulated sensors draw).
This tool walks the paper's straight line (3.6 m along x, ``morphomove experiment
straight-line``) with the MPC on the MuJoCo twin (default hardware imperfections of each seed),
sensing with ``mocap`` and with ``onboard``, the filter's every assumed standard deviation
scaled by 1/3, 1 and 3 (:attr:`~morphomove.control.kalman.KalmanConfig.noise_scale`), and
reports per cell the cross-track RMSE at the gait-cycle ends (Table III's figure) and the
largest cross-track error, each a mean over the seeds with its 95 % interval (Student t), and
how many runs reached the goal.

The table goes between ``<!-- generated: estimator-robustness -->`` and
``<!-- end generated -->`` in ``docs/results/estimator-robustness.md`` (the convention of
``tools/make_results.py``, whose :func:`fill` writes it).

Usage::

    python tools/estimator_robustness.py                 # 10 seeds
    python tools/estimator_robustness.py --seeds 3 --no-write
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from make_results import fill  # the tools directory, put on the path above

from morphomove.control.downward_fusion import FlowKalmanEstimator
from morphomove.control.estimation import register_estimator
from morphomove.control.kalman import KalmanConfig, KalmanEstimator
from morphomove.mission.experiments import run_experiment
from morphomove.sim.sensors import PoseSensor, make_sensor
from morphomove.status import ExitStatus

PAGE = Path(__file__).resolve().parents[1] / "docs" / "results" / "estimator-robustness.md"
REGION = "estimator-robustness"
SCALES = (1.0 / 3.0, 1.0, 3.0)
SENSORS = ("mocap", "onboard")
T95 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26}
"""Two-sided 95 % Student t quantiles by degrees of freedom (1.96 beyond)."""


def scaled_sensor(name: str, scale: float) -> PoseSensor:
    """A fresh sensor ``name`` whose Kalman filter assumes ``scale`` times the guessed noise
    (the sensor's own kind of filter: the onboard one with its rangefinder and flow updates)."""
    sensor = make_sensor(name)
    flow = sensor.estimator == "kalman-flow"
    estimator = f"{sensor.estimator}-x{scale:.3g}"

    def factory(gravity_m_s2: float) -> KalmanEstimator:
        config = KalmanConfig(gravity_m_s2=gravity_m_s2, noise_scale=scale)
        return FlowKalmanEstimator(config) if flow else KalmanEstimator(config)

    register_estimator(estimator, factory, replace=True)
    sensor.estimator = estimator
    return sensor


def interval(values: list[float]) -> tuple[float, float]:
    """Mean and the half width of its 95 % interval."""
    a = np.asarray(values, dtype=float)
    if a.size < 2:
        return float(a.mean()), math.nan
    t = T95.get(a.size - 1, 1.96)
    return float(a.mean()), t * float(a.std(ddof=1)) / math.sqrt(a.size)


def _cm(mean_half: tuple[float, float]) -> str:
    mean, half = mean_half
    return f"{mean * 100:.2f} ± {half * 100:.2f} cm"


def cell(sensor: str, scale: float, seeds: list[int]) -> str:
    """One table row: the MPC on ``seeds`` with the guess times ``scale``."""
    rmse, worst, reached = [], [], 0
    for seed in seeds:
        run = run_experiment(
            "straight-line", "mpc", sim="twin", seed=seed, sensor=scaled_sensor(sensor, scale)
        )
        rmse.append(run.metrics.rmse_m)
        worst.append(run.metrics.max_error_m)
        reached += run.log.status is ExitStatus.REACHED
        print(f"{sensor} x{scale:.3g} seed {seed}: {run.metrics.rmse_m * 100:.2f} cm", flush=True)
    label = {1.0 / 3.0: "x1/3", 1.0: "x1 (the guess)", 3.0: "x3"}[scale]
    return (
        f"| {sensor} | {label} | {_cm(interval(rmse))} | {_cm(interval(worst))} "
        f"| {reached}/{len(seeds)} |"
    )


def table(seeds: list[int]) -> str:
    """The Markdown table over every sensor and scale."""
    head = [
        f"MPC on the twin, straight line 3.6 m, seeds {seeds[0]}-{seeds[-1]}, default "
        "imperfections; mean over the seeds ± the half width of its 95 % interval.",
        "",
        "| sensor | assumed noise | cross-track RMSE (cycle ends) | max cross-track | reached |",
        "|---|---|---|---|---|",
    ]
    return "\n".join(head + [cell(s, k, seeds) for s in SENSORS for k in SCALES])


def main(argv: list[str] | None = None) -> int:
    """Run the grid, print the table and write it into :data:`PAGE` (unless ``--no-write``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (10)")
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args(argv)
    text = table(list(range(args.seeds)))
    print(text)
    if not args.no_write:
        page, found = fill(PAGE.read_text(), {REGION: text})
        if REGION not in found:
            raise SystemExit(f"no region {REGION!r} in {PAGE}")
        PAGE.write_text(page)
        print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
