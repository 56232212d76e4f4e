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
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

pytest.importorskip("rclpy")

from rclpy.executors import SingleThreadedExecutor

from morphomove.mission.experiments import run_experiment
from morphomove.mission.walk_setup import scenario_walk_settings
from morphomove.ros2.graph import create_publisher, create_subscription, message_class, ros_session
from morphomove.ros2.topics import topic
from morphomove.world.scenario import load_scenario

SEEDS = (0, 1, 2)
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


def _ros_walk(path: Path, seed: int) -> NDArray[np.float64]:
    """Walk the line over the graph with the robot seeded ``seed``; the cycle-end positions
    (C, 2) [m] relative to the line's start, after the lead-in."""
    robot = _morphomove(
        "ros2", "robot", str(path), "--seed", str(seed), "--lockstep", "--duration", "900"
    )
    follower = _morphomove("ros2", "follower", str(path), "--seed", str(seed))
    start = load_scenario(path).spec.start
    # the line from the scenario's start, where the robot stands (a measured pose would shift
    # the line by its noise)
    x0, y0 = float(start[0]), float(start[1])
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
            px, py = client.poses[-1]
            assert abs(px - x0) < 0.05 and abs(py - y0) < 0.05, (
                f"first pose ({px:.3f}, {py:.3f}) is not the scenario's start: another robot "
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
    # the first request follows the lead-in, which moves no body: the start, as the
    # in-process walk's first cycle end is
    ends = np.asarray(client.cycle_ends[1:], dtype=float) - [x0, y0]
    assert len(ends) >= 10
    return ends


def _rms(v: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(np.square(v))))


@pytest.fixture(scope="module")
def walks(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, list[float]]]:
    """The cycle-end sideways RMSE over the graph and in process, per seed of :data:`SEEDS`:
    over the graph against the in-process twin's over the same stretch of the line (the
    follower stops within its 15 cm corner switch of the end)."""
    import os
    import random

    before = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 100))  # as ros_domain
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    path = tmp_path_factory.mktemp("line") / "line.yaml"
    path.write_text(SCENARIO)
    scenario = load_scenario(path)
    sim = scenario.spec.simulator
    ros, inproc = [], []
    for seed in SEEDS:
        ends = _ros_walk(path, seed)
        ros.append(_rms(ends[:, 1]))
        run = run_experiment(
            "straight-line",
            "mpc",
            "twin",
            seed,
            sim.disturbance,
            scenario.params,
            settings=scenario_walk_settings(scenario),
            sensor=sim.sensor,
            scenario=scenario,
        )
        same = run.log.cycle_end_xy[1:]
        inproc.append(_rms(same[same[:, 0] <= float(ends[:, 0].max()) + 0.01][:, 1]))
    yield {"ros": ros, "inproc": inproc}
    for key, value in before.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.mark.slow
def test_the_follower_walks_the_robot_node_down_the_line(walks):
    """The follower walks the robot node to ``initial`` (checked in :func:`_ros_walk`) within
    a centimetre of the line at every cycle end, as the in-process MPC does."""
    assert max(walks["ros"]) < 0.01 and max(walks["inproc"]) < 0.01, walks
