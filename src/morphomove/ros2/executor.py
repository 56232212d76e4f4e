"""The authors' gait executor as a pure state machine driven by a clock (no ROS import).

What it emulates (facts file, "How the gait executor plays a cycle", and the executor's C#
source, ``Program.cs`` of the authors' repository: ``MoveRobotBySequence``,
``ExecuteTrajectory``, ``InitialPosition``, ``Mover.RotateTarget``):

* **A cycle** (``/theta_angles``, :meth:`GaitExecutor.receive_cycle`): the executor takes the
  busy flag, waits :attr:`~morphomove.sim.twin.command_path.ExecutorParams.pre_cycle_wait_s`
  (100 ms), returns the legs to standing (as ``initial`` below) if the four hip-yaw commands
  are not all 0, then writes one sample into its 12-angle command array every
  ``sample_period_s`` (10 ms), hip yaw 0, each joint clamped to the executor's limits; after
  the last sample it waits ``post_cycle_wait_s`` (10 ms), emits ``"request"`` (the
  ``/request_angles`` message) and drops the busy flag. A cycle arriving unasked plays the
  same way.
* **A cycle while one plays.** The executor in the authors' current source neither queues
  nor drops it: ``MoveRobotBySequence`` is started for every message, and two playbacks then
  write into the one array in turn (the later message's sample written last in a tick), each
  emitting its own request; the first to end drops the busy flag. That is
  :attr:`ExecutorConfig.rights_wait_s` ``None`` (the default). The executor's earlier version
  waited for the busy flag first (``_awaitRights(1)``: polled every 10 ms, given up after
  1 s, then played anyway): ``rights_wait_s=1.0``.
* **``initial``** (``morphogear_sudo_cmd``, :meth:`GaitExecutor.receive_command`): dropped while
  busy (the executor's ``ExecuteAction`` returns when it has no rights), else it takes the busy
  flag and returns the legs to standing one leg after another (rear right, front left, front
  right, rear left), each leg's three joints together at
  :attr:`ExecutorConfig.initial_speed_deg_s` (75 deg/s) in steps every
  :attr:`ExecutorConfig.initial_tick_s` (20 ms, the source's 50 Hz mover tick), each
  intermediate angle truncated toward zero to a whole degree: a leg with its hip yaw off by
  more than 3 deg lifts (femur 0, tibia -90), turns its yaw to 0 and sets down; a leg whose
  femur or tibia is more than 3 deg off lifts and sets down; every leg ends at the standing
  pose.
* **The 20 Hz publisher** (:meth:`GaitExecutor.publish_due`): the latest command array every
  ``publish_period_s`` (50 ms). The real one runs free; here its phase restarts at each
  cycle's first sample when :attr:`ExecutorConfig.sync_publisher` (the default), as the
  in-process twin's command path takes it
  (:func:`~morphomove.sim.twin.command_path.published_samples`), so a lockstep run reproduces
  the in-process one.

The command array is the executor's 12 angles [whole degrees], joint-type-major (0-3 hip yaw,
4-7 femur, 8-11 tibia), each group in the executor's leg order front right, rear right, rear
left, front left (:mod:`morphomove.ros2.joints`). The real executor's array starts at zeros
(its operator sends ``initial`` first); this one starts at :attr:`ExecutorConfig.stand_deg`,
the pose the twin is put down in.

Request timing: the request goes out ``post_cycle_wait_s`` after the last sample is written,
as the facts file and the in-process twin take it (the end of a cycle holds
:attr:`~morphomove.sim.twin.physics.TwinConfig.cycle_hold_s` in all there); the C# source also
keeps the last sample's own 10 ms delay before that wait, 10 ms more per cycle.

Time: every wait is taken from the time it was due, not from the tick that noticed it (a
timer without drift), within :data:`TIME_TOL_S`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from morphomove.ros2.joints import angles12_from_limbs, unpack_theta
from morphomove.sim.twin.command_path import DEFAULT_EXECUTOR, ExecutorParams

__all__ = [
    "INITIAL_ORDER",
    "TIME_TOL_S",
    "ExecutorConfig",
    "GaitExecutor",
]

TIME_TOL_S = 1e-6
"""Two times within this [s] are the same instant (sim time is a float sum of ticks)."""

INITIAL_ORDER: tuple[int, int, int, int] = (1, 3, 0, 2)
"""The executor's leg indices in the order ``initial`` resets them: rear right, front left,
front right, rear left (its ``InitialPositionDirectional`` with the default direction)."""

_Action = Generator[float, None, None]
"""A playing action: yields the wait [s] before it goes on."""


@dataclass(frozen=True)
class ExecutorConfig:
    """The emulated executor's settings.

    Attributes
    ----------
    params : timing and joint limits (:class:`~morphomove.sim.twin.command_path.ExecutorParams`)
    stand_deg : (hip yaw, femur, tibia) of the standing pose [whole deg]; the authors'
        executor has 0, -25, -65 (the ``lab`` robot's), the node takes the twin robot's own
    initial_speed_deg_s : joint speed of ``initial`` [deg/s]
    initial_tick_s : step period of ``initial``'s joint moves [s]
    reset_tol_deg : a joint further than this from standing is reset [deg]
    rights_wait_s : a cycle arriving while busy waits this long for the busy flag before it
        plays anyway [s]; ``None``: it plays at once (module docstring)
    sync_publisher : the 20 Hz publisher's phase restarts at each cycle's first sample
    """

    params: ExecutorParams = DEFAULT_EXECUTOR
    stand_deg: tuple[int, int, int] = (0, -25, -65)
    initial_speed_deg_s: float = 75.0
    initial_tick_s: float = 0.02
    reset_tol_deg: float = 3.0
    rights_wait_s: float | None = None
    sync_publisher: bool = True

    def __post_init__(self) -> None:
        if self.initial_speed_deg_s <= 0 or self.initial_tick_s <= 0:
            raise ValueError("initial_speed_deg_s and initial_tick_s must be positive")
        if self.rights_wait_s is not None and self.rights_wait_s < 0:
            raise ValueError(f"rights_wait_s must be >= 0 or None, got {self.rights_wait_s}")


@dataclass
class _Running:
    wake_s: float
    seq: int
    action: _Action = field(compare=False)


def _trunc(x: float) -> int:
    """C#'s ``(sbyte)`` cast of a float: toward zero."""
    return math.trunc(x)


class GaitExecutor:
    """The gait executor (module docstring), advanced by :meth:`step` every control tick.

    Parameters
    ----------
    config : :class:`ExecutorConfig`
    log : called with one line for each message it drops or cannot play (``None``: silent)
    """

    def __init__(
        self, config: ExecutorConfig | None = None, log: Callable[[str], None] | None = None
    ):
        self.config = config if config is not None else ExecutorConfig()
        self._log = log if log is not None else (lambda _text: None)
        stand = np.array(self.config.stand_deg, dtype=np.int64)
        self._cmd = np.repeat(stand, 4)  # joint-type-major, 4 legs each
        lim = self.config.params.limits_deg
        self._low = np.repeat(lim[:, 0].astype(np.int64), 4)
        self._high = np.repeat(lim[:, 1].astype(np.int64), 4)
        self._running: list[_Running] = []
        self._seq = 0
        self._rights = True
        self._requests = 0
        self._now = 0.0
        self._next_publish_s: float | None = None
        self.last_request_s: float | None = None
        """When the last ``/request_angles`` was emitted [s] (``None``: never)."""
        self.cycles_received = 0
        """Cycles accepted by :meth:`receive_cycle`."""

    # ------------------------------------------------------------------ state
    @property
    def command_deg(self) -> NDArray[np.int8]:
        """(12,) the command array [whole deg], joint-type-major (module docstring)."""
        return self._cmd.astype(np.int8)

    @property
    def busy(self) -> bool:
        """The busy flag of ``/robot_state`` (the executor's ``!controlRights``)."""
        return not self._rights

    @property
    def idle(self) -> bool:
        """Nothing plays or waits to play."""
        return not self._running

    # ------------------------------------------------------------------ inputs
    def receive_cycle(self, data: NDArray[np.integer] | list[int], now_s: float) -> None:
        """A ``/theta_angles`` message at ``now_s`` [s]: 8 x N whole-degree samples (layout
        ignored, N = len / 8; :func:`~morphomove.ros2.joints.unpack_theta`).

        Raises
        ------
        ValueError
            ``data`` is empty or not 8 x N values (nothing is played).
        """
        samples = unpack_theta(data)  # (N, 4, 3) package order, yaw 0
        twelve = np.stack([angles12_from_limbs(s) for s in samples]).astype(np.int64)
        self.cycles_received += 1
        self._start(self._cycle(twelve), now_s)

    def receive_command(self, text: str, now_s: float) -> bool:
        """A ``morphogear_sudo_cmd`` message at ``now_s`` [s]; whether it was acted on
        (``initial`` while not busy; the executor's other commands run its built-in gaits,
        which are not emulated: logged and dropped)."""
        name = text.split("_", 1)[0]
        if name != "initial":
            self._log(f"morphogear_sudo_cmd {text!r}: not emulated, dropped")
            return False
        if self.busy:
            self._log("morphogear_sudo_cmd 'initial' while busy: dropped, as the executor does")
            return False
        self._start(self._initial_action(), now_s)
        return True

    # ------------------------------------------------------------------ clock
    def step(self, now_s: float) -> int:
        """Run everything due by ``now_s`` [s]; the number of ``/request_angles`` to publish
        now."""
        self._now = max(self._now, now_s)
        self._requests = 0
        while True:
            due = [r for r in self._running if r.wake_s <= now_s + TIME_TOL_S]
            if not due:
                break
            r = min(due, key=lambda x: (x.wake_s, x.seq))
            self._now = r.wake_s
            try:
                wait = next(r.action)
            except StopIteration:
                self._running.remove(r)
                continue
            r.wake_s += wait
        self._now = now_s
        return self._requests

    def publish_due(self, now_s: float) -> NDArray[np.int8] | None:
        """The command array when the 20 Hz publisher sends it at ``now_s`` [s] (call after
        :meth:`step` every tick), else ``None``."""
        period = self.config.params.publish_period_s
        if self._next_publish_s is None:
            self._next_publish_s = now_s
        if now_s + TIME_TOL_S < self._next_publish_s:
            return None
        while self._next_publish_s <= now_s + TIME_TOL_S:
            self._next_publish_s += period
        return self.command_deg

    # ------------------------------------------------------------------ actions
    def _start(self, action: _Action, now_s: float) -> None:
        """Run ``action`` at once up to its first wait (as a C# ``async`` method runs up to
        its first ``await`` in the caller), then from :meth:`step`."""
        self._seq += 1
        self._now = now_s
        try:
            wait = next(action)
        except StopIteration:
            return
        self._running.append(_Running(now_s + wait, self._seq, action))

    def _write(self, index: int, value: int) -> None:
        """The executor's ``Mover.RotateTo``: clamp to the joint's limits and write."""
        self._cmd[index] = min(max(int(value), int(self._low[index])), int(self._high[index]))

    def _cycle(self, samples: NDArray[np.int64]) -> _Action:
        """``MoveRobotBySequence`` with its ``ExecuteTrajectory`` (module docstring)."""
        p = self.config.params
        wait = self.config.rights_wait_s
        if wait is not None:  # the earlier executor's _awaitRights
            polls = 0
            while self.busy and polls <= round(wait / p.sample_period_s):
                polls += 1
                yield p.sample_period_s
        self._rights = False
        yield p.pre_cycle_wait_s
        if np.any(self._cmd[0:4] != 0):
            yield from self._initial_position()
        for k, sample in enumerate(samples):
            for leg in range(4):
                self._write(leg, 0)
            for i in range(4, 12):
                self._write(i, int(sample[i]))
            if k == 0 and self.config.sync_publisher:
                self._next_publish_s = self._now
            if k < len(samples) - 1:
                yield p.sample_period_s
        # 10 ms after the last sample (module docstring, Request timing)
        yield p.post_cycle_wait_s
        self._requests += 1
        self.last_request_s = self._now
        self._rights = True

    def _initial_action(self) -> _Action:
        """``ExecuteInitialPosition`` through ``ExecuteAction``: busy while it runs."""
        self._rights = False
        yield from self._initial_position()
        self._rights = True

    def _initial_position(self) -> _Action:
        """``InitialPositionDirectional`` (module docstring)."""
        yaw0, femur0, tibia0 = self.config.stand_deg
        tol = self.config.reset_tol_deg
        for leg in INITIAL_ORDER:
            yaw, femur, tibia = (int(self._cmd[leg + 4 * j]) for j in range(3))
            if abs(yaw) > tol:
                yield from self._rotate_leg(leg, (yaw, 0, -90))
                yield from self._rotate_leg(leg, (0, 0, -90))
            elif abs(femur - femur0) > tol or abs(tibia - tibia0) > tol:
                yield from self._rotate_leg(leg, (0, 0, -90))
            yield from self._rotate_leg(leg, (yaw0, femur0, tibia0))

    def _rotate_leg(self, leg: int, target: tuple[int, int, int]) -> _Action:
        """``RotateLegAsync``: the leg's three joints move together to ``target`` [deg],
        each as ``Mover.RotateTarget`` steps it; done when the slowest is."""
        step = self.config.initial_speed_deg_s * self.config.initial_tick_s
        paths = [self._joint_path(leg + 4 * j, float(target[j]), step) for j in range(3)]
        ticks = max(len(path) for path in paths)
        for t in range(ticks):
            for j, path in enumerate(paths):
                if t < len(path):
                    self._write(leg + 4 * j, path[t])
            if t < ticks - 1:
                yield self.config.initial_tick_s

    def _joint_path(self, index: int, target: float, step: float) -> list[int]:
        """The angles ``Mover.RotateTarget`` writes, one per mover tick, from the joint's
        command to ``target`` (the last one the target itself; cut short where an angle would
        leave the joint's limits, as the source returns there)."""
        initial = float(self._cmd[index])
        delta = target - initial
        if abs(delta) < 0.01:
            return [_trunc(target)]
        sign = 1.0 if delta > 0 else -1.0
        out: list[int] = []
        travelled = 0.0
        while True:
            if abs(delta) - travelled <= step:
                out.append(_trunc(initial + delta))
                return out
            travelled += step
            goal = initial + sign * travelled
            if goal < self._low[index] or goal > self._high[index]:
                return out or [int(self._cmd[index])]
            out.append(_trunc(goal))
