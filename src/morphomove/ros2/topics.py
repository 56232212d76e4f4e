"""Every topic of the MorphoGear graph that MorphoMove's nodes speak: name, type, direction,
rate and QoS, as the real robot's nodes use them (facts file, "The real robot's control
stack"). No ROS import: the nodes, the graph test and the docs page all read this one table.

Names are absolute as the nodes resolve them in the root namespace (the authors' nodes use
``morphogear_sudo_cmd`` and the ``*_unity`` flight topics without a leading slash; in the root
namespace they resolve to ``/morphogear_sudo_cmd`` and ``/arm_unity``).

QoS kinds (:data:`QOS_KINDS`): ``default`` is rclpy's default (reliable, volatile, keep last
10), the QoS of every endpoint of the authors' nodes; ``latched`` is reliable, transient local,
keep last 1, for a message a late subscriber must still get (``/robot_description``,
``/tf_static``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = [
    "CONVENTION_TOPICS",
    "EXECUTOR_TOPICS",
    "FLIGHT_TOPICS",
    "FOLLOWER_TOPICS",
    "MOCAP_TOPICS",
    "QOS_KINDS",
    "ROBOT_TOPICS",
    "STM_TOPICS",
    "TF_TOPICS",
    "Topic",
    "topic",
]

QosKind = Literal["default", "latched"]
QOS_KINDS: tuple[str, ...] = ("default", "latched")


@dataclass(frozen=True)
class Topic:
    """One topic as a node of the graph sees it.

    Attributes
    ----------
    name : absolute topic name
    type_name : ROS 2 interface name, ``package/msg/Type``
    direction : ``in`` (the node subscribes) or ``out`` (it publishes), from the node's side
    rate_hz : publication rate [Hz] for a periodic ``out`` topic; ``None`` when it is sent on
        an event (or, for ``in``, whenever the other side sends)
    qos : :data:`QOS_KINDS`
    description : what the messages mean, in a sentence
    """

    name: str
    type_name: str
    direction: Literal["in", "out"]
    rate_hz: float | None
    qos: QosKind
    description: str

    @property
    def package(self) -> str:
        """The message package (``std_msgs``)."""
        return self.type_name.split("/", 1)[0]

    @property
    def message(self) -> str:
        """The message type's name (``Int8MultiArray``)."""
        return self.type_name.rsplit("/", 1)[1]


def _t(
    name: str,
    type_name: str,
    direction: Literal["in", "out"],
    description: str,
    rate_hz: float | None = None,
    qos: QosKind = "default",
) -> Topic:
    return Topic(name, type_name, direction, rate_hz, qos, description)


STM_TOPICS: tuple[Topic, ...] = (
    _t(
        "/angles_control",
        "std_msgs/msg/Int8MultiArray",
        "in",
        "12 joint angles in whole degrees, joint-type-major (0-3 shoulder yaw, 4-7 femur, "
        "8-11 tibia), in the gait executor's convention",
    ),
    _t(
        "/speed",
        "std_msgs/msg/Int16MultiArray",
        "in",
        "16 servo speed limits (12 limb servos, 4 wrist), accepted and held",
    ),
    _t("/wrist", "std_msgs/msg/Int16MultiArray", "in", "4 wrist angles, accepted and held"),
)
"""The stm layer's topics (the robot node subscribes; ``/angles_control_mg``, the executor's
output, is in :data:`EXECUTOR_TOPICS`)."""

EXECUTOR_TOPICS: tuple[Topic, ...] = (
    _t(
        "/theta_angles",
        "std_msgs/msg/Int8MultiArray",
        "in",
        "one gait cycle: 8 sequences of N whole-degree samples, hip then knee pitch for FR, "
        "BR, BL, FL (layout ignored; N = len / 8)",
    ),
    _t(
        "/trajectory_size",
        "std_msgs/msg/Int32",
        "in",
        "N, the samples per sequence (the authors' executor never reads it)",
    ),
    _t(
        "/morphogear_sudo_cmd",
        "std_msgs/msg/String",
        "in",
        "executor commands; 'initial' returns the legs to standing",
    ),
    _t(
        "/angles_control_mg",
        "std_msgs/msg/Int8MultiArray",
        "out",
        "the executor's 12-angle command array, whole degrees, joint-type-major, to the stm "
        "layer (with --no-gait-executor the robot node subscribes to it instead: an external "
        "executor's)",
        rate_hz=20.0,
    ),
    _t(
        "/request_angles",
        "std_msgs/msg/Empty",
        "out",
        "the executor asks for the next gait cycle (10 ms after a cycle's last sample)",
    ),
    _t(
        "/robot_state",
        "std_msgs/msg/String",
        "out",
        "CSV 'gait,mode,busy' (Trot,ManualController,1 while a cycle plays: the executor's "
        "selected gait, which its /theta_angles cycles leave as it was)",
        rate_hz=10.0,
    ),
)
"""The gait executor's topics (the robot node's executor, on by default)."""

MOCAP_TOPICS: tuple[Topic, ...] = (
    _t(
        "/vicon/morphogear",
        "geometry_msgs/msg/TransformStamped",
        "out",
        "the measured body pose [m], in the configured rigid-body frame, at the mocap rate "
        "(the sensor's, 120 Hz by default)",
    ),
    _t(
        "/mavros/vision_pose/pose",
        "geometry_msgs/msg/PoseStamped",
        "out",
        "the same pose as the flight controller's vision input (ENU, frame 'map')",
    ),
)
"""Motion capture as the lab's mocap connector publishes it (the robot node publishes)."""

FLIGHT_TOPICS: tuple[Topic, ...] = (
    _t("/arm_unity", "std_msgs/msg/Bool", "in", "arm (true) or disarm (false)"),
    _t("/takeoff_unity", "std_msgs/msg/Bool", "in", "take off to the configured height (true)"),
    _t("/land_unity", "std_msgs/msg/Bool", "in", "LAND where the robot is (true)"),
    _t("/mode_unity", "std_msgs/msg/String", "in", "STABILIZE, POSHOLD or GUIDED"),
    _t(
        "/setpose_unity",
        "geometry_msgs/msg/PoseStamped",
        "in",
        "GUIDED position setpoint and heading (frame 'map'), held until replaced",
    ),
    _t(
        "/setvel_unity",
        "geometry_msgs/msg/TwistStamped",
        "in",
        "GUIDED ENU velocity and yaw rate (frame 'map'); lapses after 0.5 s",
    ),
    _t(
        "/bounds_unity",
        "std_msgs/msg/String",
        "in",
        "JSON fence box {min: [x, y, z], max: [x, y, z], margin}, while disarmed",
    ),
    _t(
        "/motion_unity",
        "std_msgs/msg/String",
        "in",
        "JSON velocity command {frame_id, values: [vx, vy, vz, yaw or yaw rate], "
        "is_body_frame, use_yaw_rate}",
    ),
    _t(
        "/state_info",
        "std_msgs/msg/String",
        "out",
        "JSON status of the flight node (armed, mode, control, position, goal, safety, "
        "last_event, fence, limits)",
        rate_hz=2.0,
    ),
)
"""The flight node's topics (the robot node's flight node emulation)."""

CONVENTION_TOPICS: tuple[Topic, ...] = (
    _t(
        "/clock",
        "rosgraph_msgs/msg/Clock",
        "out",
        "simulated time, every 10 ms control tick (with --lockstep only)",
        rate_hz=100.0,
    ),
    _t(
        "/joint_states",
        "sensor_msgs/msg/JointState",
        "out",
        "the 12 joints' encoder readings [rad, rad/s], the URDF's joint names",
        rate_hz=50.0,
    ),
    _t(
        "/robot_description",
        "std_msgs/msg/String",
        "out",
        "the robot's URDF",
        qos="latched",
    ),
    _t(
        "/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        "out",
        "the twin's health: real-time factor, tilt, feet down, sensing",
        rate_hz=1.0,
    ),
)
"""The ROS conventions a user's own tools expect (the robot node publishes)."""

TF_TOPICS: tuple[Topic, ...] = (
    _t("/tf", "tf2_msgs/msg/TFMessage", "out", "map -> base_footprint -> base_link"),
    _t("/tf_static", "tf2_msgs/msg/TFMessage", "out", "the fixed frames", qos="latched"),
)
"""Published only where ``tf2_msgs`` can be imported (a sourced ROS 2 install; it is not among
the wheels)."""

ROBOT_TOPICS: tuple[Topic, ...] = (
    STM_TOPICS + EXECUTOR_TOPICS + MOCAP_TOPICS + FLIGHT_TOPICS + CONVENTION_TOPICS
)
"""Every topic of ``morphomove ros2 robot`` (without :data:`TF_TOPICS`)."""

FOLLOWER_TOPICS: tuple[Topic, ...] = (
    _t(
        "/vicon/morphogear",
        "geometry_msgs/msg/TransformStamped",
        "in",
        "the measured body pose [m] (x, y and yaw used)",
    ),
    _t(
        "/corner_points",
        "geometry_msgs/msg/PoseArray",
        "in",
        "the path's corner points [m]; starts the follower",
    ),
    _t("/request_angles", "std_msgs/msg/Empty", "in", "the executor asks for the next cycle"),
    _t("/stop_mpc", "std_msgs/msg/Empty", "in", "stop answering requests"),
    _t(
        "/theta_angles",
        "std_msgs/msg/Int8MultiArray",
        "out",
        "one gait cycle, 8 x N whole degrees in the executor's order",
    ),
    _t("/trajectory_size", "std_msgs/msg/Int32", "out", "N (sent before each cycle)"),
    _t(
        "/morphogear_sudo_cmd",
        "std_msgs/msg/String",
        "out",
        "'initial' once every corner is reached",
    ),
)
"""Every topic of ``morphomove ros2 follower`` (the authors' ``mpc_node``'s own)."""


def topic(name: str, table: tuple[Topic, ...] = ROBOT_TOPICS + FOLLOWER_TOPICS) -> Topic:
    """The :class:`Topic` called ``name`` in ``table`` (the first one; a name in both the
    robot's and the follower's tables has one type).

    Raises
    ------
    KeyError
        No topic of that name.
    """
    for t in table + TF_TOPICS:
        if t.name == name:
            return t
    raise KeyError(f"no topic {name!r} in the MorphoGear graph")
