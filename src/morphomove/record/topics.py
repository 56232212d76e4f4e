"""The recording's topics: names, standard ROS 2 message types, what each carries.

Every message is stamped with the **simulated** time (the twin's ``MjData.time``, the poses'
``t_s``), as ``ros2 bag play --clock`` would publish it. Frames: ``world`` (the scenario's
frame, z up, ground at z = 0), ``plan`` (``world`` raised by the body's standing height, a
static transform: the frame of the plan and of the mission's pose log, where a walking body
has z = 0, see :mod:`morphomove.sim.twin.plant`), and one frame per robot link (the URDF's
link names: ``base``, ``<limb>_shoulder``, ``<limb>_femur``, ``<limb>_tibia``,
``<limb>_foot``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    """One topic of a recording.

    Attributes
    ----------
    name : the topic
    msgtype : its ROS 2 message type (``pkg/msg/Name``)
    latched : published once (or on change) with transient-local durability, so a late
        subscriber (``ros2 bag play``, Foxglove on seeking) still gets it
    twin_only : only a plant that declares ``renders`` (the twin, through its frame hook)
        gives it
    what : what it carries
    """

    name: str
    msgtype: str
    latched: bool
    twin_only: bool
    what: str


TRUTH_KEY = "morphomove.truth"
"""The ``custom_data`` key of ``metadata.yaml`` saying where the bag's true poses are:
``simulator`` when ``/executed_path`` and ``/tf`` world -> base are the simulator's true state
(a simulated plant), absent when the run's poses are a live robot's measurements."""

WORLD_FRAME = "world"
"""The scenario's frame."""

PLAN_FRAME = "plan"
"""``world`` raised by the standing height: the plan's and the pose log's frame."""

TF = Topic(
    "/tf",
    "tf2_msgs/msg/TFMessage",
    False,
    False,
    "world -> base from the body pose, and every moving link of the robot in its parent "
    "(shoulder, femur, tibia of each limb), from the simulator's body poses at every second "
    "4 ms control tick (125 Hz) on the twin; world -> base at every pose sample on the "
    "kinematic plant",
)
TF_STATIC = Topic(
    "/tf_static",
    "tf2_msgs/msg/TFMessage",
    True,
    False,
    "the fixed frames: world -> plan, and each tibia -> foot",
)
JOINT_STATES = Topic(
    "/joint_states",
    "sensor_msgs/msg/JointState",
    False,
    True,
    "the twelve joints (URDF joint names): angle [rad], rate [rad/s], servo torque [N m], 125 Hz",
)
ROBOT_DESCRIPTION = Topic(
    "/robot_description",
    "std_msgs/msg/String",
    True,
    False,
    "the URDF, generated from the twin's compiled model (morphomove.record.urdf)",
)
PLANNED_PATH = Topic(
    "/planned_path",
    "nav_msgs/msg/Path",
    True,
    False,
    "the plan of every planning round (frame plan), published when the round starts",
)
EXECUTED_PATH = Topic(
    "/executed_path",
    "nav_msgs/msg/Path",
    False,
    False,
    "the body's path so far (the mission's pose log, frame plan), every 0.5 s and at the end",
)
OBSTACLES = Topic(
    "/obstacles",
    "visualization_msgs/msg/MarkerArray",
    True,
    False,
    "the obstacles as cubes (frame world): namespace 'known' (grey-brown) for the map's, "
    "'hidden' (translucent orange) for world.hidden_obstacles not seen yet, 'revealed' (red) "
    "once sensed; republished at every sighting",
)
MODE = Topic(
    "/mode",
    "std_msgs/msg/String",
    True,
    False,
    "stand, walk, take-off, fly or landing, on every change",
)
TRACKING_ERROR = Topic(
    "/tracking_error",
    "std_msgs/msg/Float64",
    False,
    False,
    "walking: the cross-track error [m] of each pose sample from its walk segment's "
    "reference (morphomove.mission.metrics.cross_track_errors), as in the mission's metrics",
)
ROTOR_THRUST = Topic(
    "/rotor_thrust",
    "std_msgs/msg/Float64MultiArray",
    False,
    True,
    "the six rotor thrusts [N] the rotors apply (actuator forces), 125 Hz",
)
MPC_SUBSTEPS = Topic(
    "/mpc/substeps",
    "std_msgs/msg/Float64MultiArray",
    False,
    False,
    "every walk command's signed sub-step lengths [m] (the MPC's applied ones), at the "
    "command's time",
)
EVENTS = Topic(
    "/mission/events",
    "std_msgs/msg/String",
    False,
    False,
    "every mission event and sighting as one JSON object (mission --json's events)",
)
ESTIMATE = Topic(
    "/estimate",
    "geometry_msgs/msg/PoseStamped",
    False,
    True,
    "the robot's own pose estimate (its sensor through its estimator, what the controllers "
    "use; frame plan, roll and pitch left out) beside the true pose of tf and the executed path, "
    "at the tf rate",
)

VICON = Topic(
    "/vicon/morphogear",
    "geometry_msgs/msg/TransformStamped",
    False,
    True,
    "the measured body pose as the lab's motion capture publishes it (metres, frame world, "
    "child morphogear, the body's own axes): the robot's sensing of the pose, with the "
    "scenario's sensing noise (the same samples as /estimate, z in world), at the tf rate",
)
CORNER_POINTS = Topic(
    "/corner_points",
    "geometry_msgs/msg/PoseArray",
    False,
    False,
    "the corners of every walk leg (the polyline the walk follows, frame world, identity "
    "orientations), when the leg starts, as the live graph's follower receives them",
)
REQUEST_ANGLES = Topic(
    "/request_angles",
    "std_msgs/msg/Empty",
    False,
    False,
    "a gait cycle ended (at the cycle-end pose's time), as the gait executor asks for the "
    "next cycle after each one",
)

TOPICS: tuple[Topic, ...] = (
    TF,
    TF_STATIC,
    JOINT_STATES,
    ROBOT_DESCRIPTION,
    PLANNED_PATH,
    EXECUTED_PATH,
    OBSTACLES,
    MODE,
    TRACKING_ERROR,
    ROTOR_THRUST,
    MPC_SUBSTEPS,
    EVENTS,
    ESTIMATE,
    VICON,
    CORNER_POINTS,
    REQUEST_ANGLES,
)
"""Every topic a recording writes."""


def topics_table() -> str:
    """The topics as a Markdown table (the recording guide)."""
    rows = ["| topic | type | latched | twin only | carries |", "|---|---|---|---|---|"]
    for t in TOPICS:
        rows.append(
            f"| `{t.name}` | `{t.msgtype}` | {'yes' if t.latched else ''} | "
            f"{'yes' if t.twin_only else ''} | {t.what} |"
        )
    return "\n".join(rows)
