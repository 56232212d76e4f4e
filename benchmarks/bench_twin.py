"""Speed of the MuJoCo digital twin against real time: walking and flying.

Rows (``benchmarks/common.py`` contract):

* ``twin-walk``: stand up (0.6 s settle), then 4 gait cycles of 0.12 m sub-steps, one command
  each, walking on from one to the next as in a mission (servo targets at 250 Hz; the walk's
  lead-in and lead-out included: 10 s of simulated walking);
* ``twin-fly``: stand up, take off, climb 1.8 m, fly 1.7 m, descend and land (about 15 s).

``ours_s`` is the median wall time of one run, ``peer = "real-time"`` and ``peer_s`` the
simulated duration of that run, so ``ratio = wall / simulated`` is the inverse real-time factor
(0.1 = ten times faster than real time). The model is built once, outside the timing; every
timed run starts with ``reset`` (model apart from state).

    .venv/bin/python benchmarks/bench_twin.py --json bench_twin.json [--quick]
"""

from __future__ import annotations

import numpy as np

from common import Row, median_time, parse_args, report
from morphomove.control.commands import FlyCommand, WalkCommand
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.twin.plant import TwinPlant

WALL = ((3.5, 0.0, 0.0), (3.8, 4.0, 1.2))
FLY_PATH = np.array([[2.8, 2.0, 0.0], [2.8, 2.0, 1.8], [4.5, 2.0, 1.8], [4.5, 2.0, 0.0]])


def main() -> None:
    """Time both cases and report them."""
    args = parse_args(__doc__.splitlines()[0])
    repeats = 3 if args.quick else 7
    plant = TwinPlant(DEFAULT_PARAMS, [WALL], seed=0)

    def walk() -> None:
        plant.reset(np.array([1.0, 2.0, 0.0]))
        for k in range(4):
            plant.walk(WalkCommand(np.array([0.12, 0.12]), 0, final=k == 3))

    def fly() -> None:
        plant.reset(FLY_PATH[0])
        plant.fly(FlyCommand(FLY_PATH))

    rows = []
    for case, fn in (("twin-walk", walk), ("twin-fly", fly)):
        wall = median_time(fn, repeats=repeats, warmup=1)
        simulated = float(plant.data.time)  # reset zeroes the clock: one run's duration
        rows.append(Row(case, wall, "real-time", simulated))
    report(rows, args.json)


if __name__ == "__main__":
    main()
