"""The paper's mission on the MuJoCo digital twin: walk, fly over the wall, land, walk on.

python examples/twin_mission.py [OUT_DIR]
"""

import json
import sys
from pathlib import Path

from morphomove import load_scenario, run_mission
from morphomove.mission.options import MissionHooks, MissionOptions

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
scenario = load_scenario("paper-barrier")
hooks = MissionHooks(progress=print)  # one line per event
result = run_mission(scenario, MissionOptions(plant="twin", seed=0), hooks)
print(f"{result.status}: {' -> '.join(result.trace.modes)}")
m = result.metrics.walk  # None when no walk completed a gait cycle (metrics.reason says why)
if m is None:
    print(f"no walk tracking: {result.metrics.reason}")
else:
    print(
        f"walk cross-track error at the gait-cycle ends: RMSE {m.rmse_m * 100:.2f} cm, "
        f"max {m.max_error_m * 100:.2f} cm; {m.goal_distance_m * 100:.2f} cm from the goal"
    )
(out / "twin-mission.json").write_text(json.dumps(result.to_json()))
result.plot().savefig(out / "twin-mission.png")
print(f"wrote {out / 'twin-mission.json'} and {out / 'twin-mission.png'}")
