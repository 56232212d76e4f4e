"""The one small interface between controllers and plants (as the paper's ROS topics to Unity).

A plant executes commands and reports the body pose; it never knows which controller drives it,
and controllers never reach into it. Two implementations: the kinematic plant
(:mod:`morphomove.sim.kinematic`) and the MuJoCo digital twin (:mod:`morphomove.sim.twin`).

The commands and the pose are the messages of :mod:`morphomove.control.commands`.

A plant that ends the run (fall, divergence, collision, time-out) raises :class:`PlantFailure`
with the :class:`~morphomove.status.ExitStatus`; the pose history up to then stays available.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose, FlyCommand, WalkCommand
from morphomove.errors import MorphoMoveError
from morphomove.status import ExitStatus


class PlantFailure(MorphoMoveError):
    """The plant ended the run; ``status`` says how (fell, diverged, collided, timed out).

    ``str(exc)`` is the message alone: callers keep it as a result's ``message`` beside its
    ``status``, and the CLI shows them as ``"<status>: <message>"``; a status prefix here
    appeared twice there (``control_failed: control_failed: ...``).
    """

    def __init__(self, status: ExitStatus, message: str) -> None:
        self.status = status
        super().__init__(message)


@runtime_checkable
class Plant(Protocol):
    """What every plant offers to controllers and the mission runner."""

    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        """Place the robot standing at ``position_m`` (z = 0: on the ground); return the pose."""
        ...

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        """Execute the sub-steps; return poses sampled at least once per sub-step (the last one
        at the end of the command)."""
        ...

    def fly(self, command: FlyCommand) -> list[BodyPose]:
        """Fly the path (taking off if standing, landing if asked); return the sampled poses."""
        ...

    def observe(self) -> BodyPose:
        """The current body pose."""
        ...
