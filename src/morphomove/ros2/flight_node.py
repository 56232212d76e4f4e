"""The flight node's topics on a live ROS 2 graph, answered by the twin's
:class:`~morphomove.ros2.autopilot.Autopilot`.

:class:`FlightNode` adds to a node the endpoints of the authors' flight node (facts file, "The
real robot's control stack", the ``flight_controller`` row; the table
:data:`~morphomove.ros2.topics.FLIGHT_TOPICS`): it subscribes ``/arm_unity``,
``/takeoff_unity``, ``/land_unity`` (``std_msgs/Bool``), ``/mode_unity`` (``String``),
``/setpose_unity`` (``geometry_msgs/PoseStamped``), ``/setvel_unity`` (``TwistStamped``),
``/bounds_unity`` and ``/motion_unity`` (``String`` JSON), and publishes ``/state_info``
(``String`` JSON) at 2 Hz of the caller's clock (:meth:`FlightNode.publish_due`) and at once
after every event, as the authors' node does.

Each message is checked as the authors' node checks it before the autopilot sees it: poses
and velocities stamped in the ``map`` frame, finite, a quaternion of non-zero norm, a twist
with no roll or pitch rate; ``motion_unity`` an object with ``frame_id``, ``values`` (four
finite numbers), ``is_body_frame`` and ``use_yaw_rate`` (booleans); ``bounds_unity`` a fence
(:meth:`~morphomove.ros2.fence.Fence.from_json`). A malformed message is logged, recorded as
a rejected event in the status, and dropped; no callback raises.

Imports ``rclpy`` (the ``ros2`` extra) through :mod:`~morphomove.ros2.graph`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

from rclpy.node import Node

from morphomove.errors import ParameterError
from morphomove.ros2.autopilot import Autopilot
from morphomove.ros2.fence import Fence
from morphomove.ros2.graph import create_publisher, create_subscription, message_class
from morphomove.ros2.topics import FLIGHT_TOPICS, topic

__all__ = ["STATE_PERIOD_S", "FlightNode", "finite_json", "parse_motion", "yaw_of_quaternion"]

STATE_PERIOD_S = 0.5
"""``/state_info`` period [s] (2 Hz, the authors' node's status timer)."""


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float | None:
    """The heading [rad] of the unit quaternion ``(x, y, z, w)`` normalised (ENU, from the x
    axis); ``None`` for a non-finite or zero one."""
    values = (x, y, z, w)
    if not all(math.isfinite(v) for v in values):
        return None
    n = math.sqrt(sum(v * v for v in values))
    if n < 1e-6:
        return None
    x, y, z, w = (v / n for v in values)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def finite_json(value: Any) -> Any:
    """``value`` with every non-finite float replaced by ``None`` (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value


def parse_motion(text: str, frame_id: str) -> tuple[list[float], bool, bool]:
    """The ``motion_unity`` command ``(values, is_body_frame, use_yaw_rate)`` of ``text``.

    Raises
    ------
    ParameterError
        Not a JSON object, a missing key, flags that are not booleans, ``values`` not four
        finite numbers, or another frame than ``frame_id`` (key ``motion_unity``).
    """
    bad = "needs frame_id, is_body_frame and use_yaw_rate (booleans), four finite values"
    try:
        data = json.loads(text)
        body, rate, values = data["is_body_frame"], data["use_yaw_rate"], data["values"]
        frame = data["frame_id"]
    except (ValueError, TypeError, KeyError) as exc:
        raise ParameterError(f"{bad} ({exc!s})", "motion_unity") from None
    numbers = isinstance(values, list) and len(values) == 4
    numbers = numbers and all(type(v) in (int, float) and math.isfinite(v) for v in values)
    if type(body) is not bool or type(rate) is not bool or not numbers or frame != frame_id:
        raise ParameterError(f"{bad}, in frame {frame_id!r}; got {text!r}", "motion_unity")
    return [float(v) for v in values], body, rate


class FlightNode:
    """The flight node's endpoints on ``node``, answered by ``autopilot`` (module docstring).

    Parameters
    ----------
    node : the rclpy node the subscriptions and the publisher are added to
    autopilot : the twin's flight node and autopilot
    pose_age_s : how old the robot's last published pose is [s]; the autopilot's freshness
        check (0.5 s) reads it
    on_message : called with each message on a flight topic, before it is handled (the robot
        node counts a flight command as a message to the robot and an answer to its request)
    """

    def __init__(
        self,
        node: Node,
        autopilot: Autopilot,
        pose_age_s: Callable[[], float],
        on_message: Callable[[Any], None] | None = None,
    ) -> None:
        self.node = node
        self._on_message = on_message
        self.autopilot = autopilot
        autopilot.pose_age_s = pose_age_s
        self._next_publish_s: float | None = None
        self._published_sequence = -1
        self.publisher = create_publisher(node, topic("/state_info", FLIGHT_TOPICS))
        self._string = message_class("std_msgs/msg/String")
        handlers: dict[str, Callable[[Any], None]] = {
            "/arm_unity": self._on_arm,
            "/mode_unity": self._on_mode,
            "/takeoff_unity": self._on_takeoff,
            "/land_unity": self._on_land,
            "/bounds_unity": self._on_bounds,
            "/setpose_unity": self._on_pose,
            "/setvel_unity": self._on_velocity,
            "/motion_unity": self._on_motion,
        }
        self.subscriptions = [
            create_subscription(node, topic(name, FLIGHT_TOPICS), self._guarded(name, handler))
            for name, handler in handlers.items()
        ]

    # ------------------------------------------------------------------ publishing
    def publish_state(self) -> None:
        """Publish the autopilot's status on ``/state_info`` now (a non-finite number, as a
        diverged state reports, as ``null``)."""
        status = finite_json(self.autopilot.status())
        self._published_sequence = status["last_event"]["sequence"]
        self.publisher.publish(self._string(data=json.dumps(status, allow_nan=False)))

    def publish_due(self, now_s: float) -> None:
        """Publish ``/state_info`` when :data:`STATE_PERIOD_S` of the caller's clock
        ``now_s`` [s] has passed since the last periodic one, or when an event (a take-off
        confirmed, a flight ended) happened since the last one; first the node's 20 Hz checks
        when the rotors are off (``Autopilot.supervise``)."""
        self.autopilot.supervise()
        due = self._next_publish_s
        if due is None or now_s >= due - 1e-9:
            on_time = due is not None and now_s - due < STATE_PERIOD_S
            self._next_publish_s = (due if on_time and due is not None else now_s) + STATE_PERIOD_S
            self.publish_state()
        elif self.autopilot.last_event.sequence != self._published_sequence:
            self.publish_state()

    # ------------------------------------------------------------------ callbacks
    def _guarded(self, name: str, handler: Callable[[Any], None]) -> Callable[[Any], None]:
        """``handler`` that logs and drops what it cannot take, then publishes the status."""

        def callback(msg: Any) -> None:
            if self._on_message is not None:
                self._on_message(msg)
            try:
                handler(msg)
            except Exception as exc:  # a callback must never take the node down
                self.node.get_logger().error(f"{name}: dropped a message: {exc}")
                self.autopilot.refuse(name.strip("/").removesuffix("_unity"), str(exc))
            try:
                self.publish_state()
            except Exception as exc:
                self.node.get_logger().error(f"/state_info: not published: {exc}")

        return callback

    def _log(self, topic_name: str, result: Any) -> None:
        if result.refused:
            self.node.get_logger().info(f"{topic_name}: {result.command} refused: {result.detail}")

    def _malformed(self, topic_name: str, command: str, detail: str) -> None:
        self.node.get_logger().warning(f"{topic_name}: dropped a malformed message: {detail}")
        self.autopilot.refuse(command, detail)

    def _on_arm(self, msg: Any) -> None:
        self._log("/arm_unity", self.autopilot.arm(bool(msg.data)))

    def _on_mode(self, msg: Any) -> None:
        self._log("/mode_unity", self.autopilot.set_mode(str(msg.data)))

    def _on_takeoff(self, msg: Any) -> None:
        if msg.data:
            self._log("/takeoff_unity", self.autopilot.takeoff())

    def _on_land(self, msg: Any) -> None:
        if msg.data:
            self._log("/land_unity", self.autopilot.land())

    def _on_bounds(self, msg: Any) -> None:
        try:
            fence = Fence.from_json(str(msg.data), self.autopilot.fence.margin_m)
        except ParameterError as exc:
            self._malformed("/bounds_unity", "bounds", str(exc))
            return
        self._log("/bounds_unity", self.autopilot.set_fence(fence))

    def _frame_ok(self, msg: Any) -> bool:
        return bool(msg.header.frame_id == self.autopilot.params.frame_id)

    def _on_pose(self, msg: Any) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        target = (float(p.x), float(p.y), float(p.z))
        yaw = yaw_of_quaternion(float(q.x), float(q.y), float(q.z), float(q.w))
        if self.autopilot.operation or self.autopilot.motion_reason():
            self._log("/setpose_unity", self.autopilot.set_position(target, 0.0))
            return
        if not self._frame_ok(msg) or yaw is None or not all(math.isfinite(v) for v in target):
            self._malformed(
                "/setpose_unity", "position", "Invalid frame, quaternion or target bounds"
            )
            return
        self._log("/setpose_unity", self.autopilot.set_position(target, yaw))

    def _on_velocity(self, msg: Any) -> None:
        lin, ang = msg.twist.linear, msg.twist.angular
        v = (float(lin.x), float(lin.y), float(lin.z))
        w = (float(ang.x), float(ang.y), float(ang.z))
        if self.autopilot.operation or self.autopilot.motion_reason():
            self._log("/setvel_unity", self.autopilot.set_velocity(v, 0.0))
            return
        finite = all(math.isfinite(x) for x in (*v, *w))
        if not self._frame_ok(msg) or not finite or w[0] != 0.0 or w[1] != 0.0:
            self._malformed(
                "/setvel_unity", "velocity", "Need ENU linear velocity and yaw rate only"
            )
            return
        self.autopilot.set_velocity(v, w[2])

    def _on_motion(self, msg: Any) -> None:
        try:
            values, body, rate = parse_motion(str(msg.data), self.autopilot.params.frame_id)
        except ParameterError as exc:
            self._malformed("/motion_unity", "velocity", str(exc))
            return
        self._log("/motion_unity", self.autopilot.set_motion(values, body, rate))
