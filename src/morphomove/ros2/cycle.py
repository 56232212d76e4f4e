"""One decision of the follower: the measured pose in, one gait cycle for the executor out
(pure, no ROS).

The authors' ``mpc_node`` answers each ``/request_angles`` with one gait cycle: 8 sequences of
200 whole-degree samples that their gait executor plays one every 10 ms (facts file, "How the
gait executor plays a cycle" and "What the authors' MPC node needs from a robot").
:class:`FollowerCycle` makes the same answer from MorphoMove's own parts, planned each time
from the measured pose as the real node plans it:

1. **Corners.** The corner points are the path (:func:`~morphomove.control.reference.make_path`).
   Corner ``i`` counts as reached once the body is within ``corner_switch_m`` (15 cm, the
   authors' tolerance) of it, the corners in order; when the last one is reached the answer is
   ``initial`` (the executor stands the robot up) and no trajectory, and later requests get
   nothing.
2. **The walk MPC.** A walk controller of the registry (:mod:`morphomove.control.base`;
   ``mpc`` by default, the paper's N = 3, the authors' N = 5 by option), built once for the
   run (its CasADi QP is compiled at construction, never per request), is given the pose and
   its progress along the path (projected as :func:`morphomove.mission.follower.follow_path`
   projects it) and returns a :class:`~morphomove.control.commands.WalkCommand` of two
   sub-steps. Its sub-steps are bounded by ``bound_fraction`` x a_max when that is given (the
   authors' 0.85), else by the package's own bound
   (:func:`~morphomove.mission.walk_setup.scenario_walk_settings`).
3. **The gait.** The command becomes the canter gait's joint schedule
   (:func:`morphomove.sim.twin.walk.walk_schedule`, the twin's own gait, eqs. IK1-IK3),
   always walking on (``final`` is ignored: ``initial`` ends the walk), and the schedule is
   sampled as the executor plays it (:func:`morphomove.sim.twin.command_path.executor_samples`:
   whole degrees rounded to the nearest, clamped to the executor's limits) and packed into
   the ``/theta_angles`` order (:func:`morphomove.ros2.joints.pack_theta`).

How N = 200 maps onto our canter cycle
    The authors' executor ignores ``/trajectory_size`` and plays 200 samples, 10 ms apart:
    2.0 s. One walking cycle of ours is two sub-steps of ``walk_substep_time_s`` (1 s on both
    robot profiles), also 2.0 s, so the samples are the schedule at ``(k + 1) x 10 ms``,
    ``k = 0..199``: the schedule's first instant (the pose the previous cycle ended in, which
    the legs already hold) is left out and its last is the cycle's last sample. A schedule of
    another duration ``D`` (a robot whose sub-step is not 1 s, or a cycle that must first
    re-place a pair's feet, :func:`morphomove.gait.schedule.build_schedule`) is sampled at
    ``(k + 1) D / 200`` and therefore played ``D / 2 s`` times faster
    (:attr:`Decision.time_scale`).

The gait state between cycles
    The executor plays exactly what it is sent, so the feet stand where the last cycle left
    them: the follower keeps the :class:`~morphomove.gait.schedule.GaitState` of the last
    cycle it sent, and knows nothing else of the legs. A walk starts standing; its first cycle
    (sent unasked, as the authors' node sends it) is the **lead-in**, with no body motion: the
    legs stand for the first half of the cycle, then pair 0 swings to the start of the stance
    the MPC plans for it (the gait's own lead-in sub-step, the first part of the schedule of
    the MPC's command from standing); every later cycle walks on from the state the previous
    one left. After ``initial`` the robot stands again and so does the state.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.base import WalkController, WalkSettings, make_walk_controller
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.reference import PathReference, make_path, project
from morphomove.errors import ControlError, ParameterError
from morphomove.gait.params import GaitParams
from morphomove.gait.schedule import GaitState, JointSchedule
from morphomove.gait.stance import limb_pair_signs
from morphomove.robot import DIAGONAL_PAIRS, MorphoGearParams
from morphomove.ros2.joints import pack_theta
from morphomove.sim.twin.command_path import DEFAULT_EXECUTOR, ExecutorParams, executor_samples
from morphomove.sim.twin.walk import walk_schedule

__all__ = [
    "CORNER_SWITCH_M",
    "TRAJECTORY_SIZE",
    "Decision",
    "FollowerCycle",
    "FollowerSettings",
    "cycle_samples",
]

TRAJECTORY_SIZE = 200
"""N, the samples per joint sequence the authors' executor plays (facts file)."""

CORNER_SWITCH_M = 0.15
"""A corner counts as reached within this distance [m] (the authors' node)."""


@dataclass(frozen=True)
class FollowerSettings:
    """What the follower decides with, beside the robot and the gait.

    Attributes
    ----------
    walk : the walk controller's settings (MPC horizon, weights, bound; nominal step)
    controller : the walk controller's registry name
    corner_switch_m : a corner counts as reached within this distance [m]
    samples : samples per joint sequence of a cycle (:data:`TRAJECTORY_SIZE`)
    executor : the executor's joint limits and sample period

    Raises
    ------
    ParameterError
        On ``--corner-switch-m`` for a non-positive distance, on ``samples`` below 2.
    """

    walk: WalkSettings
    controller: str = "mpc"
    corner_switch_m: float = CORNER_SWITCH_M
    samples: int = TRAJECTORY_SIZE
    executor: ExecutorParams = DEFAULT_EXECUTOR

    def __post_init__(self) -> None:
        d = self.corner_switch_m
        if not (isinstance(d, (int, float)) and math.isfinite(d) and d > 0):
            raise ParameterError(f"must be a positive distance, got {d!r}", "--corner-switch-m")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 2:
            raise ParameterError(f"must be an integer >= 2, got {self.samples!r}", "samples")


@dataclass(frozen=True, eq=False)
class Decision:
    """One answer to a request.

    Attributes
    ----------
    kind : ``cycle`` (send :attr:`theta`), ``initial`` (send ``initial``: every corner is
        reached) or ``idle`` (no walk: nothing to send)
    theta : (8 N,) int8, the ``/theta_angles`` data; empty unless ``cycle``
    samples_deg : (N, 4, 3) int8, the same samples in the package's limb order
    command : the walk controller's command the cycle plays (``None`` unless ``cycle``)
    lead_in : the cycle is the walk's lead-in (from standing, no body motion)
    corner_index : the corner being walked to (= the number of corners reached)
    progress_m : the pose's projection onto the path [m]
    time_scale : how much faster than its schedule the executor plays the cycle (1 for a
        2.0 s cycle)
    decision_s : wall time of the decision [s]
    """

    kind: Literal["cycle", "initial", "idle"]
    theta: NDArray[np.int8]
    samples_deg: NDArray[np.int8]
    command: WalkCommand | None
    lead_in: bool
    corner_index: int
    progress_m: float
    time_scale: float
    decision_s: float


def cycle_samples(
    sched: JointSchedule, samples: int, executor: ExecutorParams = DEFAULT_EXECUTOR
) -> tuple[NDArray[np.int8], float]:
    """The executor's ``samples`` samples of ``sched``: (samples, 4, 3) int8 [deg], the
    schedule at ``(k + 1) D / samples`` for ``k = 0..samples-1`` (``D`` its duration), rounded,
    clamped, hip yaw 0 (:func:`~morphomove.sim.twin.command_path.executor_samples`), and the
    time scale ``D / (samples x sample_period_s)`` at which the executor plays them."""
    duration = sched.duration_s
    if duration <= 0:
        raise ControlError("a gait cycle of zero duration has no samples")
    sampling = replace(executor, sample_period_s=duration / samples)
    out = executor_samples(sched, sampling)[1:]
    if len(out) != samples:  # pragma: no cover - the ceil in executor_samples is exact here
        out = np.resize(out, (samples, 4, 3)).astype(np.int8)
    return out, duration / (samples * executor.sample_period_s)


_EMPTY = np.zeros(0, dtype=np.int8)


class FollowerCycle:
    """The follower's decisions over one run: corners, walk controller, gait state.

    Parameters
    ----------
    params : the robot
    gait : the canter gait the robot walks (``stand_s`` is not used: cycles walk on)
    settings : :class:`FollowerSettings`

    Raises
    ------
    ScenarioError
        On ``controller`` for an unknown walk controller.
    """

    def __init__(
        self, params: MorphoGearParams, gait: GaitParams, settings: FollowerSettings
    ) -> None:
        self.params = params
        self.gait = replace(gait, stand_s=0.0)
        self.settings = settings
        self.walker: WalkController = make_walk_controller(
            settings.controller, params, settings.walk.mpc
        )
        self.path: PathReference | None = None
        self.corners_m: NDArray[np.float64] = np.zeros((0, 2))
        self.corner_index = 0
        self.gait_state: GaitState | None = None
        self._progress_m: float | None = None
        self.decision_times_s: list[float] = []

    @property
    def active(self) -> bool:
        """Whether a walk is on (corner points received, not every one reached)."""
        return self.path is not None

    def start(self, corners_m: ArrayLike, pose: BodyPose) -> None:
        """Begin a walk through ``corners_m`` (K, 2|3) [m] from the measured ``pose``.

        The gait state is kept: the legs stand where the last cycle sent left them (standing
        after ``initial``).

        Raises
        ------
        ValueError
            No corner points, or not finite.
        """
        pts = np.asarray(corners_m, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 1 or pts.shape[1] < 2 or not np.all(np.isfinite(pts)):
            raise ValueError(f"corner points must be (K, 2|3) finite values, got {pts.shape}")
        self.corners_m = pts[:, :2].copy()
        path = make_path(self.corners_m)
        budget = self.settings.walk.cycle_budget(path.length_m)
        self.walker.start(path, pose, replace(self.settings.walk, max_cycles=budget))
        self.path = path
        self.corner_index = 0
        self._progress_m = None

    def stop(self) -> None:
        """End the walk without ``initial`` (``/stop_mpc``): the legs hold where they are."""
        self.path = None

    def decide(self, pose: BodyPose) -> Decision:
        """The answer to a request at the measured ``pose``.

        Raises
        ------
        ControlError
            The walk controller failed, or gave a command the executor cannot play (a turn in
            place, or a first pair other than the one due next).
        """
        t0 = time.perf_counter()
        if self.path is None:
            return self._decision("idle", t0)
        xy = pose.xy
        while self.corner_index < len(self.corners_m) and (
            np.linalg.norm(self.corners_m[self.corner_index] - xy) < self.settings.corner_switch_m
        ):
            self.corner_index += 1
        if self.corner_index >= len(self.corners_m):
            return self._finish(t0)
        s_hint = self._progress_m
        s = project(self.path, xy) if s_hint is None else project(self.path, xy, s_hint_m=s_hint)
        self._progress_m = s
        cmd = self.walker.command(pose, s)
        if cmd is None:  # the controller's own stop test (closer than the corner switch)
            return self._finish(t0)
        self._check(cmd)
        if self.gait_state is None:
            samples, self.gait_state = self._lead_in(cmd)
            return self._decision("cycle", t0, samples, cmd, True, 1.0)
        sched = walk_schedule(replace(cmd, final=False), self.gait_state, self.params, self.gait)
        samples, scale = cycle_samples(sched, self.settings.samples, self.settings.executor)
        self.gait_state = sched.end_state
        return self._decision("cycle", t0, samples, cmd, False, scale)

    def _lead_in(self, cmd: WalkCommand) -> tuple[NDArray[np.int8], GaitState]:
        """The lead-in cycle from standing and the gait state it leaves: the first
        ``samples`` executor samples of ``cmd``'s schedule from standing with a stand of half
        the cycle (the stand, then pair 0's lead-in swing to the start of its first stance);
        the feet then stand where the gait's lead-in leaves them, pair 0 due next."""
        ex = self.settings.executor
        cycle_s = self.settings.samples * ex.sample_period_s
        gait = replace(self.gait, stand_s=max(0.0, cycle_s - self.gait.substep_s))
        sched = walk_schedule(replace(cmd, final=False), None, self.params, gait)
        samples = executor_samples(sched, ex)[1 : self.settings.samples + 1]
        sigma = limb_pair_signs(self.params)
        first = float(np.asarray(cmd.substeps_m, dtype=float).reshape(-1)[0])
        offsets = [0.5 * sigma[i] * first if i in DIAGONAL_PAIRS[0] else 0.0 for i in range(4)]
        state = GaitState((offsets[0], offsets[1], offsets[2], offsets[3]), 0, (0.0, 0.0))
        return samples, state

    def _check(self, cmd: WalkCommand) -> None:
        """Refuse a command the executor cannot play."""
        if cmd.turn_rad:
            raise ControlError(
                "the follower cannot send a turn in place: the gait executor holds the hip yaw "
                "at 0 while it plays a cycle"
            )
        if np.asarray(cmd.substeps_m).size == 0:
            raise ControlError("the walk controller returned a command with no sub-steps")
        due = 0 if self.gait_state is None else self.gait_state.next_pair
        if int(cmd.first_pair) != due:
            raise ControlError(
                f"the walk controller's command starts with pair {cmd.first_pair}, but pair "
                f"{due} is due next"
            )

    def _finish(self, t0: float) -> Decision:
        """Every corner reached: ``initial``; the robot stands, the walk is over."""
        self.path = None
        self.gait_state = None
        return self._decision("initial", t0)

    def _decision(
        self,
        kind: Literal["cycle", "initial", "idle"],
        t0: float,
        samples: NDArray[np.int8] | None = None,
        command: WalkCommand | None = None,
        lead_in: bool = False,
        scale: float = 1.0,
    ) -> Decision:
        """The :class:`Decision`, timed from ``t0`` (recorded in :attr:`decision_times_s`)."""
        theta = pack_theta(samples) if samples is not None else _EMPTY
        grid = samples if samples is not None else np.zeros((0, 4, 3), dtype=np.int8)
        progress = self._progress_m if self._progress_m is not None else 0.0
        dt = time.perf_counter() - t0
        if kind == "cycle":
            self.decision_times_s.append(dt)
        return Decision(kind, theta, grid, command, lead_in, self.corner_index, progress, scale, dt)
