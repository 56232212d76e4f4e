"""Walk commands to gait-executor cycles: what ``/theta_angles`` carries for each command (pure).

The mission's walk follower (the in-process MPC) decides one
:class:`~morphomove.control.commands.WalkCommand` per gait cycle. On the real robot the cycle
travels as the gait executor's whole-degree samples (facts file, "How the gait executor plays
a cycle"), built exactly as the twin's ``stack`` command path builds them: the twin's joint
schedule of the command from the gait state the previous command left
(:func:`~morphomove.sim.twin.walk.walk_schedule`), sampled every 10 ms, rounded and clamped
(:func:`~morphomove.sim.twin.command_path.executor_samples`), packed in the executor's block
order (:func:`~morphomove.ros2.joints.pack_theta`).

:class:`GaitCycles` keeps the gait state between commands as the twin's ``walk_on`` does: a
command whose first pair is not the one due next first brings the feet to standing (those
samples lead the same cycle), a final command ends standing, an empty final command from a
walking state is the lead-out alone. A turn in place (``turn_rad``) goes to the stm layer as
raw shoulder-yaw angles on the twin; the executor holds the hip yaw at 0 and ``/theta_angles``
has no yaw joints, so a turn cannot travel as a cycle: :meth:`GaitCycles.cycle` refuses it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import WalkCommand
from morphomove.gait.params import GaitParams
from morphomove.gait.schedule import GaitState
from morphomove.robot import MorphoGearParams
from morphomove.ros2.joints import pack_theta
from morphomove.sim.twin.command_path import DEFAULT_EXECUTOR, ExecutorParams, executor_samples
from morphomove.sim.twin.nominal import twin_gait
from morphomove.sim.twin.walk import walk_schedule

__all__ = ["Cycle", "GaitCycles", "robot_gait"]


def robot_gait(params: MorphoGearParams) -> GaitParams:
    """The gait the cycles are built with: the twin's for ``params``, without a standing
    pause (as the twin plant walks)."""
    return replace(twin_gait(params), stand_s=0.0)


@dataclass(frozen=True, eq=False)
class Cycle:
    """One gait cycle for the executor.

    Attributes
    ----------
    samples_deg : (N, 4, 3) the whole-degree samples in the package's limb order
    duration_s : how long the executor takes to play them [s] (N samples, 10 ms each)
    """

    samples_deg: NDArray[np.int8]
    duration_s: float

    @property
    def size(self) -> int:
        """N, the samples per sequence (``/trajectory_size``)."""
        return int(self.samples_deg.shape[0])

    @property
    def theta(self) -> NDArray[np.int8]:
        """(8 N,) the ``/theta_angles`` data."""
        return pack_theta(self.samples_deg)


class GaitCycles:
    """Turns successive walk commands into cycles, keeping the gait state between them.

    Parameters
    ----------
    params : the robot
    gait : its gait (default :func:`robot_gait`)
    executor : the executor's timing and limits
    """

    def __init__(
        self,
        params: MorphoGearParams,
        gait: GaitParams | None = None,
        executor: ExecutorParams = DEFAULT_EXECUTOR,
    ) -> None:
        self.params = params
        self.gait = gait if gait is not None else robot_gait(params)
        self.executor = executor
        self.state: GaitState | None = None
        """The gait state the last cycle left (``None``: standing)."""

    @property
    def walking(self) -> bool:
        """The last cycle left the robot mid-gait."""
        return self.state is not None

    def cycle(self, command: WalkCommand) -> Cycle | None:
        """The cycle of ``command`` from the current gait state (which it advances); ``None``
        when there is nothing to play (an empty command from standing).

        Raises
        ------
        ValueError
            ``command`` turns in place (module docstring).
        """
        if command.turn_rad:
            raise ValueError(
                "a turn in place cannot travel as a gait cycle: the executor holds the hip yaw "
                "at 0 and /theta_angles has no yaw joints"
            )
        steps = np.asarray(command.substeps_m, dtype=float).reshape(-1)
        parts: list[NDArray[np.int8]] = []
        start = self.state
        if steps.size == 0:
            if not (command.final and start is not None):
                return None
            parts.append(self._samples(command, start))
            self.state = None
            return self._joined(parts)
        if start is not None and start.next_pair != int(command.first_pair):
            parts.append(self._samples(WalkCommand(np.zeros(0)), start))
            start = None
        sched = walk_schedule(command, start, self.params, self.gait)
        parts.append(executor_samples(sched, self.executor))
        self.state = None if command.final else sched.end_state
        return self._joined(parts)

    def _samples(self, command: WalkCommand, start: GaitState | None) -> NDArray[np.int8]:
        sched = walk_schedule(command, start, self.params, self.gait)
        return executor_samples(sched, self.executor)

    def _joined(self, parts: list[NDArray[np.int8]]) -> Cycle:
        samples = np.concatenate(parts, axis=0).astype(np.int8)
        return Cycle(samples, len(samples) * self.executor.sample_period_s)
