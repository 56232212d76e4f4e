"""Plan a built-in scenario with each objective and draw the paper's one.

python examples/plan_and_plot.py [SCENARIO] [OUT_DIR]
"""

import sys
from pathlib import Path

from morphomove import load_scenario, plan, planner_names

name = sys.argv[1] if len(sys.argv) > 1 else "two-walls"
out = Path(sys.argv[2] if len(sys.argv) > 2 else ".")
scenario = load_scenario(name)
for objective in planner_names():  # paper (Algorithm 1), energy, time, distance
    route = plan(scenario, objective)
    legs = " -> ".join(f"{s.mode.value} {s.length_m:.2f} m" for s in route.segments)
    print(f"{objective:>8}: {legs}; {route.extras['energy_j'] / 1e3:.1f} kJ")
plan(scenario).plot(scenario).savefig(out / f"{name}-plan.png")
print(f"wrote {out / f'{name}-plan.png'}")
