"""Vectorised leg IK (eqs. IK1-IK3) against the same equations in a Python loop.

Cases:

* ``ik-1m`` vs ``numpy-loop``: 1,000,000 seeded leg-plane points inside the limb's annulus;
  ours is :func:`morphomove.gait.kinematics.leg_ik` (vectorised NumPy, with the reach and
  joint-limit masks); the peer evaluates eqs. (IK1)-(IK3) point by point in a Python loop with
  the ``math`` module (no masks, so it does less work). The loop runs on the first 100,000
  points and its time is scaled by 10 to 1 M (it is linear in the count: per-point work is
  constant); ``--quick`` uses 100,000 / 10,000 points. Before timing, both results are compared
  on the loop's points (max |difference| printed; the script fails if above 1e-12 rad).

The time of one :func:`build_schedule` of 8 sub-steps is printed for information (no peer).

Usage: ``python benchmarks/bench_gait.py [--json OUT] [--quick]``. Prints solutions per second.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from common import Row, median_time, parse_args, report
from morphomove.gait.kinematics import leg_ik
from morphomove.gait.schedule import build_schedule
from morphomove.robot import DEFAULT_PARAMS


def _points(n: int, seed: int) -> np.ndarray:
    """(n, 2) random points of the reachable annulus below the hip."""
    rng = np.random.default_rng(seed)
    lf, lt = DEFAULT_PARAMS.femur_m, DEFAULT_PARAMS.tibia_m
    r = rng.uniform(abs(lf - lt) + 1e-3, lf + lt - 1e-3, n)
    phi = rng.uniform(-math.pi, 0.0, n)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def _loop_ik(xs: list[float], zs: list[float]) -> tuple[list[float], list[float]]:
    """Eqs. (IK1)-(IK3) point by point with the math module (the peer)."""
    lf, lt = DEFAULT_PARAMS.femur_m, DEFAULT_PARAMS.tibia_m
    k = 2.0 * lf * lt
    c0 = lf * lf + lt * lt
    t1s, t2s = [], []
    for x, z in zip(xs, zs, strict=True):
        c = (x * x + z * z - c0) / k
        t2 = -math.acos(c)
        t1 = math.atan2(z, x) - math.atan2(lt * math.sin(t2), lf + lt * math.cos(t2))
        t1s.append(t1)
        t2s.append(t2)
    return t1s, t2s


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    n = 100_000 if args.quick else 1_000_000
    n_loop = n // 10
    repeats = 3 if args.quick else 7
    pts = _points(n, seed=7)
    xs, zs = pts[:n_loop, 0].tolist(), pts[:n_loop, 1].tolist()

    ours = leg_ik(pts, DEFAULT_PARAMS)
    t1s, t2s = _loop_ik(xs, zs)
    err = max(
        float(np.max(np.abs(ours.theta1_rad[:n_loop] - np.asarray(t1s)))),
        float(np.max(np.abs(ours.theta2_rad[:n_loop] - np.asarray(t2s)))),
    )
    print(f"max |ours - loop| over {n_loop} points: {err:.2e} rad", file=sys.stderr)
    if err > 1e-12:
        sys.exit(f"results differ by {err} rad")

    t_ours = median_time(lambda: leg_ik(pts, DEFAULT_PARAMS), repeats=repeats)
    t_loop = median_time(lambda: _loop_ik(xs, zs), repeats=max(1, repeats // 2)) * (n / n_loop)
    rows = [
        Row(
            f"ik-{n // 1_000_000}m" if n >= 1_000_000 else f"ik-{n // 1000}k",
            t_ours,
            "numpy-loop",
            t_loop,
        )
    ]

    steps = [0.15, 0.15, 0.12, -0.1, 0.18, 0.05, 0.15, 0.15]
    t_sched = median_time(lambda: build_schedule(steps, 0), repeats=repeats)
    n_samples = build_schedule(steps, 0).times_s.size
    print(
        f"for information: build_schedule of 8 sub-steps ({n_samples} samples x 4 limbs) "
        f"takes {t_sched * 1e3:.2f} ms",
        file=sys.stderr,
    )
    report(rows, args.json)
    print(
        f"ours: {n / t_ours / 1e6:.1f} M leg solutions/s; loop: {n / t_loop / 1e6:.2f} M/s "
        f"(timed on {n_loop} points, scaled x{n // n_loop})"
    )


if __name__ == "__main__":
    main()
