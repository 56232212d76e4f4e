"""Walk legs through a separate follower node (``ros2 mission --follower external``).

The authors' graph has the MPC in its own node (``mpc_node``; or ``morphomove ros2
follower``): it starts on ``/corner_points``, answers the executor's requests itself and
publishes ``initial`` on ``/morphogear_sudo_cmd`` once every corner is reached (facts file).
With ``--follower external`` the mission decides nothing during a walk leg: the
:class:`ExternalFollower` walk controller hands the leg to the plant as one command, and
:func:`walk_external` sends the leg's corners (waiting for the follower's subscription: a
``/corner_points`` sent before discovery is lost and the follower never starts), then waits for
``initial`` while the watchdog watches the pose. The leg's poses come back as one "cycle", so
the mission's cycle-end errors of such a leg are its end alone; its every-sample errors are
complete.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from morphomove.control.base import WalkSettings
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.reference import PathReference
from morphomove.ros2.graph import message_class
from morphomove.ros2.link import RobotLink
from morphomove.sim.plant import PlantFailure
from morphomove.status import ExitStatus

__all__ = ["LEG_BUDGET_S_PER_M", "ExternalFollower", "walk_external"]

LEG_BUDGET_S_PER_M = 60.0
"""Wall time a follower gets per metre of a leg before the mission gives up on it [s/m]
(the robot walks about 5 cm/s; a lost pose ends it far sooner, through the watchdog)."""


class ExternalFollower:
    """A walk controller that leaves the leg to a separate follower node (module docstring)."""

    closed_loop = True

    def __init__(self, plant: RobotLink) -> None:
        self.plant = plant
        self._sent = False

    @property
    def solve_times_s(self) -> Sequence[float]:
        """Nothing is solved here (the follower node solves)."""
        return ()

    def start(self, path: PathReference, pose: BodyPose, settings: WalkSettings) -> None:
        """Hand ``path`` to the plant as the next leg."""
        self.plant.external_path = np.asarray(path.points_m, dtype=float)
        self._sent = False

    def command(self, pose: BodyPose, progress_m: float) -> WalkCommand | None:
        """One command for the whole leg, then none."""
        if self._sent:
            return None
        self._sent = True
        return WalkCommand(np.zeros(0), final=True)


def _corner_points(points_m: np.ndarray) -> object:
    msg = message_class("geometry_msgs/msg/PoseArray")()
    msg.header.frame_id = "map"
    pose_cls = message_class("geometry_msgs/msg/Pose")
    for x, y in points_m[:, :2]:
        p = pose_cls()
        p.position.x, p.position.y = float(x), float(y)
        p.orientation.w = 1.0
        msg.poses.append(p)
    return msg


def walk_external(plant: RobotLink) -> list[BodyPose]:
    """Send the plant's pending leg on ``/corner_points`` and wait for ``initial``; the poses
    received meanwhile (module docstring)."""
    points = plant.external_path
    plant.external_path = None
    if points is None or len(points) < 2:
        return [plant.observe()]
    plant.hold_until_fresh("walking")
    node = plant.node
    k, n_cmd = len(node.poses), len(node.commands)
    if not node.send("/corner_points", _corner_points(points)):
        raise plant.abort(
            "the follower did not answer: nobody subscribes to /corner_points", ("/corner_points",)
        )
    length = float(np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1).sum())
    end = node.wall_s() + LEG_BUDGET_S_PER_M * max(length, 0.1)
    while "initial" not in node.commands[n_cmd:]:
        plant.spin(0.01)
        plant.guard("walking")
        if node.wall_s() > end:
            raise PlantFailure(
                ExitStatus.TIMED_OUT, f"the follower did not finish a {length:.2f} m leg in time"
            )
    plant.mark_idle()
    return plant.poses_since(k)
