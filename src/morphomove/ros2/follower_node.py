"""``morphomove ros2 follower`` as an rclpy node: a drop-in for the authors' ``mpc_node``.

Same endpoints as theirs (:data:`~morphomove.ros2.topics.FOLLOWER_TOPICS`, rclpy's default
QoS), MorphoMove's decisions (:class:`~morphomove.ros2.cycle.FollowerCycle`):

* ``/vicon/morphogear`` (``TransformStamped``): the latest pose is kept (x, y and the yaw,
  read through the configurable :class:`~morphomove.ros2.marker_frame.MarkerFrame`); a pose
  with a NaN or a zero quaternion is logged and dropped.
* ``/corner_points`` (``PoseArray``, metres): starts a walk through them and sends its first
  cycle unasked, as the authors' node does (after the first pose, if none has come yet); an
  empty or non-finite array is logged and dropped.
* ``/request_angles`` (``Empty``): answered with ``/trajectory_size`` (200) then
  ``/theta_angles`` (8 x 200 int8), or, once the last corner is reached, with ``initial`` on
  ``/morphogear_sudo_cmd``; ignored while no walk is on.
* ``/stop_mpc`` (``Empty``): stop answering (until the next ``/corner_points``).

With the default volatile QoS a message published before discovery is lost: a cycle or an
``initial`` whose subscriber is not matched yet waits (checked every 10 ms, up to
:attr:`FollowerOptions.match_timeout_s`) instead of being published into nothing; the callback
never blocks the node's executor for it.

Imports ``rclpy`` (the ``ros2`` extra) at module top: import it only after
:func:`morphomove.ros2.require_rclpy`.
"""

from __future__ import annotations

import array
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from rclpy.context import Context
from rclpy.node import Node

from morphomove.control.commands import BodyPose
from morphomove.errors import MorphoMoveError
from morphomove.gait.params import GaitParams
from morphomove.robot import MorphoGearParams
from morphomove.ros2.cycle import Decision, FollowerCycle, FollowerSettings
from morphomove.ros2.graph import create_publisher, create_subscription, message_class
from morphomove.ros2.marker_frame import MarkerFrame, pose_from_transform
from morphomove.ros2.topics import FOLLOWER_TOPICS

__all__ = ["FollowerNode", "FollowerOptions"]

FLUSH_PERIOD_S = 0.01
"""How often a message waiting for its subscriber's match is retried [s]."""

KEPT_DECISIONS = 100
"""How many of the last decisions a node keeps (a long run's memory stays bounded)."""


@dataclass(frozen=True)
class FollowerOptions:
    """What a :class:`FollowerNode` is built with.

    Attributes
    ----------
    params : the robot
    gait : the canter gait it walks
    settings : the follower's decisions (controller, horizon, bound, corner switch)
    marker_frame : how ``/vicon/morphogear`` maps onto the body pose
    match_timeout_s : how long a cycle or ``initial`` waits for its subscriber's match [s]
    node_name : the node's name (the authors' ``mpc_node``)
    """

    params: MorphoGearParams
    gait: GaitParams
    settings: FollowerSettings
    marker_frame: MarkerFrame = field(default_factory=MarkerFrame)
    match_timeout_s: float = 5.0
    node_name: str = "mpc_node"


LOCKSTEP_GRACE_S = 0.01
"""With a robot run lockstep (a ``/clock`` publisher on the graph), the follower answers this
long after the request [s of wall time] (:meth:`FollowerNode._answer_late`); a real robot's
requests are answered at once."""


class FollowerNode(Node):
    """The follower on the graph of ``context`` (module docstring).

    Attributes
    ----------
    cycle : the decisions (its ``decision_times_s`` are the in-process decision times)
    pose : the latest valid pose (``None`` before the first)
    decisions : the last :data:`KEPT_DECISIONS` decisions sent, in order
    cycles_sent, initial_sent : how many cycles and ``initial`` commands were sent
    dropped : the number of malformed messages dropped
    """

    def __init__(self, context: Context, options: FollowerOptions) -> None:
        super().__init__(options.node_name, context=context)
        self.options = options
        self.cycle = FollowerCycle(options.params, options.gait, options.settings)
        self.pose: BodyPose | None = None
        self.enabled = False
        self.decisions: deque[Decision] = deque(maxlen=KEPT_DECISIONS)
        self.cycles_sent = 0
        self.initial_sent = 0
        self.dropped = 0
        self._pending_corners: list[list[float]] | None = None
        self._queue: list[tuple[Any, list[tuple[Any, Any]], float]] = []
        t = {x.name: x for x in FOLLOWER_TOPICS}
        self._pub_size = create_publisher(self, t["/trajectory_size"])
        self._pub_theta = create_publisher(self, t["/theta_angles"])
        self._pub_cmd = create_publisher(self, t["/morphogear_sudo_cmd"])
        self._int32 = message_class(t["/trajectory_size"].type_name)
        self._int8s = message_class(t["/theta_angles"].type_name)
        self._string = message_class(t["/morphogear_sudo_cmd"].type_name)
        create_subscription(self, t["/vicon/morphogear"], self._on_pose)
        create_subscription(self, t["/corner_points"], self._on_corners)
        create_subscription(self, t["/request_angles"], self._on_request)
        create_subscription(self, t["/stop_mpc"], self._on_stop)
        self._flush_timer = self.create_timer(FLUSH_PERIOD_S, self._flush)
        self._flush_timer.cancel()  # runs only while a message waits (no idle wake-ups)
        self._late_timer = self.create_timer(LOCKSTEP_GRACE_S, self._answer_late)
        self._late_timer.cancel()  # a lockstep robot's answer, after its last poses

    # ------------------------------------------------------------------ callbacks
    def _on_pose(self, msg: Any) -> None:
        tr, rot = msg.transform.translation, msg.transform.rotation
        stamp = msg.header.stamp
        try:
            pose = pose_from_transform(
                stamp.sec + 1e-9 * stamp.nanosec,
                (tr.x, tr.y, tr.z),
                (rot.x, rot.y, rot.z, rot.w),
                self.options.marker_frame,
            )
        except ValueError as exc:
            self._drop("/vicon/morphogear", str(exc))
            return
        self.pose = pose
        if self._pending_corners is not None:
            corners, self._pending_corners = self._pending_corners, None
            self._start(corners)

    def _on_corners(self, msg: Any) -> None:
        corners = [[p.position.x, p.position.y] for p in msg.poses]
        if not corners:
            self._drop("/corner_points", "no corner points")
            return
        if not all(math.isfinite(v) for c in corners for v in c):
            self._drop("/corner_points", "a corner point is not finite")
            return
        self.enabled = True
        if self.pose is None:
            self.get_logger().info(
                f"{len(corners)} corner points; waiting for the first /vicon/morphogear pose"
            )
            self._pending_corners = corners
            return
        self._start(corners)

    def _on_request(self, msg: Any) -> None:
        if not self.enabled or not self.cycle.active:
            return
        if self.count_publishers("/clock") > 0:  # a lockstep robot: its clock stands still
            self._late_timer.reset()
            return
        self._answer()

    def _answer_late(self) -> None:
        """The answer to a lockstep robot's request, :data:`LOCKSTEP_GRACE_S` after it: the
        robot stopped its clock when it asked, so every pose up to then has arrived (a pose
        and the request travel on two topics, in no guaranteed order), and the decision is the
        one the in-process controller makes on the same pose."""
        self._late_timer.cancel()
        if self.enabled and self.cycle.active:
            self._answer()

    def _on_stop(self, msg: Any) -> None:
        self.get_logger().info("/stop_mpc: no more answers until the next /corner_points")
        self.enabled = False
        self._pending_corners = None
        self._queue = [q for q in self._queue if q[0] is not self._pub_theta]
        self.cycle.stop()

    # ------------------------------------------------------------------ the answers
    def _start(self, corners: list[list[float]]) -> None:
        """Begin the walk and send its first cycle unasked."""
        assert self.pose is not None
        self.cycle.start(corners, self.pose)
        self.get_logger().info(f"walking through {len(corners)} corner points")
        self._answer()

    def _answer(self) -> None:
        """One decision from the latest pose, published."""
        pose = self.pose
        if pose is None:  # pragma: no cover - a walk starts only after a pose
            return
        try:
            decision = self.cycle.decide(pose)
        except MorphoMoveError as exc:
            self.get_logger().error(f"no cycle: {exc}; the walk is stopped")
            self.enabled = False
            self.cycle.stop()
            return
        if decision.kind == "cycle":
            size = self._int32()
            size.data = int(self.options.settings.samples)
            theta = self._int8s()
            theta.data = array.array("b", decision.theta.tobytes())
            self._send(self._pub_theta, [(self._pub_size, size), (self._pub_theta, theta)])
            self.cycles_sent += 1
        elif decision.kind == "initial":
            self.get_logger().info("every corner reached: initial")
            cmd = self._string()
            cmd.data = "initial"
            self._send(self._pub_cmd, [(self._pub_cmd, cmd)])
            self.initial_sent += 1
            self.enabled = False
        self.decisions.append(decision)

    def _send(self, gate: Any, messages: list[tuple[Any, Any]]) -> None:
        """Publish ``messages`` (publisher, message) in order now if ``gate`` (the publisher
        whose receiver matters) is matched and nothing waits before them, else queue them."""
        if not self._queue and gate.get_subscription_count() > 0:
            for publisher, msg in messages:
                publisher.publish(msg)
            return
        self._queue.append((gate, messages, time.monotonic() + self.options.match_timeout_s))
        if self._flush_timer.is_canceled():
            self._flush_timer.reset()

    def _flush(self) -> None:
        """Publish the queued messages whose receiver has matched, in order; drop those that
        waited past the timeout."""
        while self._queue:
            gate, messages, deadline = self._queue[0]
            if gate.get_subscription_count() > 0:
                for publisher, msg in messages:
                    publisher.publish(msg)
            elif time.monotonic() > deadline:
                self.get_logger().warning(
                    f"{gate.topic_name}: no subscriber within "
                    f"{self.options.match_timeout_s} s; message dropped"
                )
            else:
                return
            self._queue.pop(0)
        self._flush_timer.cancel()

    def _drop(self, name: str, why: str) -> None:
        """Log and count a malformed message on ``name``."""
        self.dropped += 1
        self.get_logger().warning(
            f"{name}: malformed message dropped ({why})", throttle_duration_sec=1.0
        )
