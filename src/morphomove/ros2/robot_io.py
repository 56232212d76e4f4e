"""The robot node's endpoints: every subscription and publisher of ``morphomove ros2 robot``,
built from :mod:`morphomove.ros2.topics`, and what each does with a message.

Subscriptions hand their message to the stm layer or the gait executor at the current sim
time; a malformed one (an angle array of the wrong length, a ``/theta_angles`` that is not
8 x N values) is logged and dropped (:meth:`RobotNode.drop
<morphomove.ros2.robot_node.RobotNode.drop>`). With the gait executor on, the node publishes
``/angles_control_mg`` itself (the executor's 20 Hz output, handed to its own stm layer
in-process) and does not subscribe to it; with ``--no-gait-executor`` it subscribes to it (an
external executor's output) and serves no executor topic.

Stamps: sim time with ``lockstep`` (the ``/clock`` the node publishes); with ``realtime`` the
wall clock's epoch time of the sim instant (sim time runs at the wall clock's pace), so that a
node without ``use_sim_time`` reads fresh stamps.

The flight node is the flight module's (``morphomove.ros2.autopilot``,
``morphomove.ros2.flight_node``); without it the node logs ``flight node not available`` and
serves no flight topic.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from morphomove.record.urdf import robot_urdf
from morphomove.ros2 import conventions as conv
from morphomove.ros2.autopilot import Autopilot
from morphomove.ros2.executor import GaitExecutor
from morphomove.ros2.fence import Fence
from morphomove.ros2.flight_node import FlightNode
from morphomove.ros2.graph import create_publisher, create_subscription, message_class
from morphomove.ros2.mocap import MocapPose
from morphomove.ros2.robot_twin import RobotTwin
from morphomove.ros2.topics import topic

__all__ = [
    "DIAGNOSTICS_PERIOD_S",
    "JOINT_STATES_PERIOD_S",
    "MAP_FRAME",
    "MARKER_CHILD_FRAME",
    "ROBOT_STATE_PERIOD_S",
    "RobotHost",
    "RobotIO",
]

ROBOT_STATE_PERIOD_S = 0.1
"""``/robot_state`` every this [s] (10 Hz, the executor's)."""

JOINT_STATES_PERIOD_S = 0.02
"""``/joint_states`` every this [s] (50 Hz)."""

DIAGNOSTICS_PERIOD_S = 1.0
"""``/diagnostics`` every this [s]."""

MAP_FRAME = "map"
"""The world frame of the published poses (ENU)."""

MARKER_CHILD_FRAME = "morphogear"
"""The child frame of ``/vicon/morphogear`` (the rigid body's name)."""

GAIT_FIELD = "Trot"
"""The gait of ``/robot_state``: the executor's selected gait, which the cycles it plays from
``/theta_angles`` never change (``Trot`` at start, as its source has it)."""

MODE_FIELD = "ManualController"
"""The mode of ``/robot_state`` (the executor's start mode)."""


PoseStamped: Any = message_class("geometry_msgs/msg/PoseStamped")
TransformStamped: Any = message_class("geometry_msgs/msg/TransformStamped")
Empty: Any = message_class("std_msgs/msg/Empty")
Int8MultiArray: Any = message_class("std_msgs/msg/Int8MultiArray")
String: Any = message_class("std_msgs/msg/String")


class RobotHost(Protocol):
    """What the endpoints need of the node they serve
    (:class:`~morphomove.ros2.robot_node.RobotNode`)."""

    node: Any
    twin: RobotTwin
    executor: GaitExecutor | None
    options: Any
    say: Callable[[str], None]

    @property
    def now_s(self) -> float:
        """The sim time [s]."""
        ...

    def received(self) -> None:
        """A message reached the robot."""
        ...

    def drop(self, text: str) -> None:
        """Log and count a malformed message."""
        ...


class _Due:
    """A periodic publication on sim time."""

    def __init__(self, period_s: float, start_s: float) -> None:
        self.period_s, self.next_s = period_s, start_s

    def __call__(self, now_s: float) -> bool:
        if now_s + 1e-9 < self.next_s:
            return False
        while self.next_s <= now_s + 1e-9:
            self.next_s += self.period_s
        return True


class RobotIO:
    """The endpoints of ``robot`` (module docstring).

    Parameters
    ----------
    robot : the node they serve
    lockstep : the sim clock is published and stamps are sim time
    """

    def __init__(self, robot: RobotHost, *, lockstep: bool) -> None:
        self.robot = robot
        self.node = node = robot.node
        self.lockstep = lockstep
        self.callbacks = 0
        self._last_answer_s = -np.inf
        self._last_pose_s: float | None = None
        self._last_pose: MocapPose | None = None
        now = robot.twin.clock_s
        self._t0, self._epoch0 = now, time.time()
        self._wall_diag = (time.monotonic(), now)
        self._state_due = _Due(ROBOT_STATE_PERIOD_S, now)
        self._joints_due = _Due(JOINT_STATES_PERIOD_S, now)
        self._diag_due = _Due(DIAGNOSTICS_PERIOD_S, now)
        self._rtf = 0.0
        self._mocap_on = True
        pub = {
            name: create_publisher(node, topic(name))
            for name in (
                "/vicon/morphogear",
                "/mavros/vision_pose/pose",
                "/joint_states",
                "/robot_description",
                "/diagnostics",
            )
        }
        self._pub = pub
        if lockstep:
            pub["/clock"] = create_publisher(node, topic("/clock"))
        self._subscribe("/angles_control", self._on_angles)
        self._subscribe("/speed", lambda m: robot.twin.stm.take_speed(m.data))
        self._subscribe("/wrist", lambda m: robot.twin.stm.take_wrist(m.data))
        if robot.executor is not None:
            for name in ("/request_angles", "/robot_state", "/angles_control_mg"):
                pub[name] = create_publisher(node, topic(name))
            self._subscribe("/theta_angles", self._on_theta)
            self._subscribe("/trajectory_size", self._on_size)
            self._subscribe("/morphogear_sudo_cmd", self._on_command)
        else:
            self._subscribe("/angles_control_mg", self._on_angles_mg)
        self.flight: Any = None
        self.autopilot: Any = None
        self._start_flight()
        if conv.tf_available():  # pragma: no cover - tf2_msgs is not among the wheels
            robot.say("tf2_msgs imports, but /tf is left to robot_state_publisher here")
        else:
            robot.say(conv.TF_UNAVAILABLE)

    # ------------------------------------------------------------------ subscriptions
    def _subscribe(self, name: str, handle: Any) -> None:
        def callback(msg: Any) -> None:
            self.callbacks += 1
            self.robot.received()
            try:
                handle(msg)
            except (ValueError, TypeError) as exc:
                self.robot.drop(f"{name}: {exc}")

        create_subscription(self.node, topic(name), callback)

    def _on_angles(self, msg: Any) -> None:
        self.robot.twin.stm.take_angles(msg.data, "/angles_control")

    def _on_angles_mg(self, msg: Any) -> None:
        self.robot.twin.stm.take_angles(msg.data, "/angles_control_mg")

    def _on_theta(self, msg: Any) -> None:
        ex = self.robot.executor
        assert ex is not None
        ex.receive_cycle(np.asarray(msg.data, dtype=np.int64), self.robot.now_s)
        self._last_answer_s = self.robot.now_s

    def _on_size(self, msg: Any) -> None:
        # the authors' executor never starts this listener: accepted, no effect
        if int(msg.data) <= 0:
            raise ValueError(f"trajectory size must be positive, got {int(msg.data)}")

    def _on_command(self, msg: Any) -> None:
        ex = self.robot.executor
        assert ex is not None
        ex.receive_command(str(msg.data), self.robot.now_s)
        self._last_answer_s = self.robot.now_s

    def _flight_command(self, _msg: Any) -> None:
        self.robot.received()
        self._last_answer_s = self.robot.now_s

    def answered_since(self, t_s: float) -> bool:
        """Whether a cycle, an executor command or a flight command arrived at or after sim
        time ``t_s``."""
        return bool(self._last_answer_s >= t_s - 1e-9)

    def give_up_waiting(self) -> None:
        """The lockstep wait for an answer ended without one: count it as answered."""
        self._last_answer_s = self.robot.now_s

    # ------------------------------------------------------------------ flight
    def _start_flight(self) -> None:
        twin = self.robot.twin
        fence = Fence.from_world(self.robot.options.scenario.spec.world)
        self.autopilot = Autopilot(twin.plant, fence)
        # a flight command is a first message to a lockstep robot, and an answer to its
        # request too (the mission flies on instead of walking)
        self.flight = FlightNode(
            self.node, self.autopilot, pose_age_s=self.pose_age_s, on_message=self._flight_command
        )

    @property
    def pose_published(self) -> bool:
        """Whether a mocap pose has been published."""
        return self._last_pose_s is not None

    def pose_age_s(self) -> float:
        """Sim time since the last mocap pose was published [s] (``inf``: none yet)."""
        if self._last_pose_s is None:
            return float("inf")
        return self.robot.now_s - self._last_pose_s

    def flight_owns_rotors(self) -> bool:
        """Whether the autopilot flies the twin now."""
        return self.autopilot is not None and bool(self.autopilot.owns_rotors)

    def flight_step(self, until_s: float) -> None:
        """The autopilot's flight ticks until sim time ``until_s`` [s]; a flight the twin
        ended (a collision, a fall) is said once."""
        before = self.autopilot.failure
        self.autopilot.step(until_s)
        failure = self.autopilot.failure
        if failure is not None and failure is not before:
            self.robot.say(
                f"the flight ended: {failure['status']}: {failure['message']} "
                f"(t = {self.robot.now_s:.2f} s)"
            )

    # ------------------------------------------------------------------ publishing
    def stamp_s(self, sim_s: float) -> float:
        """The stamp of sim time ``sim_s`` [s] (module docstring)."""
        return sim_s if self.lockstep else self._epoch0 + (sim_s - self._t0)

    def publish_latched(self) -> None:
        """``/robot_description`` (once; latched)."""
        urdf = robot_urdf(self.robot.twin.plant.model)
        self._pub["/robot_description"].publish(conv.robot_description_msg(urdf))

    def publish_request(self) -> None:
        """``/request_angles``."""
        self._pub["/request_angles"].publish(Empty())

    def publish_angles(self, array: Any) -> None:
        """``/angles_control_mg``: the executor's command array."""
        msg = Int8MultiArray()
        msg.data = [int(v) for v in array]
        self._pub["/angles_control_mg"].publish(msg)

    def after_tick(self, now_s: float, mocap_on: bool) -> None:
        """Everything due after a tick at sim time ``now_s`` [s]."""
        twin = self.robot.twin
        twin.after_tick()
        if mocap_on != self._mocap_on:
            self.robot.say(f"mocap {'resumed' if mocap_on else 'paused'} at t = {now_s:.2f} s")
            self._mocap_on = mocap_on
        poses = twin.mocap_poses()
        if mocap_on:
            for pose in poses:
                self._publish_pose(pose)
            if poses:
                self._last_pose_s = now_s
                self._last_pose = poses[-1]
        if self.lockstep:
            self._pub["/clock"].publish(conv.clock_msg(now_s))
        stamp = self.stamp_s(now_s)
        if self._joints_due(now_s):
            self._pub["/joint_states"].publish(
                conv.joint_state_msg(
                    stamp, twin.joint_names, twin.plant.encoder_rad(), twin.encoder_rate
                )
            )
        ex = self.robot.executor
        if ex is not None and self._state_due(now_s):
            busy = "1" if ex.busy else "0"
            self._pub["/robot_state"].publish(String(data=f"{GAIT_FIELD},{MODE_FIELD},{busy}"))
        if self._diag_due(now_s):
            self._publish_diagnostics(now_s, stamp)
        if self.flight is not None:
            self.flight.publish_due(now_s)

    def heartbeat(self) -> None:
        """Lockstep, while sim time stands still: the last mocap pose again, with its own
        stamp (a frozen clock's latest measurement), so that a consumer that judges the robot
        alive by the wall-clock arrival of its poses (``ros2 mission``'s watchdog) does not
        take a wait for its own answer for a dead robot; nothing while mocap is paused."""
        if self._mocap_on and self._last_pose is not None:
            self._publish_pose(self._last_pose)

    def _publish_pose(self, pose: MocapPose) -> None:
        stamp = self.stamp_s(pose.t_s)
        tf = TransformStamped()
        conv.stamp(tf.header.stamp, stamp)
        tf.header.frame_id = MAP_FRAME
        tf.child_frame_id = MARKER_CHILD_FRAME
        x, y, z = (float(v) for v in pose.position_m)
        tf.transform.translation.x, tf.transform.translation.y = x, y
        tf.transform.translation.z = z
        r = tf.transform.rotation
        r.x, r.y, r.z, r.w = pose.orientation
        self._pub["/vicon/morphogear"].publish(tf)
        ps = PoseStamped()
        conv.stamp(ps.header.stamp, stamp)
        ps.header.frame_id = MAP_FRAME
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = pose.orientation
        self._pub["/mavros/vision_pose/pose"].publish(ps)

    def _publish_diagnostics(self, now_s: float, stamp: float) -> None:
        wall, sim = time.monotonic(), now_s
        wall0, sim0 = self._wall_diag
        if wall > wall0:
            self._rtf = (sim - sim0) / (wall - wall0)
        self._wall_diag = (wall, sim)
        twin = self.robot.twin
        feet = conv.feet_down_estimate(twin.plant.encoder_rad().reshape(4, 3), twin.plant.params)
        msg = conv.diagnostics_msg(
            stamp,
            self._rtf,
            twin.tilt_deg(),
            feet,
            self._mocap_on,
            {"sim_time_s": f"{now_s:.3f}", "clock": "lockstep" if self.lockstep else "realtime"},
        )
        self._pub["/diagnostics"].publish(msg)
