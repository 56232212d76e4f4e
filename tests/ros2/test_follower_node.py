"""The follower on a live ROS 2 graph: a test client publishes the corner points of the 3.6 m
straight line, poses and requests, and checks what comes back (well-formed 8 x 200 cycles,
``initial`` at the end, nothing after ``/stop_mpc``, malformed input dropped)."""

from __future__ import annotations

import math
import time
from typing import Any

import pytest

pytest.importorskip("rclpy")

from rclpy.executors import SingleThreadedExecutor

from morphomove.ros2.follower_node import FollowerNode, FollowerOptions
from morphomove.ros2.follower_setup import follower_gait, follower_settings
from morphomove.ros2.graph import (
    create_publisher,
    create_subscription,
    message_class,
    ros_session,
)
from morphomove.ros2.topics import topic
from morphomove.world.scenario import load_scenario

LINE = [(0.0, 0.0), (3.6, 0.0)]


class Client:
    """The test's side of the graph: publishes what the robot and an operator publish,
    collects what the follower answers."""

    def __init__(self, context: Any) -> None:
        from rclpy.node import Node

        self.node = Node("follower_test_client", context=context)
        names = ("/vicon/morphogear", "/corner_points", "/request_angles", "/stop_mpc")
        self.pubs = {n: create_publisher(self.node, topic(n)) for n in names}
        self.got: dict[str, list[Any]] = {"/theta_angles": [], "/trajectory_size": []}
        self.got["/morphogear_sudo_cmd"] = []
        self.subs = [
            create_subscription(self.node, topic(name), self.got[name].append) for name in self.got
        ]

    def message(self, name: str) -> Any:
        return message_class(topic(name).type_name)()

    def pose(self, x: float, y: float, yaw: float = 0.0) -> None:
        msg = self.message("/vicon/morphogear")
        msg.transform.translation.x, msg.transform.translation.y = x, y
        msg.transform.rotation.z, msg.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.pubs["/vicon/morphogear"].publish(msg)

    def nan_pose(self) -> None:
        msg = self.message("/vicon/morphogear")
        msg.transform.translation.x = math.nan
        msg.transform.rotation.w = 1.0
        self.pubs["/vicon/morphogear"].publish(msg)

    def corners(self, points: list[tuple[float, float]]) -> None:
        from geometry_msgs.msg import Pose

        msg = self.message("/corner_points")
        for x, y in points:
            p = Pose()
            p.position.x, p.position.y = x, y
            msg.poses.append(p)
        self.pubs["/corner_points"].publish(msg)

    def request(self) -> None:
        self.pubs["/request_angles"].publish(self.message("/request_angles"))

    def stop(self) -> None:
        self.pubs["/stop_mpc"].publish(self.message("/stop_mpc"))


@pytest.fixture
def graph(ros_domain):
    """A follower node and a test client, each in a context of its own, matched."""
    scenario = load_scenario("paper-barrier")
    settings = follower_settings(scenario)
    options = FollowerOptions(
        params=scenario.params, gait=follower_gait(scenario.params, settings), settings=settings
    )
    with ros_session() as c1, ros_session() as c2:
        follower = FollowerNode(c1, options)
        client = Client(c2)
        ex1, ex2 = SingleThreadedExecutor(context=c1), SingleThreadedExecutor(context=c2)
        ex1.add_node(follower)
        ex2.add_node(client.node)

        def spin(seconds: float, until: Any = None) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                ex1.spin_once(timeout_sec=0.005)
                ex2.spin_once(timeout_sec=0.005)
                if until is not None and until():
                    return

        def matched() -> bool:
            return all(p.get_subscription_count() > 0 for p in client.pubs.values()) and (
                all(sub.get_publisher_count() > 0 for sub in client.subs)
            )

        spin(10.0, matched)
        assert matched()
        try:
            yield follower, client, spin
        finally:
            ex1.shutdown()
            ex2.shutdown()
            follower.destroy_node()
            client.node.destroy_node()


def _theta_count(client: Client) -> int:
    return len(client.got["/theta_angles"])


def test_corner_points_start_the_walk_and_requests_get_well_formed_cycles(graph):
    follower, client, spin = graph
    client.pose(0.0, 0.0)
    spin(2.0, lambda: follower.pose is not None)
    client.corners(LINE)
    spin(5.0, lambda: _theta_count(client) >= 1)
    assert _theta_count(client) == 1  # the first cycle comes unasked
    client.request()
    spin(5.0, lambda: _theta_count(client) >= 2 and len(client.got["/trajectory_size"]) >= 2)
    assert _theta_count(client) == 2
    assert [m.data for m in client.got["/trajectory_size"]] == [200, 200]
    for msg in client.got["/theta_angles"]:
        data = list(msg.data)
        assert len(data) == 1600
        assert all(-90 <= v <= 30 for v in data)
        assert not msg.layout.dim
    assert follower.decisions[0].lead_in and not follower.decisions[1].lead_in
    assert follower.cycles_sent == 2 and follower.initial_sent == 0
    assert client.got["/morphogear_sudo_cmd"] == []


def test_the_last_corner_reached_sends_initial_and_later_requests_are_ignored(graph):
    follower, client, spin = graph
    client.pose(0.0, 0.0)
    spin(2.0, lambda: follower.pose is not None)
    client.corners(LINE)
    spin(5.0, lambda: _theta_count(client) >= 1)
    client.pose(3.5, 0.02)
    spin(2.0, lambda: follower.pose is not None and follower.pose.x_m > 3.0)
    client.request()
    spin(5.0, lambda: bool(client.got["/morphogear_sudo_cmd"]))
    assert [m.data for m in client.got["/morphogear_sudo_cmd"]] == ["initial"]
    assert follower.initial_sent == 1
    client.request()
    spin(0.5)
    assert _theta_count(client) == 1
    assert len(client.got["/morphogear_sudo_cmd"]) == 1


def test_stop_mpc_stops_the_answers(graph):
    follower, client, spin = graph
    client.pose(0.0, 0.0)
    spin(2.0, lambda: follower.pose is not None)
    client.corners(LINE)
    spin(5.0, lambda: _theta_count(client) >= 1)
    client.stop()
    spin(2.0, lambda: not follower.enabled)
    for _ in range(3):
        client.request()
        spin(0.3)
    assert _theta_count(client) == 1
    assert not follower.enabled


def test_malformed_messages_are_dropped_and_the_follower_goes_on(graph):
    follower, client, spin = graph
    client.nan_pose()
    spin(2.0, lambda: follower.dropped >= 1)
    assert follower.dropped == 1 and follower.pose is None
    client.corners([])
    spin(2.0, lambda: follower.dropped >= 2)
    assert follower.dropped == 2 and not follower.enabled
    client.pose(0.0, 0.0)
    spin(2.0, lambda: follower.pose is not None)
    client.corners(LINE)
    spin(5.0, lambda: _theta_count(client) >= 1)
    assert _theta_count(client) == 1
    client.nan_pose()
    spin(2.0, lambda: follower.dropped >= 3)
    assert follower.pose is not None and follower.pose.x_m == 0.0
