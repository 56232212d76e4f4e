name: tiny
world:
  size_m: [4.0, 2.0, 2.0]
  resolution_m: 0.1
  obstacles:
    - box: {min: [1.5, 0.0, 0.0], max: [1.8, 2.0, 1.0]}
start: [0.5, 1.0, 0.0]
goal: [3.5, 1.0, 0.0]
planner:
  inflation_m: 0.0
