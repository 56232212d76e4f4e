"""The flight node on a live ROS 2 graph: a client publishes the ``*_unity`` messages and
reads ``/state_info`` while the test ticks the twin as the robot node does."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from morphomove.errors import ParameterError
from morphomove.robot import DEFAULT_PARAMS
from morphomove.ros2.autopilot import Autopilot, Fence
from morphomove.ros2.flight_node import FlightNode, finite_json, parse_motion, yaw_of_quaternion
from morphomove.ros2.graph import create_publisher, message_class, ros_session
from morphomove.ros2.topics import FLIGHT_TOPICS, topic
from morphomove.sim.twin.plant import TwinPlant

WAIT_S = 10.0
"""Longest wall time a message may take to arrive (discovery included) [s]."""


class Rig:
    """The robot side (twin, autopilot, flight node) and a client node, one executor."""

    def __init__(self, context: Any) -> None:
        self.robot = Node("robot", context=context)
        self.client = Node("flight_client", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.robot)
        self.executor.add_node(self.client)
        self.plant = TwinPlant(DEFAULT_PARAMS, world_size_m=(4.0, 4.0, 3.0), seed=5)
        self.plant.reset(np.array([2.0, 2.0, 0.0]))
        self.age = [0.0]
        self.autopilot = Autopilot(self.plant, Fence((0.0, 0.0, 0.0), (4.0, 4.0, 3.0)))
        self.flight = FlightNode(self.robot, self.autopilot, pose_age_s=lambda: self.age[0])
        self.pubs = {
            t.name: create_publisher(self.client, t) for t in FLIGHT_TOPICS if t.direction == "in"
        }
        self.states: list[dict[str, Any]] = []
        string = message_class("std_msgs/msg/String")
        self.client.create_subscription(
            string, "/state_info", lambda m: self.states.append(json.loads(m.data)), 10
        )

    def spin_until(self, done: Callable[[], bool], timeout_s: float = WAIT_S) -> bool:
        end = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > end:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def send(self, name: str, msg: Any) -> dict[str, Any]:
        """Publish ``msg`` once matched; the status that answers it."""
        pub = self.pubs[name]
        assert self.spin_until(lambda: pub.get_subscription_count() > 0)
        seen = self.autopilot.last_event.sequence
        pub.publish(msg)
        answered = self.spin_until(
            lambda: bool(self.states) and self.states[-1]["last_event"]["sequence"] > seen
        )
        assert answered, f"no answer to {name}"
        return self.states[-1]

    def tick(self, seconds: float) -> None:
        """The robot node's loop: every 10 ms of sim time, the flight or the legs, then the
        status when due; callbacks in between."""
        end = self.plant.clock_s + seconds
        while self.plant.clock_s < end - 1e-9:
            self.executor.spin_once(timeout_sec=0.0)
            now = self.plant.clock_s + 0.01
            if self.autopilot.owns_rotors:
                self.autopilot.step(now)
            else:
                self.plant.rest(0.01, "standing")
            self.flight.publish_due(self.plant.clock_s)


def msg(type_name: str, **fields: Any) -> Any:
    m = message_class(type_name)()
    for k, v in fields.items():
        setattr(m, k, v)
    return m


def pose(x: float, y: float, z: float, frame: str = "map", w: float = 1.0) -> Any:
    m = message_class("geometry_msgs/msg/PoseStamped")()
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    m.pose.orientation.w = w
    return m


@pytest.fixture
def rig(ros_domain: int) -> Any:
    with ros_session() as context:
        r = Rig(context)
        yield r
        r.executor.shutdown()
        r.robot.destroy_node()
        r.client.destroy_node()


def test_yaw_of_quaternion() -> None:
    half = math.pi / 8
    assert yaw_of_quaternion(0.0, 0.0, math.sin(half), math.cos(half)) == pytest.approx(math.pi / 4)
    assert yaw_of_quaternion(0.0, 0.0, 0.0, 0.0) is None
    assert yaw_of_quaternion(math.nan, 0.0, 0.0, 1.0) is None


def test_finite_json_and_parse_motion() -> None:
    assert finite_json({"p": [1.0, math.nan], "q": (math.inf,)}) == {"p": [1.0, None], "q": [None]}
    command = {"frame_id": "map", "values": [0.1, 0, 0, 0.2], "is_body_frame": True}
    text = json.dumps({**command, "use_yaw_rate": False})
    assert parse_motion(text, "map") == ([0.1, 0.0, 0.0, 0.2], True, False)
    for bad in ('{"frame_id": "map"}', text.replace("true", "1"), text.replace("map", "odom")):
        with pytest.raises(ParameterError) as info:
            parse_motion(bad, "map")
        assert info.value.key == "motion_unity"


def test_graph_has_the_flight_topics(rig: Rig) -> None:
    want = {t.name: t.type_name for t in FLIGHT_TOPICS}
    assert rig.spin_until(
        lambda: (
            want.items()
            <= dict((n, ts[0]) for n, ts in rig.robot.get_topic_names_and_types()).items()
        )
    )
    subs = rig.robot.get_subscriptions_info_by_topic("/arm_unity")
    assert any(s.node_name == "robot" for s in subs)
    assert topic("/state_info", FLIGHT_TOPICS).rate_hz == 2.0


def test_state_info_at_2hz_of_sim_time(rig: Rig) -> None:
    rig.tick(0.01)
    assert rig.spin_until(lambda: len(rig.states) >= 1)
    before = len(rig.states)
    rig.tick(2.02)  # periodic ones due 0.5, 1.0, 1.5 and 2.0 s after the first
    rig.spin_until(lambda: len(rig.states) >= before + 5, timeout_s=1.0)
    got = len(rig.states) - before
    assert got == 4
    assert rig.states[-1]["armed"] is False and rig.states[-1]["flight"] == "landed"


def test_commands_refusals_and_malformed_messages(rig: Rig) -> None:
    rig.tick(0.01)
    bad = rig.send("/bounds_unity", msg("std_msgs/msg/String", data="{oops"))
    assert bad["last_event"]["command"] == "bounds"
    assert bad["last_event"]["result"] == "rejected" and "JSON" in bad["last_event"]["detail"]
    fence = json.dumps({"min": [0, 0, 0], "max": [4, 4, 2.5]})
    assert rig.send("/bounds_unity", msg("std_msgs/msg/String", data=fence))["box_max"][2] == 2.5
    got = rig.send("/setpose_unity", pose(2.0, 2.0, 1.0))
    assert got["last_event"]["detail"] == "Movement needs armed GUIDED"
    assert rig.send("/mode_unity", msg("std_msgs/msg/String", data="GUIDED"))["mode"] == "GUIDED"
    assert rig.send("/arm_unity", msg("std_msgs/msg/Bool", data=True))["armed"] is True
    nan = rig.send("/setpose_unity", pose(math.nan, 2.0, 1.0))
    assert nan["last_event"]["result"] == "rejected" and nan["goal"] is None
    wrong = rig.send("/setpose_unity", pose(2.0, 2.0, 1.0, frame="odom"))
    assert wrong["last_event"]["result"] == "rejected"
    motion = rig.send("/motion_unity", msg("std_msgs/msg/String", data='{"values": [1]}'))
    assert motion["last_event"]["result"] == "rejected"
    rig.age[0] = 1.0
    stale = rig.send("/takeoff_unity", msg("std_msgs/msg/Bool", data=True))
    assert stale["last_event"]["detail"] == "Pose missing, stale, or wrong frame"
    assert stale["safety"] == "Pose missing, stale, or wrong frame"


@pytest.mark.slow
def test_takeoff_goto_and_land_over_topics(rig: Rig) -> None:
    rig.tick(0.01)
    rig.send("/mode_unity", msg("std_msgs/msg/String", data="GUIDED"))
    rig.send("/arm_unity", msg("std_msgs/msg/Bool", data=True))
    up = rig.send("/takeoff_unity", msg("std_msgs/msg/Bool", data=True))
    assert up["operation"] == "takeoff" and up["flight"] == "taking off"
    rig.tick(4.0)
    rig.spin_until(lambda: rig.states[-1]["operation"] == "", timeout_s=2.0)
    assert rig.states[-1]["flight"] == "flying"
    assert any(
        s["last_event"]["command"] == "takeoff" and s["last_event"]["result"] == "confirmed"
        for s in rig.states
    )
    for _ in range(40):  # a 20 Hz setpoint stream for 2 s, then hold
        rig.pubs["/setpose_unity"].publish(pose(2.5, 2.0, 1.0))
        rig.tick(0.05)
    rig.tick(2.0)
    assert np.linalg.norm(np.subtract(rig.autopilot.position(), (2.5, 2.0, 1.0))) < 0.05
    rig.send("/land_unity", msg("std_msgs/msg/Bool", data=True))
    rig.tick(8.0)
    assert rig.spin_until(lambda: rig.states[-1]["flight"] == "landed", timeout_s=2.0)
    assert rig.states[-1]["armed"] is False and rig.states[-1]["mode"] == "LAND"
    assert abs(rig.plant.truth().z_m) < 0.02
