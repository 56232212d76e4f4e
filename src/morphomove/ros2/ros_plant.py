"""The live robot as one more plant: :class:`RosPlant`, a :class:`~morphomove.sim.plant.PathPlant`
on the robot's ROS 2 topics, so that the mission loop (:func:`morphomove.mission.runner.
run_mission`) runs on it unchanged.

* :meth:`RosPlant.reset` waits for the robot's topics (:attr:`RosPlantConfig.robot_wait_s`;
  absent: :class:`~morphomove.errors.RobotUnavailableError` naming each missing topic, exit 5),
  for a pose, then checks the robot stands within :attr:`RosPlantConfig.start_tolerance_m` of
  the start: a live robot is not placed, it is where it is. The pose then is the datum: time 0
  and height 0 (standing) of the plan coordinates;
* :meth:`RosPlant.walk` plays one gait cycle: the walk follower's command as the executor's
  samples (:class:`~morphomove.ros2.gait_cycles.GaitCycles`) on ``/trajectory_size`` and
  ``/theta_angles``, then waits for ``/request_angles`` (watching ``/robot_state``) and
  returns the poses that arrived meanwhile;
* :meth:`RosPlant.fly` flies through the flight node (:mod:`~morphomove.ros2.ros_flight`);
* :meth:`RosPlant.observe` and :meth:`RosPlant.truth` are the latest measured pose: **a live
  robot has no truth**. The mission's records and metrics, which score the truth on a
  simulated plant, score the measurement here (the JSON's ``simulator.truth`` says so); a
  twin's true poses are only in its own bag.

Watchdogs (:mod:`~morphomove.ros2.watchdog`): before each gait cycle and while flying the pose
must be fresh; a stale one holds the robot (no new cycle; position hold), a lost one (or a
silent ``/robot_state``, or no ``/request_angles`` long after a cycle's end) ends the run: the
plant raises :class:`~morphomove.sim.plant.PlantFailure` ``aborted``, so the mission ends with
its result and JSON, and keeps the cause in :attr:`RosPlant.unavailable` for the command line's
exit 5. An interrupt (Ctrl-C) during a wait does the same with :attr:`RosPlant.interrupted`
set: ``/stop_mpc`` sent, the robot landed if it flies.

The plant is built by ``morphomove ros2 mission`` directly, not through the plant registry: it
needs a live node and session that the command owns, and ``mission --sim ros2`` would offer a
plant that cannot be built from a scenario and a seed alone.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.commands import BodyPose, FlyCommand, WalkCommand
from morphomove.errors import RobotUnavailableError
from morphomove.robot import MorphoGearParams
from morphomove.ros2.external import walk_external
from morphomove.ros2.gait_cycles import GaitCycles
from morphomove.ros2.graph import message_class
from morphomove.ros2.link import RosPlantConfig
from morphomove.ros2.mission_node import POSE_TOPIC, MissionNode, StampedPose
from morphomove.ros2.ros_flight import fly_on_graph, land_now
from morphomove.ros2.watchdog import PoseWatchdog, Staleness
from morphomove.sim.plant import PlantCapabilities, PlantFailure
from morphomove.status import ExitStatus

__all__ = ["RosPlant", "RosPlantConfig", "robot_topics"]

NO_TRUTH = (
    "none: a live robot has no ground truth; poses, metrics and records are the measured "
    "/vicon/morphogear poses (a twin's true poses are only in its own bag)"
)


def robot_topics(*, flight: bool, external: bool) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(inputs, outputs)``: the topics the robot must publish and subscribe to for a mission
    (``flight``: the flight node's too; ``external``: a follower's ``/corner_points``)."""
    inputs = [POSE_TOPIC, "/request_angles", "/robot_state"]
    outputs = ["/theta_angles", "/trajectory_size"]
    if flight:
        inputs.append("/state_info")
        outputs += ["/bounds_unity", "/mode_unity", "/arm_unity", "/takeoff_unity"]
        outputs += ["/setpose_unity", "/land_unity"]
    if external:
        outputs.append("/corner_points")
    return tuple(inputs), tuple(outputs)


def _no_check() -> None:
    return None


def _quiet(_text: str) -> None:
    return None


class RosPlant:
    """The live robot behind its ROS 2 topics (module docstring).

    Parameters
    ----------
    node : the :class:`~morphomove.ros2.mission_node.MissionNode`
    params : the robot (its gait cycles are built for it)
    world_size_m : the world's box [m] (the flight node's fence)
    config : :class:`RosPlantConfig`
    say : status lines (holds, aborts)
    check_interrupt : raises a caught interrupt again (the command line's
        ``raise_if_interrupted``); called in every wait
    interrupts : the exception types an interrupt arrives as
    """

    def __init__(
        self,
        node: MissionNode,
        params: MorphoGearParams,
        world_size_m: tuple[float, float, float],
        config: RosPlantConfig | None = None,
        *,
        say: Callable[[str], None] = _quiet,
        check_interrupt: Callable[[], None] = _no_check,
        interrupts: tuple[type[BaseException], ...] = (KeyboardInterrupt,),
    ) -> None:
        self.node, self.params = node, params
        self.world_size_m = world_size_m
        self.config = config if config is not None else RosPlantConfig()
        self.say, self.check_interrupt, self.interrupts = say, check_interrupt, interrupts
        self.cycles = GaitCycles(params)
        self.watch = PoseWatchdog(POSE_TOPIC, node.wall_s(), self.config.watchdog)
        self.needs_flight = True
        """Whether the flight node's topics must be there (set from the plan)."""
        self.external_path: NDArray[np.float64] | None = None
        """A walk leg for a separate follower (:mod:`~morphomove.ros2.external`), or None."""
        self.external_follower = False
        """Walk legs go through a separate follower node (``--follower external``)."""
        self.flying = False
        self.unavailable: RobotUnavailableError | None = None
        self.interrupted = False
        self._t0_s = 0.0
        self._z0_m = 0.0
        self._idle_wall_s = node.wall_s()

    # ------------------------------------------------------------------ declared
    @property
    def capabilities(self) -> PlantCapabilities:
        """Kind ``"ros2"``: a live robot, real time, no rotor-level flight (it flies through
        its autopilot), the mocap sensor; the clearance of :attr:`RosPlantConfig.clearance_m`."""
        return PlantCapabilities(
            name="ros2", clearance_m=self.config.clearance_m, sensor="mocap", realtime=True
        )

    def configuration(self) -> dict[str, Any]:
        """What the JSON's ``simulator`` records about the live run."""
        return {
            "plant": "a live robot on a ROS 2 graph",
            "truth": NO_TRUTH,
            "use_sim_time": self.node.use_sim_time,
            "follower": "external" if self.external_follower else "in-process",
            "watchdog": {
                "stale_s": self.config.watchdog.stale_s,
                "grace_s": self.config.watchdog.grace_s,
            },
        }

    # ------------------------------------------------------------------ poses
    def _pose(self, p: StampedPose) -> BodyPose:
        return p.body_pose(self._t0_s, self._z0_m, self.config.yaw_offset_rad)

    def observe(self) -> BodyPose:
        """The latest measured pose, plan coordinates (module docstring)."""
        latest = self.node.latest
        if latest is None:
            return BodyPose(0.0, 0.0, 0.0, 0.0, 0.0)
        return self._pose(latest)

    def truth(self) -> BodyPose:
        """The latest measured pose: a live robot has no truth (module docstring)."""
        return self.observe()

    def poses_since(self, k: int) -> list[BodyPose]:
        """The poses that arrived after the first ``k`` (at least the latest one)."""
        new = [self._pose(p) for p in self.node.poses[k:]]
        return new if new else [self.observe()]

    # ------------------------------------------------------------------ waiting
    def spin(self, timeout_s: float = 0.005) -> None:
        """One round of callbacks; the watchdog fed; a caught interrupt raised again."""
        self.node.spin_once(timeout_s)
        latest = self.node.latest
        if latest is not None:
            self.watch.feed(latest.wall_s)
        self.check_interrupt()

    def abort(self, message: str, topics: tuple[str, ...]) -> PlantFailure:
        """Record the robot as unavailable; the failure that ends the mission ``aborted``."""
        self.unavailable = RobotUnavailableError(message, topics)
        self.say(message)
        return PlantFailure(ExitStatus.ABORTED, message)

    def _fresh_pose(self) -> bool:
        """Whether the latest pose arrived within the watchdog's hold time (a lockstep robot
        standing still sends its last one again)."""
        latest = self.node.latest
        return latest is not None and (
            self.node.wall_s() - latest.wall_s < self.config.watchdog.stale_s
        )

    def guard(self, doing: str, now_wall_s: float | None = None) -> Staleness:
        """The watchdog's state now (or at ``now_wall_s``), its change said once; lost: the
        robot is stopped and the run aborted (raises :class:`PlantFailure`)."""
        wall = self.node.wall_s() if now_wall_s is None else now_wall_s
        report = self.watch.check(wall, doing)
        if report.line:
            self.say(report.line)
        if report.state is Staleness.LOST:
            message = self.watch.lost_message(wall)
            stale = [POSE_TOPIC]
            if self.node.wall_s() - self.node.robot_state_wall_s > self.config.watchdog.stale_s:
                stale.append("/robot_state")
            self.stop()
            raise self.abort(message + "; stale: " + ", ".join(stale), tuple(stale))
        return report.state

    def hold_until_fresh(self, doing: str) -> None:
        """Judge the pose as it was when the robot went idle (the controller's own compute
        time is not the robot's silence); stale: hold until a fresh one comes (or abort)."""
        if self.guard(doing, self._idle_wall_s) is Staleness.FRESH:
            return
        while self.guard(doing) is not Staleness.FRESH:
            self.spin(0.01)

    def interrupt(self) -> PlantFailure:
        """An interrupt arrived: stop the robot; the failure that ends the mission."""
        self.interrupted = True
        self.stop()
        return PlantFailure(ExitStatus.ABORTED, "interrupted")

    def stop(self) -> None:
        """``/stop_mpc`` (a separate follower stops answering), and land if flying."""
        empty = message_class("std_msgs/msg/Empty")()
        self.node.send("/stop_mpc", empty, timeout_s=0.5)
        if self.flying:
            land_now(self)

    # ------------------------------------------------------------------ the protocol
    def wait_for_robot(self) -> None:
        """Wait for the robot's topics (module docstring).

        Raises
        ------
        RobotUnavailableError
            A topic still absent after :attr:`RosPlantConfig.robot_wait_s`.
        """
        inputs, outputs = robot_topics(flight=self.needs_flight, external=self.external_follower)
        end = self.node.wall_s() + self.config.robot_wait_s
        missing = self.node.missing(inputs, outputs)
        while missing and self.node.wall_s() < end:
            self.spin(0.05)
            missing = self.node.missing(inputs, outputs)
        if missing:
            raise RobotUnavailableError(
                f"the robot did not answer within {self.config.robot_wait_s:g} s: nobody "
                f"publishes or subscribes to {', '.join(missing)}",
                tuple(missing),
            )

    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        """Wait for the robot, a fresh pose, and check it stands near ``position_m`` (the
        yaw is not checked: the walk follower corrects the heading); the pose there is the
        datum (module docstring).

        Raises
        ------
        RobotUnavailableError
            Topics absent, or no pose within the watchdog's grace time.
        PlantFailure
            ``aborted``: the robot stands too far from the start.
        """
        self.wait_for_robot()
        self.watch.restart(self.node.wall_s())
        k = len(self.node.poses)
        while len(self.node.poses) <= k and not self._fresh_pose():
            self.spin(0.02)
            if self.watch.classify(self.node.wall_s()) is Staleness.LOST:
                raise RobotUnavailableError(
                    self.watch.lost_message(self.node.wall_s()), (POSE_TOPIC,)
                )
        recent = self.node.poses[-10:]
        latest = recent[-1]
        self._t0_s = latest.stamp_s
        self._z0_m = float(np.mean([p.z_m for p in recent]))
        self._idle_wall_s = self.node.wall_s()
        here = self.observe()
        off = float(np.hypot(here.x_m - position_m[0], here.y_m - position_m[1]))
        if off > self.config.start_tolerance_m:
            raise PlantFailure(
                ExitStatus.ABORTED,
                f"the robot stands at ({here.x_m:.3f}, {here.y_m:.3f}), {off:.3f} m from the "
                f"start ({position_m[0]:.3f}, {position_m[1]:.3f}); tolerance "
                f"{self.config.start_tolerance_m} m: place it at the start",
            )
        return here

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        """One gait cycle on the executor's topics (module docstring); the poses received."""
        try:
            if self.external_path is not None:
                return walk_external(self)
            return self._walk(command)
        except self.interrupts:
            raise self.interrupt() from None

    def _walk(self, command: WalkCommand) -> list[BodyPose]:
        try:
            cycle = self.cycles.cycle(command)
        except ValueError as exc:
            raise PlantFailure(ExitStatus.CONTROL_FAILED, str(exc)) from None
        if cycle is None:
            return [self.observe()]
        self.hold_until_fresh("walking")
        k, n_req = len(self.node.poses), len(self.node.requests)
        size = message_class("std_msgs/msg/Int32")(data=cycle.size)
        theta = message_class("std_msgs/msg/Int8MultiArray")()
        theta.data = cycle.theta.tolist()
        self.node.send("/trajectory_size", size)
        self.node.send("/theta_angles", theta)
        self._wait_for_request(n_req, cycle.duration_s)
        self._idle_wall_s = self.node.wall_s()
        return self.poses_since(k)

    def _wait_for_request(self, n_req: int, duration_s: float) -> None:
        """Spin until the executor asks for the next cycle; abort when the robot falls silent
        (the watchdog, ``/robot_state``) or the request does not come in time."""
        clock0, wall0 = self.node.clock_s(), self.node.wall_s()
        margin = self.config.request_margin_s
        grace = self.config.watchdog.grace_s + 0.5  # the pose's watchdog first: it names both
        while len(self.node.requests) <= n_req:
            self.spin(0.005)
            self.guard("walking")
            wall = self.node.wall_s()
            if wall - max(self.node.robot_state_wall_s, wall0) > grace:
                raise self.abort(
                    f"the robot did not answer: no /robot_state for {grace:g} s during a gait "
                    "cycle; stale: /robot_state",
                    ("/robot_state",),
                )
            late_clock = self.node.clock_s() - clock0 > duration_s + margin
            late_wall = wall - wall0 > 4 * duration_s + 2 * margin
            if late_clock or late_wall:
                raise self.abort(
                    f"the robot did not answer: no /request_angles {margin:g} s after a "
                    f"{duration_s:.2f} s gait cycle; stale: /request_angles",
                    ("/request_angles",),
                )

    def fly(self, command: FlyCommand) -> list[BodyPose]:
        """Fly ``command`` through the flight node (:func:`~morphomove.ros2.ros_flight.
        fly_on_graph`); the poses received."""
        try:
            return fly_on_graph(self, command)
        except self.interrupts:
            raise self.interrupt() from None

    @property
    def datum_z_m(self) -> float:
        """The measured height of the robot standing at the start [m] (plan z = 0)."""
        return self._z0_m

    def mark_idle(self) -> None:
        """The robot waits for the mission from now on (pose ages are judged from here)."""
        self._idle_wall_s = self.node.wall_s()
