"""Plant conformance: every registered plant keeps the :class:`~morphomove.sim.plant.Plant`
contract (reset, walk, fly, observe / truth, declared capabilities, collisions, seeding) with
every registered sensor.

Parametrised over :func:`morphomove.sim.registry.plant_kinds` and
:func:`morphomove.sim.sensors.sensor_names`, so a new plant or sensor registered there is held
to the same contract; the plants are built by the registry for a small scenario, as the
mission runner builds them. The returned samples and ``truth()`` are the truth; ``observe()``
is the estimate, within the sensor's error of it (:data:`ESTIMATE_TOLERANCE_M`).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from morphomove.control.commands import FlyCommand, WalkCommand
from morphomove.mission.flight import fly
from morphomove.sim.plant import Plant, PlantCapabilities, PlantFailure, RenderingPlant
from morphomove.sim.registry import make_plant, plant_kinds
from morphomove.sim.sensors import sensor_names
from morphomove.status import ExitStatus
from morphomove.world.scenario import parse_scenario

START = np.array([1.0, 2.0, 0.0])
WALL_X_M = 3.0
"""Front face of the obstacle box; the open-field cases stay well short of it (the twin's
propeller tips reach 0.565 m from its centre)."""
COLLISION_START = np.array([2.3, 2.0, 0.0])
"""Start of the walk into the box: clear of it when standing, every plant's body or rotors
inside it after a few sub-steps forward."""
SCENARIO = parse_scenario(
    {
        "world": {
            "size_m": [5.0, 4.0, 2.0],
            "resolution_m": 0.1,
            "obstacles": [{"box": {"min": [WALL_X_M, 0.0, 0.0], "max": [3.3, 4.0, 1.2]}}],
        },
        "start": START.tolist(),
        "goal": [4.5, 2.0, 0.0],
    }
)
KINDS = plant_kinds()
SENSORS = sensor_names()
ESTIMATE_TOLERANCE_M = {"ideal": 0.0, "mocap": 0.003, "onboard": 0.15}
"""How far the estimate may be from the truth after the short walks and flights here [m]:
exact for ``ideal``; a few of motion capture's 0.3 mm; onboard's drift over a few sub-steps or
one short flight (the 8 s hop below, flown on the IMU, the rangefinder's height and the optical
flow's velocity, drifts with the flow's velocity error; a registered sensor not listed:
0.1 m)."""
LANDING_TOLERANCE_M = {"onboard": 0.15}
"""How far from the path's end a flight may land (truth) [m]; 5 cm unless listed: onboard has no
absolute horizontal position and drifts."""


def _plant(kind: str, seed: int = 0, sensor: str = "mocap") -> Plant:
    return make_plant(kind, SCENARIO.params, seed=seed, scenario=SCENARIO, sensor=sensor)


@pytest.fixture(scope="module", params=[(k, s) for k in KINDS for s in SENSORS], ids=str)
def plant(request: pytest.FixtureRequest) -> Plant:
    """One plant per kind and sensor, built once (a twin compiles its model); every test resets
    it."""
    kind, sensor = request.param
    return _plant(kind, sensor=sensor)


def _close_to_truth(plant: Plant) -> None:
    """The estimate is within the sensor's tolerance of the truth (exactly it for ideal)."""
    est, true = plant.observe(), plant.truth()
    tol = ESTIMATE_TOLERANCE_M.get(plant.capabilities.sensor, 0.1)
    if tol == 0.0:
        assert est == true
    else:
        assert np.linalg.norm(est.xyz - true.xyz) <= tol
        assert abs(est.t_s - true.t_s) < 1e-9


def test_registry_lists_both_built_in_plants() -> None:
    assert {"kinematic", "twin"} <= set(KINDS)


def test_is_a_plant_with_declared_capabilities(plant: Plant) -> None:
    assert isinstance(plant, Plant)
    caps = plant.capabilities
    assert isinstance(caps, PlantCapabilities)
    assert caps.name in KINDS
    assert caps.sensor in SENSORS
    assert caps.disturbance == "default"  # the registry's default level, declared
    assert caps.clearance_m >= 0.0
    assert isinstance(caps.renders, bool)
    if caps.renders:  # declared, so the rendering API is there
        assert isinstance(plant, RenderingPlant)


@pytest.mark.parametrize("kind", KINDS)
def test_capabilities_name_is_the_registry_kind(kind: str) -> None:
    assert _plant(kind).capabilities.name == kind


def test_reset_returns_the_start_pose_on_the_ground(plant: Plant) -> None:
    pose = plant.reset(START)
    assert np.hypot(pose.x_m - START[0], pose.y_m - START[1]) < 0.01  # the twin's jitter: 2 mm
    assert abs(pose.z_m) < 1e-9
    assert plant.truth() == pose
    _close_to_truth(plant)


def test_walk_moves_forward_sampling_every_substep(plant: Plant) -> None:
    p0 = plant.reset(START)
    steps = np.full(4, 0.1)
    poses = plant.walk(WalkCommand(steps, 0))
    assert poses, "a walk returns its poses"
    assert poses[-1].x_m - p0.x_m > 0.2  # 4 sub-steps of 0.1 m at 45 deg: 0.28 m ahead
    assert abs(poses[-1].y_m - p0.y_m) < 0.05
    times = [p0.t_s] + [p.t_s for p in poses]
    assert all(b > a for a, b in itertools.pairwise(times))
    # at least one sample per sub-step: no gap longer than one sub-step's duration
    assert len(poses) >= steps.size
    assert max(np.diff(times)) <= SCENARIO.params.walk_substep_time_s + 1e-9
    assert plant.truth() == poses[-1]
    _close_to_truth(plant)


def test_fly_with_landing_ends_on_the_ground_at_the_path_end(plant: Plant) -> None:
    plant.reset(START)
    end = START + np.array([0.5, 0.0, 0.0])
    up = np.array([0.0, 0.0, 0.5])
    path = np.array([START, START + up, end + up, end])
    poses = fly(plant, FlyCommand(path, land=True))
    assert max(p.z_m for p in poses) > 0.4
    last = poses[-1]
    landing = LANDING_TOLERANCE_M.get(plant.capabilities.sensor, 0.05)
    assert np.hypot(last.x_m - end[0], last.y_m - end[1]) < landing
    assert abs(last.z_m) < 0.02
    assert all(b.t_s > a.t_s for a, b in itertools.pairwise(poses))
    assert plant.truth() == last
    _close_to_truth(plant)


def test_walking_into_an_obstacle_is_a_collision(plant: Plant) -> None:
    plant.reset(COLLISION_START)
    with pytest.raises(PlantFailure) as info:
        plant.walk(WalkCommand(np.full(12, 0.12), 0))  # about 1 m forward, into the box
    assert info.value.status is ExitStatus.COLLIDED
    assert plant.truth().x_m < WALL_X_M + 0.3  # stopped in, not through, the box


@pytest.mark.parametrize("kind", KINDS)
def test_a_seed_gives_the_same_poses_twice(kind: str) -> None:
    def run(seed: int) -> list:
        p = _plant(kind, seed)
        poses = [p.reset(START)]
        poses += p.walk(WalkCommand(np.array([0.1, 0.12]), 0))
        return [b.as_row() for b in poses] + [p.observe().as_row()]

    first = run(5)
    assert run(5) == first
