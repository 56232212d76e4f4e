"""The follower drives the robot node between processes: ``morphomove ros2 robot --lockstep``
and ``morphomove ros2 follower`` as subprocesses, and a test client that publishes only the
``/corner_points`` of the 3.6 m straight line, waits for ``initial`` and computes the sideways
error from the poses it received; within 20 % of the in-process figure (the twin walking the
same line with the same seed and controller, as ``experiment paper-table`` runs it).

Needs ``morphomove ros2 robot`` (the robot node's command)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rclpy.executors import SingleThreadedExecutor

from morphomove.mission.experiments import run_experiment
from morphomove.mission.metrics import tracking_metrics
from morphomove.mission.walk_setup import scenario_walk_settings
from morphomove.ros2.graph import create_publisher, create_subscription, message_class, ros_session
from morphomove.ros2.topics import topic
from morphomove.world.scenario import load_scenario

SEED = 0
LINE_M = 3.6
SCENARIO = """\
name: follower-line
description: an empty floor for the 3.6 m straight line
world: {size_m: [6.0, 3.0, 1.5], resolution_m: 0.1}
start: [0.5, 1.5, 0.0]
goal: [4.1, 1.5, 0.0]
"""


def _morphomove(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "morphomove", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


class LineClient:
    """Publishes the corner points once (after the follower's match), records the poses, the
    pose at every request (the cycle ends) and ``initial``."""

    def __init__(self, context: Any) -> None:
        from rclpy.node import Node

        self.node = Node("line_client", context=context)
        self.corner_pub = create_publisher(self.node, topic("/corner_points"))
        self.poses: list[tuple[float, float]] = []
        self.cycle_ends: list[tuple[float, float]] = []
        self.initial = False
        create_subscription(self.node, topic("/vicon/morphogear"), self._on_pose)
        create_subscription(self.node, topic("/request_angles"), self._on_request)
        create_subscription(self.node, topic("/morphogear_sudo_cmd"), self._on_cmd)

    def _on_pose(self, msg: Any) -> None:
        self.poses.append((msg.transform.translation.x, msg.transform.translation.y))

    def _on_request(self, msg: Any) -> None:
        if self.poses:
            self.cycle_ends.append(self.poses[-1])

    def _on_cmd(self, msg: Any) -> None:
        self.initial = self.initial or msg.data == "initial"

    def send_line(self, x0: float, y0: float) -> None:
        from geometry_msgs.msg import Pose

        msg = message_class(topic("/corner_points").type_name)()
        for x in (x0, x0 + LINE_M):
            p = Pose()
            p.position.x, p.position.y = x, y0
            msg.poses.append(p)
        self.corner_pub.publish(msg)


def _stop(proc: subprocess.Popen[str]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


@pytest.mark.slow
def test_the_follower_walks_the_robot_node_down_the_line(ros_domain, tmp_path):
    path = tmp_path / "line.yaml"
    path.write_text(SCENARIO)
    robot = _morphomove(
        "ros2", "robot", str(path), "--seed", str(SEED), "--lockstep", "--duration", "900"
    )
    follower = _morphomove("ros2", "follower", str(path), "--seed", str(SEED))
    try:
        with ros_session() as context:
            client = LineClient(context)
            ex = SingleThreadedExecutor(context=context)
            ex.add_node(client.node)
            end = time.monotonic() + 120
            while not (client.corner_pub.get_subscription_count() > 0 and client.poses):
                assert time.monotonic() < end, "robot or follower not on the graph"
                assert robot.poll() is None and follower.poll() is None
                ex.spin_once(timeout_sec=0.05)
            x0, y0 = client.poses[-1]
            start = load_scenario(path).spec.start
            assert abs(x0 - start[0]) < 0.05 and abs(y0 - start[1]) < 0.05, (
                f"first pose ({x0:.3f}, {y0:.3f}) is not the scenario's start: another robot "
                "on this ROS_DOMAIN_ID?"
            )
            client.send_line(x0, y0)
            end = time.monotonic() + 900
            while not client.initial:
                assert time.monotonic() < end, "no initial from the follower"
                assert robot.poll() is None and follower.poll() is None
                ex.spin_once(timeout_sec=0.05)
            ex.shutdown()
            client.node.destroy_node()
    finally:
        _stop(follower)
        _stop(robot)
    line = np.array([[x0, y0], [x0 + LINE_M, y0]])
    ros = tracking_metrics(client.cycle_ends, client.poses, line)
    scenario = load_scenario(path)
    sim = scenario.spec.simulator
    inproc = run_experiment(
        "straight-line",
        "mpc",
        "twin",
        SEED,
        sim.disturbance,
        scenario.params,
        settings=scenario_walk_settings(scenario),
        sensor=sim.sensor,
        scenario=scenario,
    ).metrics
    assert len(client.cycle_ends) >= 10
    assert abs(ros.rmse_m - inproc.rmse_m) <= 0.2 * inproc.rmse_m
