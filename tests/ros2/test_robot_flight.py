"""The robot node flies through the flight node's topics: GUIDED, arm, take off, land, as the
authors' flight node takes them."""

from __future__ import annotations

import json
import threading
import time
from typing import Any

from morphomove.ros2.graph import create_publisher, create_subscription, message_class, ros_session
from morphomove.ros2.robot_node import RobotNode, RobotOptions
from morphomove.ros2.topics import topic
from morphomove.world.scenario import load_scenario


def test_guided_take_off_and_land_through_the_robot_node(ros_domain: int) -> None:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    bool_msg, string_msg = message_class("std_msgs/msg/Bool"), message_class("std_msgs/msg/String")
    options = RobotOptions(
        scenario=load_scenario("paper-barrier"), clock="lockstep", answer_timeout_s=60.0
    )
    with ros_session() as robot_ctx, ros_session() as client_ctx:
        robot = RobotNode(robot_ctx, options, say=lambda _t: None)
        thread = threading.Thread(target=robot.run, daemon=True)
        thread.start()
        node = Node("flight_client", context=client_ctx)
        spinner = SingleThreadedExecutor(context=client_ctx)
        spinner.add_node(node)
        states: list[dict[str, Any]] = []
        create_subscription(node, topic("/state_info"), lambda m: states.append(json.loads(m.data)))
        names = ("/mode_unity", "/arm_unity", "/takeoff_unity", "/land_unity")
        pubs = {name: create_publisher(node, topic(name)) for name in names}

        def spin_until(done: Any, timeout_s: float) -> bool:
            end = time.monotonic() + timeout_s
            while not done() and time.monotonic() < end:
                spinner.spin_once(timeout_sec=0.02)
            return bool(done())

        try:
            assert spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()), 20)
            pubs["/mode_unity"].publish(string_msg(data="GUIDED"))
            assert spin_until(lambda: states and states[-1]["mode"] == "GUIDED", 20)
            pubs["/arm_unity"].publish(bool_msg(data=True))
            assert spin_until(lambda: states[-1]["armed"], 20)
            pubs["/takeoff_unity"].publish(bool_msg(data=True))
            assert spin_until(lambda: robot.twin.plant.truth().z_m > 0.3, 60)
            assert robot.io.flight_owns_rotors()
            pubs["/land_unity"].publish(bool_msg(data=True))
            assert spin_until(lambda: not robot.io.flight_owns_rotors(), 60)
            assert abs(robot.twin.plant.truth().z_m) < 0.05  # back on its legs
        finally:
            robot.stop()
            thread.join(timeout=30)
            robot.close()
            spinner.shutdown(timeout_sec=0.0)
            node.destroy_node()
