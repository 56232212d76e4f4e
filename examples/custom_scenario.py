"""A scenario built in code: a courtyard whose exit is blocked by a wall nobody mapped.

The planner knows only the courtyard; the robot senses the hidden wall on its way out,
repairs its route and flies over it.

    python examples/custom_scenario.py
"""

from morphomove import parse_scenario, run_mission
from morphomove.mission.options import MissionOptions

scenario = parse_scenario(
    {
        "name": "courtyard",
        "world": {
            "size_m": [10.0, 6.0, 3.0],
            "resolution_m": 0.1,
            "obstacles": [  # the courtyard's side walls, open towards +x
                {"box": {"min": [0.0, 0.0, 0.0], "max": [6.0, 0.3, 2.0]}},
                {"box": {"min": [0.0, 5.7, 0.0], "max": [6.0, 6.0, 2.0]}},
            ],
            "hidden_obstacles": [  # across the exit, 1.2 m high
                {"box": {"min": [6.0, 0.0, 0.0], "max": [6.3, 6.0, 1.2]}},
            ],
        },
        "start": [1.5, 3.0, 0.0],
        "goal": [9.0, 3.0, 0.0],
        "planner": {"objective": "energy", "sensor_range_m": 2.0},
    }
)
result = run_mission(scenario, MissionOptions(plant="kinematic"))
print(f"first plan: {' -> '.join(result.plan.first.modes)}")
for e in result.plan.replans:
    print(f"seen hidden obstacle {e.revealed} {e.distance_m:.2f} m away: {e.method}")
print(f"{result.status}: executed {' -> '.join(result.trace.modes)}")
