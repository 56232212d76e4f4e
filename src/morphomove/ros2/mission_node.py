"""The mission's ROS 2 node: its endpoints on the robot's graph, what it last heard, its clocks.

:class:`MissionNode` speaks the real robot's topics from the mission's side
(:mod:`~morphomove.ros2.topics`): it publishes gait cycles to the executor (``/trajectory_size``,
``/theta_angles``, ``/morphogear_sudo_cmd``), commands to the flight node (the ``*_unity``
topics), ``/corner_points`` and ``/stop_mpc`` to a separate follower; it listens to the motion
capture (``/vicon/morphogear``), the executor (``/request_angles``, ``/robot_state``), the
flight node (``/state_info``) and a follower's ``initial``. Every callback only stores what
came; a malformed message (NaN pose, unparsable text) is logged and dropped, never raised.

Two clocks:

* :meth:`MissionNode.clock_s`, the node's ROS clock: with ``use_sim_time`` (the robot runs
  ``--lockstep`` and publishes ``/clock``; :meth:`MissionNode.follow_robot_clock` switches to
  it when it finds a ``/clock`` publisher) the robot's simulated time, else the system time.
  Pose times and the flight's setpoint pacing use it, so a lockstep run is timed as the robot
  lives it;
* :meth:`MissionNode.wall_s`, the monotonic wall clock: when each message *arrived*, for the
  watchdogs (:mod:`~morphomove.ros2.watchdog`): a robot that stops publishing also stops its
  ``/clock``, so liveness cannot be judged on sim time.

Imports ``rclpy`` (the ``ros2`` extra) at module top.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from morphomove.control.commands import BodyPose
from morphomove.ros2.flight_link import FlightStatus, parse_state_info
from morphomove.ros2.graph import create_publisher, create_subscription
from morphomove.ros2.topics import FLIGHT_TOPICS, topic
from morphomove.rotations import euler_zyx, quat_to_rotation

__all__ = ["NODE_NAME", "MissionNode", "StampedPose"]

NODE_NAME = "morphomove_mission"
"""The node's name on the graph."""

POSE_TOPIC = "/vicon/morphogear"
"""The motion-capture topic the mission decides from."""

_OUT = (
    "/theta_angles",
    "/trajectory_size",
    "/morphogear_sudo_cmd",
    "/stop_mpc",
    "/corner_points",
    *(t.name for t in FLIGHT_TOPICS if t.direction == "in"),
)
"""Every topic the mission node publishes (the executor's, the follower's, the flight node's
inputs)."""


@dataclass(frozen=True)
class StampedPose:
    """A measured pose as it arrived.

    Attributes
    ----------
    stamp_s : the message's header stamp [s] (the robot's clock)
    wall_s : when it arrived (:meth:`MissionNode.wall_s`) [s]
    x_m, y_m, z_m : position in the mocap frame [m]
    yaw_rad, roll_rad, pitch_rad : attitude [rad] (``Rz(yaw) Ry(pitch) Rx(roll)``)
    """

    stamp_s: float
    wall_s: float
    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    roll_rad: float
    pitch_rad: float

    def body_pose(self, t0_s: float, z0_m: float, yaw_offset_rad: float = 0.0) -> BodyPose:
        """The pose in plan coordinates: time from ``t0_s``, height above ``z0_m`` (the
        standing height), yaw less the marker frame's ``yaw_offset_rad``."""
        yaw = math.remainder(self.yaw_rad - yaw_offset_rad, math.tau)
        return BodyPose(
            self.stamp_s - t0_s, self.x_m, self.y_m, self.z_m - z0_m, yaw, self.roll_rad,
            self.pitch_rad,
        )  # fmt: skip


def pose_of_transform(msg: Any, wall_s: float) -> StampedPose | None:
    """A ``TransformStamped`` as a :class:`StampedPose`; ``None`` for a non-finite or
    zero-norm one (to be dropped)."""
    tr, q = msg.transform.translation, msg.transform.rotation
    values = (tr.x, tr.y, tr.z, q.w, q.x, q.y, q.z)
    if not all(math.isfinite(v) for v in values):
        return None
    norm = math.sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z)
    if norm < 1e-9:
        return None
    yaw, roll, pitch = euler_zyx(quat_to_rotation([q.w / norm, q.x / norm, q.y / norm, q.z / norm]))
    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    return StampedPose(stamp, wall_s, tr.x, tr.y, tr.z, yaw, roll, pitch)


class MissionNode:
    """The mission's node on the graph (module docstring).

    Parameters
    ----------
    context : the rclpy context (:func:`~morphomove.ros2.graph.ros_session`)
    use_sim_time : follow the robot's ``/clock`` (it runs lockstep)
    """

    def __init__(self, context: Context, *, use_sim_time: bool = False) -> None:
        self.node = Node(
            NODE_NAME,
            context=context,
            parameter_overrides=[Parameter("use_sim_time", Parameter.Type.BOOL, use_sim_time)],
        )
        self.use_sim_time = use_sim_time
        self.executor = SingleThreadedExecutor(context=context)
        """The node's own executor, in its context (rclpy's global one lives in the default
        context, which a session of its own never initialises)."""
        self.executor.add_node(self.node)
        self.pub = {name: create_publisher(self.node, topic(name)) for name in _OUT}
        self.poses: list[StampedPose] = []
        """Every pose received, in order of arrival."""
        self.requests: list[float] = []
        """Arrival times of every ``/request_angles`` [wall s]."""
        self.robot_state = ""
        self.robot_state_wall_s = -math.inf
        self.flight = FlightStatus()
        self.flight_wall_s = -math.inf
        self.commands: list[str] = []
        """Every ``/morphogear_sudo_cmd`` heard (a follower's ``initial``)."""
        self.dropped = 0
        self._subs = [
            create_subscription(self.node, topic(POSE_TOPIC), self._on_pose),
            create_subscription(self.node, topic("/request_angles"), self._on_request),
            create_subscription(self.node, topic("/robot_state"), self._on_robot_state),
            create_subscription(self.node, topic("/state_info"), self._on_state_info),
            create_subscription(self.node, topic("/morphogear_sudo_cmd"), self._on_command),
        ]

    # ------------------------------------------------------------------ clocks
    def clock_s(self) -> float:
        """The node's ROS clock [s] (sim time with ``use_sim_time``, module docstring)."""
        return float(self.node.get_clock().now().nanoseconds) * 1e-9

    @staticmethod
    def wall_s() -> float:
        """The monotonic wall clock [s]."""
        return time.monotonic()

    def follow_robot_clock(self) -> bool:
        """Switch to sim time if someone publishes ``/clock`` (a robot run lockstep) and the
        node does not follow it yet; whether it does now."""
        if not self.use_sim_time and self.node.count_publishers("/clock") > 0:
            self.node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
            self.use_sim_time = True
        return self.use_sim_time

    def stamp(self) -> Any:
        """The node's clock now as a ``builtin_interfaces/Time``."""
        return self.node.get_clock().now().to_msg()

    # ------------------------------------------------------------------ callbacks
    def _drop(self, what: str) -> None:
        self.dropped += 1
        self.node.get_logger().warning(f"dropped a malformed {what} message")

    def _on_pose(self, msg: Any) -> None:
        pose = pose_of_transform(msg, self.wall_s())
        if pose is None:
            self._drop(POSE_TOPIC)
            return
        if self.poses and pose.stamp_s == self.poses[-1].stamp_s:
            # the same measurement again (a lockstep robot's clock standing still while it
            # waits for an answer): the robot is alive, the trace gets no second sample
            self.poses[-1] = pose
            return
        self.poses.append(pose)

    def _on_request(self, _msg: Any) -> None:
        self.requests.append(self.wall_s())

    def _on_robot_state(self, msg: Any) -> None:
        self.robot_state, self.robot_state_wall_s = str(msg.data), self.wall_s()

    def _on_state_info(self, msg: Any) -> None:
        self.flight, self.flight_wall_s = parse_state_info(str(msg.data)), self.wall_s()

    def _on_command(self, msg: Any) -> None:
        self.commands.append(str(msg.data))

    # ------------------------------------------------------------------ spinning
    def spin_once(self, timeout_s: float = 0.005) -> None:
        """Process the callbacks that are due, waiting at most ``timeout_s`` [s]."""
        self.executor.spin_once(timeout_sec=timeout_s)

    @property
    def latest(self) -> StampedPose | None:
        """The latest pose received (``None``: none yet)."""
        return self.poses[-1] if self.poses else None

    # ------------------------------------------------------------------ the graph
    def missing(self, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> list[str]:
        """The topics of ``inputs`` nobody publishes and of ``outputs`` nobody subscribes to
        (``outputs`` among the node's own publishers)."""
        absent = [n for n in inputs if self.node.count_publishers(n) == 0]
        absent += [n for n in outputs if self.pub[n].get_subscription_count() == 0]
        return absent

    def send(self, name: str, msg: Any, *, timeout_s: float = 5.0) -> bool:
        """Publish a one-shot ``msg`` on ``name`` once a subscriber is matched (waiting at
        most ``timeout_s`` [s]); whether one was."""
        pub = self.pub[name]
        end = self.wall_s() + timeout_s
        while pub.get_subscription_count() == 0 and self.wall_s() < end:
            self.spin_once(0.01)
        pub.publish(msg)
        return bool(pub.get_subscription_count())

    def publish(self, name: str, msg: Any) -> None:
        """Publish a stream message (a setpoint) on ``name`` without waiting."""
        self.pub[name].publish(msg)

    def close(self) -> None:
        """Destroy the node (its endpoints leave the graph) and its executor."""
        self.executor.remove_node(self.node)
        self.executor.shutdown(timeout_sec=0.1)
        self.node.destroy_node()
