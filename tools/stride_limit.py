"""Measure the largest sub-step the twin's joint servo carries, by a stated procedure on the
tuning seeds.

The canter gait's geometric bound a_max (paper eq. (amax)) is what the legs can reach; what
their servos can *carry* is less when the servo's torque is small for the robot's weight: at
a full stride the leading foot of the stance pair is near the body centre, its knee takes most
of the weight and saturates. This script finds the fraction of a_max the ``default`` twin walks
upright on a servo (:attr:`~morphomove.sim.servo.ServoModel.carried_stride_fraction`, which
bounds the walk followers' sub-steps when ``controller.bound_m`` is unset):

* **Runs**: from standing, two gait cycles of sub-steps ``(+f a_max, -f a_max)`` (the full
  canter loop of both pairs, then standing), the ``default`` hardware level, ``hand``
  calibration, the twin's default command path and contacts, on the **tuning seeds 1000-1019**.
* **Grid** (:data:`FRACTIONS`): 0.5 to 1.0 in steps of 0.05, and 0.66 to 0.69 in steps of
  0.01 (where the MX-106 at 12 V changes from upright to leaning over).
* **Rule**: the largest fraction at which no run falls and every run's largest body tilt stays
  under :data:`MAX_TILT_DEG`, every smaller fraction passing too.

Usage::

    python tools/stride_limit.py --servo mx106 --jobs 2 --json stride.json
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

FRACTIONS = (*(round(0.5 + 0.05 * k, 2) for k in range(11)), 0.66, 0.67, 0.68, 0.69)
"""The stride fractions of a_max tried."""
SEEDS = tuple(range(1000, 1020))
"""The tuning seeds (the reported figures use seeds 0-19)."""
MAX_TILT_DEG = 10.0
"""The largest body tilt a carried stride may cause [deg]."""


def max_tilt_deg(servo_name: str, fraction: float, seed: int, sideways: bool = True) -> float:
    """The largest body tilt [deg] over two cycles of ``fraction`` a_max sub-steps (``inf``: a
    fall; :func:`morphomove.sim.twin.stride.stride_run`)."""
    from morphomove import roles
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.twin.plant import TwinPlant
    from morphomove.sim.twin.stride import stride_run

    servo = roles.SERVOS.get(servo_name, "servo")
    plant = TwinPlant(DEFAULT_PARAMS, seed=seed, disturbance="default", servo=servo)
    return stride_run(plant, fraction * DEFAULT_PARAMS.a_max_m, sideways=sideways).tilt_deg


def _one(job: tuple[str, float, int]) -> tuple[float, int, float]:
    servo, fraction, seed = job
    return fraction, seed, max_tilt_deg(servo, fraction, seed)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--servo", default="mx106")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--json", default=None, help="write every run and the choice here")
    args = ap.parse_args(argv)
    jobs = [(args.servo, f, s) for f in FRACTIONS for s in SEEDS]
    tilts: dict[float, list[float]] = {f: [] for f in FRACTIONS}
    done: dict[float, int] = {f: 0 for f in FRACTIONS}
    with ProcessPoolExecutor(args.jobs) as pool:
        for i, (f, _s, t) in enumerate(pool.map(_one, jobs), 1):
            tilts[f].append(t)
            done[f] += 1
            if done[f] == len(SEEDS):
                worst = max(tilts[f])
                print(
                    f"[{i}/{len(jobs)}] fraction {f:.2f}: largest tilt {worst:.1f} deg", flush=True
                )
    chosen = 0.0
    for f in sorted(FRACTIONS):
        if max(tilts[f]) >= MAX_TILT_DEG:
            break
        chosen = f
    print(
        f"{args.servo}: carries {chosen:.2f} a_max (largest tilt under {MAX_TILT_DEG} deg on seeds "
        f"{SEEDS[0]}-{SEEDS[-1]})"
    )
    if args.json:
        doc = {
            "servo": args.servo,
            "seeds": list(SEEDS),
            "max_tilt_deg": MAX_TILT_DEG,
            "largest_tilt_deg": {str(f): max(v) for f, v in tilts.items()},
            "chosen": chosen,
        }
        with open(args.json, "w") as fh:
            json.dump(doc, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
