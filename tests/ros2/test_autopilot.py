"""The twin's flight node and autopilot without ROS: the authors' node's refusals and limits,
and a take-off, a 1 m move and a landing on the MuJoCo twin."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from morphomove.errors import ParameterError
from morphomove.robot import DEFAULT_PARAMS
from morphomove.ros2.autopilot import Autopilot, AutopilotParams, Fence
from morphomove.sim.twin.plant import TwinPlant
from morphomove.world.scenario import load_scenario

START = np.array([2.0, 2.0, 0.0])


def make(
    age: list[float] | None = None, boxes: tuple = (), fence: Fence | None = None
) -> Autopilot:
    """An autopilot on a twin standing at START in a 4 x 4 x 3 m world; ``age[0]`` is the
    pose's age."""
    plant = TwinPlant(DEFAULT_PARAMS, boxes, world_size_m=(4.0, 4.0, 3.0), seed=3)
    plant.reset(START)
    ages = age if age is not None else [0.0]
    return Autopilot(
        plant, fence or Fence((0.0, 0.0, 0.0), (4.0, 4.0, 3.0)), pose_age_s=lambda: ages[0]
    )


def run(ap: Autopilot, seconds: float, keep: tuple | None = None) -> None:
    """Tick the robot as the robot node does, every 10 ms; ``keep``: re-send this position
    setpoint every 50 ms (the 20 Hz stream a client sends)."""
    plant = ap.plant
    end = plant.clock_s + seconds
    k = 0
    while plant.clock_s < end - 1e-9 and ap.phase != "crashed":
        if keep is not None and k % 5 == 0:
            ap.set_position(*keep)
        k += 1
        now = plant.clock_s + 0.01
        if ap.owns_rotors:
            ap.step(now)
        else:
            plant.rest(0.01, "standing")


def airborne(ap: Autopilot) -> Autopilot:
    assert not ap.set_mode("GUIDED").refused
    assert not ap.arm(True).refused
    assert not ap.takeoff().refused
    run(ap, 4.0)
    assert ap.phase == "flying" and ap.operation is None
    return ap


def test_fence_from_world_json_and_margin() -> None:
    fence = Fence.from_world(load_scenario("paper-barrier").spec.world)
    assert fence.low == (0.0, 0.0, 0.0) and fence.margin_m == 0.2
    assert fence.contains((0.1, 0.1, 0.1)) and not fence.allows_target((0.1, 0.1, 0.1))
    assert not fence.contains((math.nan, 1.0, 1.0))
    got = Fence.from_json(json.dumps({"min": [-1, -1, -0.2], "max": [1, 1, 2], "margin": 0.1}))
    assert got.high == (1.0, 1.0, 2.0) and got.margin_m == 0.1
    assert Fence().as_dict()["box_min"] == [-2.0, -2.0, -0.2]


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("{not json", "bounds"),
        ("[1, 2]", "bounds"),
        ('{"max": [1, 1, 1]}', "bounds.min"),
        ('{"min": [0, 0], "max": [1, 1, 1]}', "bounds.min"),
        ('{"min": [0, 0, 0], "max": [1, 1, NaN]}', "bounds.max"),
        ('{"min": [0, 0, 0], "max": [1, 1, 1], "margin": 0.6}', "bounds"),
        ('{"min": [0, 0, 0], "max": [1, 1, 1], "margin": -1}', "bounds.margin"),
    ],
)
def test_fence_refuses_bad_bounds(text: str, key: str) -> None:
    with pytest.raises(ParameterError) as info:
        Fence.from_json(text)
    assert info.value.key == key


def test_arm_needs_a_fresh_pose() -> None:
    age = [1.0]
    ap = make(age)
    got = ap.arm(True)
    assert got.refused and "Position Estimate" in got.detail and not ap.armed
    assert ap.set_mode("GUIDED").refused and ap.mode == "STABILIZE"
    age[0] = 0.1
    assert not ap.arm(True).refused and ap.armed
    assert ap.status()["last_event"]["result"] == "confirmed"


def test_motion_needs_armed_guided() -> None:
    ap = make()
    assert ap.takeoff().detail == "Movement needs armed GUIDED"
    assert ap.set_position((2.0, 2.0, 1.0), 0.0).detail == "Movement needs armed GUIDED"
    ap.arm(True)
    assert ap.set_velocity((0.1, 0.0, 0.0), 0.0).detail == "Movement needs armed GUIDED"
    assert ap.set_mode("acro").detail == "Use STABILIZE, POSHOLD, or GUIDED"
    assert not ap.set_mode(" guided ").refused and ap.mode == "GUIDED"
    assert ap.motion_reason() == ""
    assert not ap.owns_rotors  # armed on the ground: the legs are still the caller's


def test_stale_pose_and_fence_refuse_motion() -> None:
    age = [0.0]
    ap = make(age)
    ap.set_mode("GUIDED")
    ap.arm(True)
    age[0] = 0.6
    assert ap.set_position((2.0, 2.0, 1.0), 0.0).detail == "Pose missing, stale, or wrong frame"
    assert ap.status()["safety"] == "Pose missing, stale, or wrong frame"
    age[0] = 0.0
    edge = ap.set_position((3.9, 2.0, 1.0), 0.0)  # inside the box, not by the margin
    assert edge.refused and "target bounds" in edge.detail
    assert ap.set_fence(Fence()).detail == "Apply bounds while connected, disarmed and idle"
    outside = make(fence=Fence((3.0, 3.0, 0.0), (4.0, 4.0, 3.0)))
    outside.set_mode("GUIDED")
    outside.arm(True)
    assert outside.takeoff().detail == "Outside bounding box"


def test_speed_and_yaw_rate_clamped_not_refused() -> None:
    ap = make()
    ap.set_mode("GUIDED")
    ap.arm(True)
    got = ap.set_velocity((1.0, 1.0, 0.0), 2.0)
    assert got.result == "accepted"
    vx, vy, vz, rate = ap.velocity
    assert math.hypot(vx, vy, vz) == pytest.approx(0.5) and vx == pytest.approx(vy)
    assert rate == pytest.approx(0.5)
    ap.set_motion([0.0, 0.0, 0.0, -3.0], is_body_frame=True, use_yaw_rate=True)
    assert ap.velocity[3] == pytest.approx(-0.5) and ap.is_body_frame
    assert ap.set_motion([0.0, math.inf, 0.0, 0.0], False, True).refused
    limited = ap.set_motion_limits(max_speed_m_s=0.2)
    assert limited.result == "applied" and ap.params.max_speed_m_s == 0.2
    assert ap.set_motion_limits(max_yaw_rate_rad_s=-1.0).refused


def test_params_refuse_bad_values() -> None:
    with pytest.raises(ParameterError) as info:
        AutopilotParams(max_speed_m_s=0.0)
    assert info.value.key == "autopilot.max_speed_m_s"


@pytest.mark.slow
def test_takeoff_goto_1m_and_land() -> None:
    ap = make()
    assert not ap.set_mode("GUIDED").refused and not ap.arm(True).refused
    assert ap.takeoff().result == "accepted" and ap.owns_rotors
    assert ap.set_position((2.0, 2.0, 1.0), 0.0).detail == "Operation pending"
    assert ap.set_mode("POSHOLD").detail == "Wait for current operation: takeoff"
    run(ap, 4.0)
    assert ap.last_event.command == "takeoff" and ap.last_event.result == "confirmed"
    assert ap.stop_reason == "Takeoff altitude reached"
    assert ap.position()[2] >= 1.0 - ap.params.position_tolerance_m
    assert ap.arm(False).refused  # no disarming in the air
    goal = (3.0, 2.0, 1.0)
    run(ap, 5.0, keep=(goal, 0.0))
    assert np.linalg.norm(np.subtract(ap.position(), goal)) < 0.03
    truth = ap.plant.truth()
    assert abs(truth.x_m - 3.0) < 0.05 and abs(truth.y_m - 2.0) < 0.05
    assert ap.land().result == "confirmed" and ap.mode == "LAND"
    run(ap, 10.0)
    assert ap.phase == "landed" and not ap.armed and not ap.owns_rotors
    assert ap.failure is None
    truth = ap.plant.truth()
    assert abs(truth.x_m - 3.0) < 0.05 and abs(truth.z_m) < 0.02
    assert ap.status()["grounded"] is True
    assert json.loads(json.dumps(ap.status(), allow_nan=False))["flight"] == "landed"
    assert not ap.set_mode("GUIDED").refused and not ap.arm(True).refused
    assert ap.takeoff().result == "accepted"  # flies again from where it landed


def test_velocity_lapses_and_stale_pose_holds() -> None:
    age = [0.0]
    ap = airborne(make(age))
    assert ap.set_velocity((0.3, 0.0, 0.0), 0.0).result == "accepted"
    x0 = ap.position()[0]
    run(ap, 1.5)  # no new command for longer than 0.5 s
    assert ap.control == "brake" and ap.stop_reason == "Velocity command timeout"
    assert 0.05 < ap.position()[0] - x0 < 0.5
    ap.set_position((2.5, 2.0, 1.0), 0.0)
    age[0] = 0.7
    run(ap, 1.0)
    assert ap.control == "brake" and ap.stop_reason == "Pose missing, stale, or wrong frame"
    assert ap.phase == "flying"


def test_velocity_stops_before_the_fence() -> None:
    ap = airborne(make())
    for _ in range(120):
        ap.set_velocity((0.0, 0.0, 0.5), 0.0)  # up, toward the 3 m ceiling
        run(ap, 0.05)
        if ap.control != "velocity":
            break
    assert ap.stop_reason == "Predicted bounding-box violation"
    assert ap.position()[2] < 3.0


def test_collision_ends_the_flight_without_raising() -> None:
    box = ((2.9, 1.0, 0.0), (3.4, 3.0, 2.5))
    ap = airborne(make(boxes=(box,)))
    run(ap, 6.0, keep=((3.6, 2.0, 1.0), 0.0))
    assert ap.phase == "crashed" and not ap.armed and not ap.owns_rotors
    assert ap.failure is not None and ap.failure["status"] == "collided"
    assert ap.status()["last_event"]["result"] == "failed"


def test_velocity_given_on_the_ground_lapses_there() -> None:
    ap = make()
    ap.set_mode("GUIDED")
    ap.arm(True)
    assert ap.set_velocity((0.2, 0.0, 0.0), 0.0).result == "accepted"
    for _ in range(100):
        ap.plant.rest(0.01, "standing")
        ap.supervise()
    assert ap.control == "brake" and ap.stop_reason == "Velocity command timeout"
    assert not ap.owns_rotors and ap.phase == "landed"


def test_a_broken_pose_source_is_a_stale_pose() -> None:
    ap = make()

    def broken() -> float:
        raise RuntimeError("no clock")

    ap.pose_age_s = broken
    assert ap.arm(True).refused and not ap.pose_fresh()
