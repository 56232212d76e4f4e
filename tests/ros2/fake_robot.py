"""A scripted stand-in for the robot's graph, for the mission's tests (run as a script).

It speaks the topics a mission needs, with made-up motion: the pose starts at ``--start`` and
moves ``--step`` metres along +x per gait cycle (never past ``--stop-x``), over the cycle's
duration; ``/request_angles`` follows each ``/theta_angles`` after its N x 10 ms (times
``--time-scale``); ``/robot_state`` at 10 Hz. The flight node is a point that moves to its
setpoints at 0.5 m/s (GUIDED needed to arm, armed to take off; state JSON on ``/state_info``
at 2 Hz). Faults: ``--die-at-cycle K`` ends the process at once (no cleanup, as a killed
robot) when cycle K arrives; ``--pause-mocap START:DUR`` stops the pose for DUR seconds START
seconds after the first cycle. ``--follower``: it is the follower node too: on
``/corner_points`` it walks to the last corner at 0.1 m/s, then says ``initial``.
``--clock``: it publishes ``/clock`` (the seconds since it started) and stamps its poses so.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from typing import Any

import rclpy
from geometry_msgs.msg import PoseArray, PoseStamped, TransformStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Empty, Int8MultiArray, Int32, String

STAND_Z = 0.2
"""The body's height standing [m]."""


class FakeRobot:
    """The scripted robot's state and callbacks (module docstring)."""

    def __init__(self, node: Node, a: argparse.Namespace) -> None:
        self.node, self.a = node, a
        x, y = (float(v) for v in a.start.split(","))
        self.pos = [x, y, STAND_Z]
        self.pause = tuple(float(v) for v in a.pause_mocap.split(":")) if a.pause_mocap else None
        self.cycle = {"from": x, "to": x, "t0": 0.0, "dur": 0.0, "n": 0, "busy": False}
        self.first: float | None = None
        self.fly: dict[str, Any] = {
            "mode": "STABILIZE", "armed": False, "flying": False, "refusal": "", "state": "idle"
        }  # fmt: skip
        self.target = list(self.pos)
        self.pose_pub = node.create_publisher(TransformStamped, "/vicon/morphogear", 10)
        self.req_pub = node.create_publisher(Empty, "/request_angles", 10)
        self.state_pub = node.create_publisher(String, "/robot_state", 10)
        self.info_pub = node.create_publisher(String, "/state_info", 10)
        sub = node.create_subscription
        self.subs = [
            sub(Int8MultiArray, "/theta_angles", self.on_theta, 10),
            sub(Int32, "/trajectory_size", lambda m: None, 10),
            sub(PoseStamped, "/setpose_unity", self.on_setpose, 10),
            sub(Bool, "/arm_unity", self.on_arm, 10),
            sub(Bool, "/takeoff_unity", self.on_takeoff, 10),
            sub(Bool, "/land_unity", self.on_land, 10),
            sub(String, "/mode_unity", self.on_mode, 10),
            sub(String, "/bounds_unity", lambda m: None, 10),
        ]
        self.leg: list[float] | None = None
        if a.follower:
            self.cmd_pub = node.create_publisher(String, "/morphogear_sudo_cmd", 10)
            self.subs.append(sub(PoseArray, "/corner_points", self.on_corners, 10))
        self.t0 = time.monotonic()
        self.clock_pub = node.create_publisher(Clock, "/clock", 10) if a.clock else None
        node.create_timer(0.02, self.tick)
        node.create_timer(0.1, self.tick_state)
        node.create_timer(0.5, lambda: self.info_pub.publish(String(data=json.dumps(self.fly))))

    # ------------------------------------------------------------------ walking
    def on_theta(self, msg: Int8MultiArray) -> None:
        c = self.cycle
        c["n"] += 1
        n = len(msg.data) // 8
        print(f"cycle {c['n']} ({n} samples)", flush=True)
        if self.a.die_at_cycle and c["n"] >= self.a.die_at_cycle:
            os._exit(137)
        now = time.monotonic()
        self.first = now if self.first is None else self.first
        c["from"], c["to"] = self.pos[0], min(self.a.stop_x, self.pos[0] + self.a.step)
        c["t0"], c["dur"], c["busy"] = now, n * 0.01 * self.a.time_scale, True

    def on_corners(self, msg: PoseArray) -> None:
        last = msg.poses[-1].position
        print(f"corners ({len(msg.poses)})", flush=True)
        self.leg = [last.x, last.y]

    def step_leg(self, dt: float) -> None:
        assert self.leg is not None
        d = [self.leg[0] - self.pos[0], self.leg[1] - self.pos[1]]
        dist = (d[0] ** 2 + d[1] ** 2) ** 0.5
        k = min(1.0, 0.1 * dt / dist) if dist > 1e-9 else 1.0
        self.pos[0], self.pos[1] = self.pos[0] + k * d[0], self.pos[1] + k * d[1]
        if k >= 1.0:
            self.leg = None
            self.cmd_pub.publish(String(data="initial"))

    def tick_state(self) -> None:
        busy = int(bool(self.cycle["busy"]))
        self.state_pub.publish(String(data=f"Canter,ManualController,{busy}"))

    # ------------------------------------------------------------------ flying
    def on_mode(self, msg: String) -> None:
        self.fly["mode"] = msg.data

    def on_arm(self, msg: Bool) -> None:
        if msg.data and self.fly["mode"] != "GUIDED":
            self.fly["refusal"] = "arm refused: not GUIDED"
            return
        self.fly["armed"] = bool(msg.data)
        self.fly["state"] = "arm done" if msg.data else "disarmed"

    def on_takeoff(self, msg: Bool) -> None:
        if not self.fly["armed"]:
            self.fly["refusal"] = "take-off refused: not armed"
            return
        self.fly.update(flying=True, state="taking off")
        self.target = [self.pos[0], self.pos[1], STAND_Z + 0.5]

    def on_setpose(self, msg: PoseStamped) -> None:
        if self.fly["flying"]:
            p = msg.pose.position
            self.target = [p.x, p.y, p.z]
            self.fly["state"] = "flying"

    def on_land(self, msg: Bool) -> None:
        if self.fly["flying"]:
            self.fly["state"] = "landing"
            self.target[2] = STAND_Z

    def step_flight(self, dt: float) -> None:
        d = [g - h for g, h in zip(self.target, self.pos, strict=True)]
        dist = sum(v * v for v in d) ** 0.5
        k = min(1.0, 0.5 * dt / dist) if dist > 1e-9 else 0.0
        self.pos = [h + k * v for h, v in zip(self.pos, d, strict=True)]
        if self.fly["state"] == "landing" and self.pos[2] < STAND_Z + 1e-3:
            self.fly.update(flying=False, state="land done")

    # ------------------------------------------------------------------ the pose
    def tick(self) -> None:
        now = time.monotonic()
        c = self.cycle
        if self.fly["flying"]:
            self.step_flight(0.02)
        elif self.leg is not None:
            self.step_leg(0.02)
        elif c["busy"]:
            s = min(1.0, (now - c["t0"]) / max(c["dur"], 1e-6))
            self.pos[0] = c["from"] + s * (c["to"] - c["from"])
            if s >= 1.0:
                c["busy"] = False
                self.req_pub.publish(Empty())
        since = now - self.first if self.first is not None else -1.0
        if self.pause is not None and self.pause[0] <= since < self.pause[0] + self.pause[1]:
            return
        msg = TransformStamped()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        if self.clock_pub is not None:
            sim = now - self.t0
            msg.header.stamp.sec, msg.header.stamp.nanosec = int(sim), int(sim % 1 * 1e9)
            self.clock_pub.publish(Clock(clock=msg.header.stamp))
        msg.header.frame_id = "map"
        t = msg.transform.translation
        t.x, t.y, t.z = self.pos
        msg.transform.rotation.w = 1.0
        self.pose_pub.publish(msg)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--start", default="1.0,2.0")
    ap.add_argument("--step", type=float, default=0.12)
    ap.add_argument("--stop-x", type=float, default=1.8)
    ap.add_argument("--time-scale", type=float, default=0.3)
    ap.add_argument("--die-at-cycle", type=int, default=0)
    ap.add_argument("--pause-mocap", default="")
    ap.add_argument("--follower", action="store_true")
    ap.add_argument("--clock", action="store_true")
    a = ap.parse_args(argv)
    rclpy.init()
    node = Node("fake_robot")
    robot = FakeRobot(node, a)
    print("fake robot up", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        rclpy.spin(robot.node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
