"""The robot node live on a ROS 2 graph: the twin in one rclpy context (a thread), a test
client in another, as the real robot's nodes would talk to it."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from morphomove.control.commands import WalkCommand
from morphomove.ros2.graph import create_publisher, create_subscription, ros_session
from morphomove.ros2.joints import pack_theta
from morphomove.ros2.robot_node import RobotNode, RobotOptions
from morphomove.ros2.topics import topic
from morphomove.sim.twin.command_path import executor_samples
from morphomove.sim.twin.walk import walk_schedule
from morphomove.world.scenario import load_scenario


class Client:
    """A test node: what it received on each topic, and publishers."""

    def __init__(self, context: Any) -> None:
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        self.node = Node("test_client", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.got: dict[str, list[Any]] = {}
        for name in (
            "/request_angles",
            "/angles_control_mg",
            "/robot_state",
            "/vicon/morphogear",
            "/clock",
            "/joint_states",
        ):
            self.got[name] = []
            create_subscription(self.node, topic(name), self._keep(name))
        self.theta = create_publisher(self.node, topic("/theta_angles"))
        self.angles = create_publisher(self.node, topic("/angles_control"))

    def _keep(self, name: str) -> Any:
        return lambda msg: self.got[name].append(msg)

    def spin_until(self, done: Any, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > end:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def spin_for(self, duration_s: float) -> None:
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def matched(self, publisher: Any, timeout_s: float, count: int = 1) -> bool:
        return self.spin_until(lambda: publisher.get_subscription_count() >= count, timeout_s)

    def clock_s(self) -> float:
        c = self.got["/clock"][-1].clock
        return float(c.sec + c.nanosec * 1e-9)


@pytest.fixture
def robot_and_client(
    ros_domain: int, request: pytest.FixtureRequest
) -> Iterator[tuple[RobotNode, Client]]:
    options = RobotOptions(
        scenario=load_scenario("paper-barrier"),
        clock="lockstep",
        answer_timeout_s=30.0,
        gait_executor=getattr(request, "param", True),
    )
    with ros_session() as robot_ctx, ros_session() as client_ctx:
        robot = RobotNode(robot_ctx, options, say=lambda _t: None)
        client = Client(client_ctx)
        thread = threading.Thread(target=robot.run, daemon=True)
        thread.start()
        try:
            yield robot, client
        finally:
            robot.stop()
            thread.join(timeout=30)
            robot.close()
            client.executor.shutdown(timeout_sec=0.0)
            client.node.destroy_node()
        assert not thread.is_alive()


def test_a_cycle_is_played_and_answered_with_a_request(
    robot_and_client: tuple[RobotNode, Client],
) -> None:
    robot, client = robot_and_client
    assert client.matched(client.theta, 10.0) and client.matched(client.angles, 10.0)
    # malformed messages first: logged, dropped, the node goes on
    from std_msgs.msg import Int8MultiArray

    client.theta.publish(Int8MultiArray(data=[1, 2, 3, 4, 5, 6, 7]))
    client.angles.publish(Int8MultiArray(data=[0] * 5))
    assert client.spin_until(lambda: len(robot.dropped) >= 2, 10.0)
    assert any("/theta_angles" in d for d in robot.dropped)
    assert any("/angles_control" in d for d in robot.dropped)
    assert robot.executor is not None and robot.executor.cycles_received == 0
    # one cycle of the twin's own gait, sent unasked
    plant = robot.twin.plant
    steps = np.full(4, 0.08)
    sched = walk_schedule(WalkCommand(steps, final=False), None, plant.params, plant.gait)
    samples = executor_samples(sched, plant.config.executor)
    x0 = robot.twin.plant.truth().x_m
    client.theta.publish(Int8MultiArray(data=[int(v) for v in pack_theta(samples)]))
    assert client.spin_until(lambda: client.got["/request_angles"], 120.0)
    assert robot.executor.cycles_received == 1
    # the robot walked forward
    assert client.spin_until(lambda: client.got["/vicon/morphogear"], 5.0)
    x = client.got["/vicon/morphogear"][-1].transform.translation.x
    assert x - x0 > 0.1
    # lockstep: after the request the clock stops (the answer never comes here)
    client.spin_for(0.3)
    frozen = client.clock_s()
    client.spin_for(0.5)
    assert client.clock_s() == pytest.approx(frozen)
    # the command array: 12 whole degrees at 20 Hz of sim time
    mg = client.got["/angles_control_mg"]
    assert all(len(m.data) == 12 for m in mg)
    first_clock = client.got["/clock"][0].clock
    elapsed = frozen - (first_clock.sec + first_clock.nanosec * 1e-9)
    assert len(mg) == pytest.approx(20 * elapsed, abs=3)
    femurs = {int(np.int8(m.data[4])) for m in mg}
    assert len(femurs) > 5  # the cycle's samples reached the stm layer
    states = [m.data for m in client.got["/robot_state"]]
    assert states[0] == "Trot,ManualController,0"  # idle before the cycle
    assert "Trot,ManualController,1" in states  # busy while it played
    assert not robot.executor.busy
    js = client.got["/joint_states"][-1]
    assert list(js.name) == list(robot.twin.joint_names) and len(js.position) == 12


@pytest.mark.parametrize("robot_and_client", [False], indirect=True)
def test_without_the_executor_the_stm_layer_takes_an_external_executors_angles(
    robot_and_client: tuple[RobotNode, Client],
) -> None:
    from std_msgs.msg import Int8MultiArray

    robot, client = robot_and_client
    assert robot.executor is None
    mg = create_publisher(client.node, topic("/angles_control_mg"))
    assert client.matched(mg, 10.0, count=2)  # the client's own subscription and the robot's
    angles = [0, 0, 0, 0, -30, -31, -32, -33, -60, -61, -62, -63]
    mg.publish(Int8MultiArray(data=angles))
    assert client.spin_until(lambda: robot.twin.stm.updates >= 1, 10.0)
    # FR, BR, BL, FL in each group: the package's front right is limb 3, front left limb 0
    assert robot.twin.stm.angles_deg[3].tolist() == [0, -30, -60]
    assert robot.twin.stm.angles_deg[0].tolist() == [0, -33, -63]
    # nobody publishes the executor's topics (the client itself subscribes to them)
    assert client.node.count_publishers("/request_angles") == 0
    assert client.node.count_publishers("/robot_state") == 0
    assert client.node.count_subscribers("/theta_angles") == 0
