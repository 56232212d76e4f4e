"""``morphomove ros2 robot``: the MuJoCo twin as the real MorphoGear on a ROS 2 graph.

:class:`RobotNode` speaks the real robot's topics (:data:`~morphomove.ros2.topics.ROBOT_TOPICS`)
so that a node written for the real robot cannot tell: the stm layer
(:mod:`~morphomove.ros2.stm`), the gait executor (:mod:`~morphomove.ros2.executor`, on by
default), motion capture (:mod:`~morphomove.ros2.mocap`), the flight node (the flight
module's, when installed) and the ROS conventions (:mod:`~morphomove.ros2.conventions`).

The twin is built exactly as ``morphomove mission`` builds it from the scenario and seed
(:func:`morphomove.mission.setup.resolve_plant` on the true world, hidden obstacles included;
the robot put down at the scenario's start, heading 0), and advanced in control ticks of the
executor's sample period (10 ms): each tick the node takes the messages that arrived, runs the
executor, hands the 20 Hz command array to the stm layer and the servos, steps the physics
(``TwinSim.walk_tick``, or the autopilot's flight ticks while it owns the rotors), then
publishes what is due. Ticks are at sim times ``t0 + k * 10 ms`` (``t0``: when the robot
stood, after the reset's settling); :attr:`RobotOptions.duration_s`,
:attr:`RobotOptions.pause_mocap` count from ``t0``.

Clocks (:attr:`RobotOptions.clock`):

* ``realtime`` paces sim time to the wall clock (a tick waits, processing messages, until its
  wall time; a machine too slow for real time runs behind and says so once).
* ``lockstep`` runs as fast as the physics allows and publishes ``/clock``. While the executor
  waits for the answer to its request, sim time stops once the executor's own wait after the
  cycle and a fixed :data:`COMPUTE_HOLD_S` have passed (the in-process twin's
  ``TwinConfig.cycle_hold_s`` holds the same), so that a lockstep run reproduces the in-process
  mission; sim time also stands still from the first mocap pose until the first message to the
  robot.
  Either wait gives up after :attr:`RobotOptions.answer_timeout_s` of wall time (logged; the
  robot stands on, its clock running).

A twin failure (a fall, a collision) ends the run with its status; a malformed message is
logged and dropped (:attr:`RobotNode.dropped`), never ends it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from morphomove.ros2.executor import ExecutorConfig, GaitExecutor
from morphomove.ros2.mocap import MarkerFrame
from morphomove.ros2.robot_io import RobotIO
from morphomove.ros2.robot_twin import RobotTwin
from morphomove.sim.plant import PlantFailure
from morphomove.world.scenario import Scenario

__all__ = [
    "CLOCKS",
    "COMPUTE_HOLD_S",
    "DEFAULT_ANSWER_TIMEOUT_S",
    "NODE_NAME",
    "SPIN_EVERY_TICKS",
    "RobotNode",
    "RobotOptions",
    "RobotRunResult",
]

CLOCKS = ("realtime", "lockstep")
"""The robot node's clocks (module docstring)."""

COMPUTE_HOLD_S = 0.01
"""Lockstep: sim time runs this long after a request before it waits for the answer [s]: the
controller's fixed compute time in the default ``TwinConfig.cycle_hold_s`` (the node takes
the twin's own: :attr:`RobotNode.compute_hold_s`)."""

DEFAULT_ANSWER_TIMEOUT_S = 10.0
"""Lockstep: wall time the robot waits for an answer (or a first message) before its clock
runs on [s]."""

SPIN_EVERY_TICKS = 10
"""Lockstep (and a realtime run behind the wall clock): the node takes the messages that
arrived every this many control ticks (100 ms of sim time), and at once while it waits for an
answer; a realtime run takes them while it waits for each tick's wall time. (A look at the
graph costs more than a tick of physics on a loaded machine.)"""

NODE_NAME = "morphogear_twin"
"""The robot node's ROS name."""


HEARTBEAT_S = 0.1
"""Lockstep: while sim time stands still, the last mocap pose is published again this often
[s of wall time] (:meth:`~morphomove.ros2.robot_io.RobotIO.heartbeat`)."""


@dataclass(frozen=True)
class RobotOptions:
    """How :class:`RobotNode` runs.

    Attributes
    ----------
    scenario : the world the twin stands and collides in (a loaded
        :class:`~morphomove.world.scenario.Scenario`; its ``simulator`` section picks the
        robot profile, sensor, disturbance, servo)
    seed : the plant's seed, as ``morphomove mission --seed``
    clock : ``realtime`` or ``lockstep`` (module docstring)
    gait_executor : run the gait executor (``False``: the stm layer takes ``/angles_control_mg``
        from an external executor, and no executor topic is served)
    marker : the published rigid body's frame (:class:`~morphomove.ros2.mocap.MarkerFrame`)
    pause_mocap : ``(start_s, duration_s)`` [sim s from the start]: no mocap pose published in
        that window (fault injection); ``None``: none
    duration_s : stop after this much sim time [s]; ``None``: run until shut down
    answer_timeout_s : lockstep: wall time to wait for an answer [s]
    executor : the executor's settings (its standing pose is replaced by the robot's own)
    """

    scenario: Scenario
    seed: int = 0
    clock: Literal["realtime", "lockstep"] = "realtime"
    gait_executor: bool = True
    marker: MarkerFrame = field(default_factory=MarkerFrame)
    pause_mocap: tuple[float, float] | None = None
    duration_s: float | None = None
    answer_timeout_s: float = DEFAULT_ANSWER_TIMEOUT_S
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)

    def __post_init__(self) -> None:
        if self.clock not in CLOCKS:
            raise ValueError(f"clock must be one of {', '.join(CLOCKS)}, got {self.clock!r}")
        if self.duration_s is not None and not self.duration_s > 0:
            raise ValueError(f"duration_s must be positive, got {self.duration_s}")
        if self.pause_mocap is not None:
            start, length = self.pause_mocap
            if not (math.isfinite(start) and start >= 0 and math.isfinite(length) and length > 0):
                raise ValueError(f"pause_mocap needs start >= 0, duration > 0: {self.pause_mocap}")
        if not self.answer_timeout_s > 0:
            raise ValueError(f"answer_timeout_s must be positive, got {self.answer_timeout_s}")


@dataclass(frozen=True)
class RobotRunResult:
    """How a run ended: ``ended`` is ``duration`` (the sim time limit), ``shutdown`` (the
    context ended, or :meth:`RobotNode.stop`) or ``failure`` (the twin's ``status`` and
    ``message``); ``sim_s`` the sim time run [s]; ``wall_s`` the wall time [s]; ``cycles``
    the gait cycles played."""

    ended: str
    sim_s: float
    wall_s: float
    cycles: int
    status: str = ""
    message: str = ""


class RobotNode:
    """The twin on the ROS 2 graph of ``context`` (module docstring).

    Parameters
    ----------
    context : an initialised rclpy context (:func:`morphomove.ros2.graph.ros_session`)
    options : :class:`RobotOptions`
    say : where the node's log lines go (``None``: the node's ROS logger)

    Attributes
    ----------
    node : the rclpy node
    twin : the plant and its stm layer, mocap tap and ticks (:class:`~.robot_twin.RobotTwin`)
    executor : the gait executor (``None`` with ``gait_executor=False``)
    dropped : the malformed messages dropped, one line each
    """

    def __init__(
        self, context: Context, options: RobotOptions, say: Callable[[str], None] | None = None
    ) -> None:
        self.options = options
        self.node = Node(NODE_NAME, context=context)
        self.say: Callable[[str], None] = (
            say if say is not None else (lambda text: self.node.get_logger().info(text))
        )
        self.dropped: list[str] = []
        self.twin = RobotTwin(options.scenario, options.seed, options.marker, self.say)
        self.executor: GaitExecutor | None = None
        if options.gait_executor:
            cfg = replace(options.executor, stand_deg=self.twin.stand_deg)
            self.executor = GaitExecutor(cfg, self.say)
        self._spinner = SingleThreadedExecutor(context=context)
        self._spinner.add_node(self.node)
        self.io = RobotIO(self, lockstep=options.clock == "lockstep")
        self._first_message = False
        self._stop = False
        self._pending_requests = 0
        twin_cfg = self.twin.plant.config
        waits = twin_cfg.executor.pre_cycle_wait_s + twin_cfg.executor.post_cycle_wait_s
        self.compute_hold_s = max(0.0, twin_cfg.cycle_hold_s - waits)
        """Lockstep: sim time after a request before the wait for its answer [s] (the twin's
        ``cycle_hold_s`` less the executor's own waits)."""

    # ------------------------------------------------------------------ inputs
    def drop(self, text: str) -> None:
        """Log and count a malformed message."""
        self.dropped.append(text)
        self.say(f"dropped: {text}")

    def received(self) -> None:
        """A message reached the robot (ends lockstep's wait for the first one)."""
        self._first_message = True

    def stop(self) -> None:
        """End :meth:`run` at its next tick (from another thread too)."""
        self._stop = True

    @property
    def now_s(self) -> float:
        """The sim time [s]."""
        return self.twin.clock_s

    # ------------------------------------------------------------------ loop
    def spin_some(self, timeout_s: float = 0.0, max_callbacks: int = 200) -> None:
        """Take the messages that arrived (waiting up to ``timeout_s`` [s] for the first)."""
        count = self.io.callbacks
        self._spinner.spin_once(timeout_sec=timeout_s)
        for _ in range(max_callbacks):  # more may be ready: until a look finds none
            if self.io.callbacks == count:
                break
            count = self.io.callbacks
            self._spinner.spin_once(timeout_sec=0.0)

    def _awaiting(self) -> bool:
        """Lockstep: whether sim time stands still now (module docstring)."""
        if not self._first_message:  # once the first pose is out (a flight needs one)
            return self.io.pose_published
        ex = self.executor
        if ex is None or not ex.idle or ex.last_request_s is None:
            return False
        if self.io.answered_since(ex.last_request_s):
            return False
        return self.now_s >= ex.last_request_s + self.compute_hold_s - 1e-9

    def _holding(self) -> bool:
        """Lockstep: whether the executor's last request is still inside its compute hold
        (sim time runs on to the point where the in-process twin's controller reads the
        pose, then stops)."""
        ex = self.executor
        return (
            ex is not None
            and ex.last_request_s is not None
            and self.now_s < ex.last_request_s + self.compute_hold_s - 1e-9
        )

    def _send_requests(self) -> None:
        """Lockstep: publish the executor's requests held back to the moment the clock stops
        for the answer, after the poses up to then: the answer is planned on the pose of that
        moment, as the in-process twin's controller plans on it (so a lockstep run repeats)."""
        for _ in range(self._pending_requests):
            self.io.publish_request()
        self._pending_requests = 0

    def _wait_answer(self) -> None:
        """Lockstep: process messages until the answer (or a first message) arrives or the
        wall timeout passes; then the clock runs on."""
        end = time.monotonic() + self.options.answer_timeout_s
        beat = time.monotonic() + HEARTBEAT_S
        while self._awaiting() and not self._stop:
            if time.monotonic() >= beat:
                self.io.heartbeat()
                beat += HEARTBEAT_S
            if time.monotonic() >= end:
                what = "first message" if not self._first_message else "answer to the request"
                self.say(
                    f"no {what} within {self.options.answer_timeout_s:g} s of wall time: the "
                    "robot stands on, its clock running"
                )
                self._first_message = True
                self.io.give_up_waiting()
                return
            self.spin_some(timeout_s=0.05)

    def run(self) -> RobotRunResult:
        """Run until the sim time limit, a twin failure or the context's shutdown."""
        opts = self.options
        wall0 = time.monotonic()
        t0 = self.twin.clock_s
        self.io.publish_latched()
        lockstep = opts.clock == "lockstep"
        behind_said, lag, tick = False, 0.0, 0
        while self.node.context.ok() and not self._stop:
            elapsed = self.twin.clock_s - t0
            if opts.duration_s is not None and elapsed >= opts.duration_s - 1e-9:
                return self._result("duration", wall0, t0)
            every = 1 if self.io.flight_owns_rotors() else SPIN_EVERY_TICKS  # 20 Hz setpoints
            if (lockstep or lag > 0) and tick % every == 0:
                self.spin_some()
            tick += 1
            if lockstep and self._pending_requests and (self._awaiting() or not self._holding()):
                self._send_requests()
            if lockstep and self._awaiting():
                self._wait_answer()
            try:
                self._tick(elapsed)
            except PlantFailure as exc:
                self.say(f"the twin ended the run: {exc.status.value}: {exc}")
                return self._result("failure", wall0, t0, exc.status.value, str(exc))
            if not lockstep:
                lag = self._pace(wall0 + (self.twin.clock_s - t0))
                if lag > 0.5 and not behind_said:
                    self.say(f"running {lag:.2f} s behind real time (the machine is too slow)")
                    behind_said = True
        return self._result("shutdown", wall0, t0)

    def _pace(self, wall_due: float) -> float:
        """Process messages until the wall clock reaches ``wall_due``; how late it is [s]."""
        while not self._stop:
            left = wall_due - time.monotonic()
            if left <= 0:
                return -left
            self.spin_some(timeout_s=left)
        return 0.0

    def _tick(self, elapsed_s: float) -> None:
        """One control tick at the current sim time (module docstring)."""
        now = self.twin.clock_s
        if self.executor is not None:
            requests, array = self.twin.run_executor(self.executor)
            if self.options.clock == "lockstep":  # sent when the clock stops for the answer
                self._pending_requests += requests
            else:
                for _ in range(requests):
                    self.io.publish_request()
            if array is not None:
                self.io.publish_angles(array)
        self.twin.command_servos()
        if not self.io.flight_owns_rotors():
            self.twin.legs_tick()
        else:
            self.io.flight_step(now + self.twin.tick_s)
        mocap_on = not self._mocap_paused(elapsed_s)
        self.io.after_tick(self.twin.clock_s, mocap_on)

    def _mocap_paused(self, elapsed_s: float) -> bool:
        window = self.options.pause_mocap
        if window is None:
            return False
        return window[0] - 1e-9 <= elapsed_s < window[0] + window[1] - 1e-9

    def _result(
        self, ended: str, wall0: float, t0: float, status: str = "", message: str = ""
    ) -> RobotRunResult:
        cycles = self.executor.cycles_received if self.executor is not None else 0
        return RobotRunResult(
            ended, self.twin.clock_s - t0, time.monotonic() - wall0, cycles, status, message
        )

    def close(self) -> None:
        """Destroy the node (its endpoints leave the graph)."""
        self._spinner.remove_node(self.node)
        self._spinner.shutdown(timeout_sec=0.0)
        self.node.destroy_node()

    def describe(self) -> dict[str, Any]:
        """What the node runs, JSON-ready (printed at the start)."""
        return {
            "node": NODE_NAME,
            "scenario": self.options.scenario.name,
            "seed": self.options.seed,
            "robot": self.options.scenario.spec.simulator.robot,
            "clock": self.options.clock,
            "gait_executor": self.options.gait_executor,
            "start_m": [round(float(v), 4) for v in np.asarray(self.twin.start_xy)],
        }
