"""A flight leg through the flight node's topics (the mission side of ArduPilot GUIDED mode).

:func:`fly_on_graph` flies a :class:`~morphomove.control.commands.FlyCommand` on a
:class:`~morphomove.ros2.ros_plant.RosPlant` as the authors' ground station drives their
``flight_controller`` node (facts file, "The real robot's control stack"): the world's box on
``bounds_unity`` first (the fence), then ``mode_unity`` GUIDED, ``arm_unity``,
``takeoff_unity``, each answer checked on ``/state_info`` (a refusal or no confirmation within
:attr:`~morphomove.ros2.link.RosPlantConfig.answer_wait_s` ends the mission
``control_failed`` with the node's words); then pose setpoints on ``setpose_unity`` along the
planned path at 20 Hz of the node's clock and :attr:`~morphomove.ros2.link.RosPlantConfig.
flight_speed_m_s` (below the node's 0.5 m/s limit; :func:`~morphomove.ros2.flight_link.
setpoint_track`), and ``land_unity`` at the end if the command lands, then disarm.

While the pose is stale the setpoint stops advancing (position hold; the flight node holds on
its own too, refusing motion on a pose older than 0.5 s); a lost pose lands the robot and
aborts (:mod:`~morphomove.ros2.watchdog`).

Plan coordinates are the mocap frame's with the height measured from the robot standing at the
start (:attr:`~morphomove.ros2.ros_plant.RosPlant.datum_z_m`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from morphomove.control.commands import BodyPose, FlyCommand
from morphomove.ros2.flight_link import FlightStatus, fence_json, setpoint_track
from morphomove.ros2.graph import message_class
from morphomove.ros2.link import RobotLink
from morphomove.ros2.watchdog import Staleness
from morphomove.rotations import quat_yaw
from morphomove.sim.plant import PlantFailure
from morphomove.status import ExitStatus

__all__ = ["fly_on_graph", "land_now"]

AIRBORNE_M = 0.05
"""Height above standing [m] that confirms a take-off when ``/state_info`` does not say."""

LANDED_M = 0.03
"""Height above standing [m] within which a landing counts as done when it does not say."""


def _bool(value: bool) -> Any:
    return message_class("std_msgs/msg/Bool")(data=value)


def _string(text: str) -> Any:
    return message_class("std_msgs/msg/String")(data=text)


def _height(plant: RobotLink) -> float:
    return plant.observe().z_m


STREAMED = ("position", "velocity")
"""The flight node's names of the streamed setpoint commands: a late one's refusal (a setpoint
still queued when the robot landed) is not the refusal of the command awaited."""


def _about(refusal: str, what: str) -> bool:
    """Whether ``refusal`` (``command: why``, or the reason alone) can be the answer to
    ``what``: not when it names a streamed setpoint and ``what`` is none."""
    command = refusal.split(":", 1)[0].strip().lower()
    return command not in STREAMED or command in what


def _await(plant: RobotLink, what: str, done: Callable[[FlightStatus], bool]) -> None:
    """Spin until ``done`` holds for a ``/state_info`` sent after the command (or for the
    measured height), the flight node refuses, or
    :attr:`~morphomove.ros2.link.RosPlantConfig.answer_wait_s` passes."""
    node = plant.node
    before, sent = node.flight.refusal, node.wall_s()
    end = sent + plant.config.answer_wait_s
    while node.flight_wall_s <= sent or not done(node.flight):  # a report after the command
        plant.spin(0.01)
        plant.guard("flying" if plant.flying else "walking")
        refusal = node.flight.refusal
        if node.flight_wall_s > sent and refusal and refusal != before and _about(refusal, what):
            raise PlantFailure(
                ExitStatus.CONTROL_FAILED, f"the flight node refused {what}: {refusal}"
            )
        if node.wall_s() > end:
            raise PlantFailure(
                ExitStatus.CONTROL_FAILED,
                f"the flight node did not confirm {what} within {plant.config.answer_wait_s:g} s "
                f"(/state_info: {node.flight.raw or 'nothing'})",
            )


def _setpose(plant: RobotLink, xyz_plan: np.ndarray, yaw_rad: float) -> Any:
    msg = message_class("geometry_msgs/msg/PoseStamped")()
    msg.header.frame_id = "map"
    msg.header.stamp = plant.node.stamp()
    msg.pose.position.x, msg.pose.position.y = float(xyz_plan[0]), float(xyz_plan[1])
    msg.pose.position.z = float(xyz_plan[2]) + plant.datum_z_m
    w, _, _, z = quat_yaw(yaw_rad + plant.config.yaw_offset_rad)
    msg.pose.orientation.w, msg.pose.orientation.z = float(w), float(z)
    return msg


def _take_off(plant: RobotLink) -> None:
    node = plant.node
    reports_events = node.flight.has_events
    node.send("/bounds_unity", _string(fence_json(plant.world_size_m)))
    if reports_events:  # applied before arming (the topics' messages may arrive in any order)
        _await(plant, "the fence (bounds)", lambda s: s.event == "bounds")
    node.send("/mode_unity", _string("GUIDED"))
    _await(plant, "mode GUIDED", lambda s: s.mode in ("", "GUIDED"))
    node.send("/arm_unity", _bool(True))
    _await(plant, "arming", lambda s: s.is_armed)
    node.send("/takeoff_unity", _bool(True))
    plant.flying = True
    _await(
        plant,
        "the take-off",  # over (setpoints are refused while it climbs), or the height says so
        lambda s: (
            s.took_off or (not s.operation and s.flying is None and _height(plant) > AIRBORNE_M)
        ),
    )


def _follow(plant: RobotLink, track: np.ndarray, yaw_rad: float) -> None:
    """Stream ``track`` (M, 3) plan setpoints at 20 Hz of the node's clock; hold while the
    pose is stale; then keep the last one until the robot is within tolerance."""
    node, period = plant.node, 1.0 / 20.0
    i, next_s = 0, node.clock_s()
    end_wall = node.wall_s() + plant.config.answer_wait_s
    goal = track[-1]
    while True:
        plant.spin(0.002)
        if node.clock_s() < next_s:
            plant.guard("flying")  # a robot whose clock stopped: its pose went stale too
            continue
        next_s += period
        fresh = plant.guard("flying") is Staleness.FRESH
        node.publish("/setpose_unity", _setpose(plant, track[i], yaw_rad))
        if fresh and i < len(track) - 1:
            i += 1
            end_wall = node.wall_s() + plant.config.answer_wait_s
            continue
        if i == len(track) - 1:
            off = float(np.linalg.norm(plant.observe().xyz - goal))
            if off <= plant.config.flight_tolerance_m:
                return
            if node.wall_s() > end_wall:
                raise PlantFailure(
                    ExitStatus.CONTROL_FAILED,
                    f"the flight did not reach its end: {off:.3f} m off after "
                    f"{plant.config.answer_wait_s:g} s",
                )


def _land(plant: RobotLink) -> None:
    plant.node.send("/land_unity", _bool(True))
    _await(
        plant, "the landing", lambda s: s.landed or (s.flying is None and _height(plant) < LANDED_M)
    )
    plant.flying = False
    plant.node.send("/arm_unity", _bool(False))


def land_now(plant: RobotLink) -> None:
    """Send ``land_unity`` at once (an abort or an interrupt while flying); no wait."""
    plant.node.send("/land_unity", _bool(True), timeout_s=0.5)
    plant.flying = False


def fly_on_graph(plant: RobotLink, command: FlyCommand) -> list[BodyPose]:
    """Fly ``command`` (plan coordinates) on the live robot (module docstring); the poses
    received from the take-off to the end.

    Raises
    ------
    PlantFailure
        ``control_failed``: the flight node refused or did not confirm a command;
        ``aborted``: the pose was lost (the robot is landed first).
    """
    plant.hold_until_fresh("walking" if not plant.flying else "flying")
    k = len(plant.node.poses)
    yaw = plant.observe().yaw_rad
    if not plant.flying:
        _take_off(plant)
    start = plant.observe().xyz
    track = setpoint_track(command.path_m, start, plant.config.flight_speed_m_s)
    _follow(plant, track, yaw)
    if command.land:
        _land(plant)
    plant.mark_idle()
    return plant.poses_since(k)
