"""A parameter study: the MPC horizon against the walk's tracking error, over seeds.

python examples/parameter_study.py [SEEDS]
"""

import statistics
import sys

from morphomove import load_scenario, run_mission
from morphomove.mission.options import MissionOptions

seeds = range(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
scenario = load_scenario("paper-barrier")
print("horizon  cycle-end RMSE [cm]  max [cm]")
for horizon in (2, 3, 4, 6):
    runs = [
        run_mission(scenario, MissionOptions(plant="kinematic", seed=s, horizon=horizon))
        for s in seeds
    ]
    walks = [r.metrics.walk for r in runs if r.metrics.walk is not None]  # None: nothing walked
    rmse = [w.rmse_m * 100 for w in walks]
    worst = max(w.max_error_m * 100 for w in walks)
    print(
        f"{horizon:>7}  {statistics.mean(rmse):7.2f} ± {statistics.pstdev(rmse):.2f}"
        f"        {worst:6.2f}"
    )
