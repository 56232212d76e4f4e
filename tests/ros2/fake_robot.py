"""A scripted stand-in for the robot's graph, for the mission's fault tests (run as a script).

It speaks the topics a mission needs, with made-up motion: the pose starts at ``--start`` and
moves ``--step`` metres along +x per gait cycle (never past ``--stop-x``), over the cycle's
duration; ``/request_angles`` follows each ``/theta_angles`` after its N x 10 ms (times
``--time-scale``); ``/robot_state`` at 10 Hz, ``/state_info`` at 2 Hz, the flight node's inputs
subscribed. Faults: ``--die-at-cycle K`` ends the process at once (no cleanup: as a killed
robot) when cycle K arrives; ``--pause-mocap START:DUR`` stops the pose for DUR seconds START
seconds after the first cycle.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped, TransformStamped
from rclpy.node import Node
from std_msgs.msg import Bool, Empty, Int8MultiArray, Int32, String


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--start", default="1.0,2.0")
    ap.add_argument("--step", type=float, default=0.12)
    ap.add_argument("--stop-x", type=float, default=1.8)
    ap.add_argument("--time-scale", type=float, default=0.3)
    ap.add_argument("--die-at-cycle", type=int, default=0)
    ap.add_argument("--pause-mocap", default="")
    a = ap.parse_args(argv)
    x, y = (float(v) for v in a.start.split(","))
    pause = tuple(float(v) for v in a.pause_mocap.split(":")) if a.pause_mocap else None

    rclpy.init()
    node = Node("fake_robot")
    pose_pub = node.create_publisher(TransformStamped, "/vicon/morphogear", 10)
    req_pub = node.create_publisher(Empty, "/request_angles", 10)
    state_pub = node.create_publisher(String, "/robot_state", 10)
    info_pub = node.create_publisher(String, "/state_info", 10)
    state = {"x": x, "from": x, "to": x, "t0": 0.0, "dur": 0.0, "cycles": 0, "first": None}
    state["busy"] = False

    def on_theta(msg: Int8MultiArray) -> None:
        n = len(msg.data) // 8
        state["cycles"] += 1
        print(f"cycle {state['cycles']} ({n} samples)", flush=True)
        if a.die_at_cycle and state["cycles"] >= a.die_at_cycle:
            os._exit(137)
        now = time.monotonic()
        if state["first"] is None:
            state["first"] = now
        state["from"] = state["x"]
        state["to"] = min(a.stop_x, state["x"] + a.step)
        state["t0"], state["dur"], state["busy"] = now, n * 0.01 * a.time_scale, True

    subs = [
        node.create_subscription(Int8MultiArray, "/theta_angles", on_theta, 10),
        node.create_subscription(Int32, "/trajectory_size", lambda m: None, 10),
        node.create_subscription(PoseStamped, "/setpose_unity", lambda m: None, 10),
    ]
    for name in ("/arm_unity", "/takeoff_unity", "/land_unity"):
        subs.append(node.create_subscription(Bool, name, lambda m: None, 10))
    for name in ("/mode_unity", "/bounds_unity"):
        subs.append(node.create_subscription(String, name, lambda m: None, 10))

    def tick_pose() -> None:
        now = time.monotonic()
        if state["busy"]:
            s = min(1.0, (now - state["t0"]) / max(state["dur"], 1e-6))
            state["x"] = state["from"] + s * (state["to"] - state["from"])
            if s >= 1.0:
                state["busy"] = False
                req_pub.publish(Empty())
        if pause is not None and state["first"] is not None:
            since = now - state["first"]
            if pause[0] <= since < pause[0] + pause[1]:
                return
        msg = TransformStamped()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.header.frame_id = "map"
        msg.transform.translation.x, msg.transform.translation.y = state["x"], y
        msg.transform.translation.z = 0.2
        msg.transform.rotation.w = 1.0
        pose_pub.publish(msg)

    def tick_state() -> None:
        state_pub.publish(String(data=f"Canter,ManualController,{int(state['busy'])}"))

    node.create_timer(0.02, tick_pose)
    node.create_timer(0.1, tick_state)
    node.create_timer(0.5, lambda: info_pub.publish(String(data='{"state": "disarmed"}')))
    print("fake robot up", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        rclpy.spin(node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
