"""What the flight and external-follower legs need of the live-robot plant: its settings
(:class:`RosPlantConfig`) and the small interface they drive it through (:class:`RobotLink`,
which :class:`~morphomove.ros2.ros_plant.RosPlant` implements), so that those modules and the
plant do not import one another."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose
from morphomove.ros2.mission_node import MissionNode
from morphomove.ros2.watchdog import DEFAULT_WATCHDOG, Staleness, WatchdogParams
from morphomove.sim.plant import PlantFailure

__all__ = ["RobotLink", "RosPlantConfig"]


@dataclass(frozen=True)
class RosPlantConfig:
    """How the mission talks to the live robot.

    Attributes
    ----------
    robot_wait_s : how long :meth:`RosPlant.reset` waits for the robot's topics [s] (10 s, so
        that the command, started with no robot, ends within 15 s)
    start_tolerance_m : the robot must stand this close to the scenario's start [m]
    request_margin_s : robot time past a cycle's end without ``/request_angles`` before the
        robot counts as not answering [s]
    yaw_offset_rad : the marker frame's yaw on the body (subtracted from the mocap yaw) [rad]
    clearance_m : what the planner inflates obstacles by (the twin's, for the same robot)
    watchdog : :class:`~morphomove.ros2.watchdog.WatchdogParams`
    flight_speed_m_s : speed of the flight's setpoint track [m/s] (below the node's 0.5 m/s)
    flight_tolerance_m : a flight's end counts as reached this close [m]
    answer_wait_s : how long the flight node has to confirm a command on ``/state_info`` [s]
    """

    robot_wait_s: float = 10.0
    start_tolerance_m: float = 0.15
    request_margin_s: float = 5.0
    yaw_offset_rad: float = 0.0
    clearance_m: float = 0.0
    watchdog: WatchdogParams = field(default_factory=lambda: DEFAULT_WATCHDOG)
    flight_speed_m_s: float = 0.4
    flight_tolerance_m: float = 0.10
    answer_wait_s: float = 15.0


class RobotLink(Protocol):
    """The live-robot plant as a leg drives it (:class:`~morphomove.ros2.ros_plant.RosPlant`)."""

    node: MissionNode
    config: RosPlantConfig
    world_size_m: tuple[float, float, float]
    flying: bool
    external_path: NDArray[np.float64] | None

    @property
    def datum_z_m(self) -> float:
        """The measured height of the robot standing at the start [m]."""
        ...

    def observe(self) -> BodyPose:
        """The latest measured pose (plan coordinates)."""
        ...

    def poses_since(self, k: int) -> list[BodyPose]:
        """The poses that arrived after the first ``k``."""
        ...

    def spin(self, timeout_s: float = 0.005) -> None:
        """One round of callbacks, the watchdog fed."""
        ...

    def guard(self, doing: str, now_wall_s: float | None = None) -> Staleness:
        """The watchdog's state; raises the abort when the pose is lost."""
        ...

    def hold_until_fresh(self, doing: str) -> None:
        """Hold while the pose is stale."""
        ...

    def abort(self, message: str, topics: tuple[str, ...]) -> PlantFailure:
        """Record the robot as unavailable; the failure to raise."""
        ...

    def mark_idle(self) -> None:
        """The robot waits for the mission from now on."""
        ...
