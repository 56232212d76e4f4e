"""The robot node's twin: the plant as ``morphomove mission`` builds it, with the stm layer,
the mocap tap and the control tick, over the :class:`~morphomove.sim.twin.plant.TwinPlant`'s
public attributes (no ROS import).

:class:`RobotTwin` builds the plant from the scenario and seed exactly as a mission does
(:func:`morphomove.mission.setup.resolve_plant` on the true world: hidden obstacles are real
to the twin) and puts it down at the scenario's start, heading 0 (the mission loop's
``stand_at_start``). A control tick on the legs is ``TwinPlant.sim.walk_tick`` (the executor's
10 ms sample period with the servo chain inside it, the sensing after it), the servos commanded
through ``TwinPlant.sim.servos.command`` whenever the stm layer's angles change (re-sending the
same goal changes nothing in the servo chain), as the twin's own command path does
(:func:`morphomove.sim.twin.walk.hold`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from morphomove.gait.stance import standing_pose_rad
from morphomove.mission.setup import check_start_on_the_ground, resolve_plant
from morphomove.ros2.executor import GaitExecutor
from morphomove.ros2.mocap import (
    FALLBACK_RATE_HZ,
    MarkerFrame,
    MeasurementTap,
    MocapPose,
    estimated_pose,
    measured_poses,
)
from morphomove.ros2.stm import StmLayer
from morphomove.sim.twin.plant import TwinPlant
from morphomove.world.scenario import Scenario

__all__ = ["RobotTwin"]


class RobotTwin:
    """The twin the robot node runs (module docstring).

    Parameters
    ----------
    scenario : the world, robot profile and simulator settings
    seed : the plant's seed
    marker : the published rigid body's frame
    say : log lines

    Raises
    ------
    ScenarioError
        A start above the ground, an unknown sensor or robot, as ``morphomove mission``.
    TypeError
        The scenario's plant is not the MuJoCo twin.
    """

    def __init__(
        self, scenario: Scenario, seed: int, marker: MarkerFrame, say: Callable[[str], None]
    ) -> None:
        check_start_on_the_ground(scenario)
        truth = scenario.true_world() if scenario.hidden_boxes else scenario
        plant = resolve_plant("twin", truth, seed)
        if not isinstance(plant, TwinPlant):  # pragma: no cover - the registry's twin
            raise TypeError(f"the robot node needs the MuJoCo twin, got {type(plant).__name__}")
        self.plant: TwinPlant = plant
        self.marker = marker
        self.start_xy = np.array(scenario.start[:2], dtype=float)
        plant.reset(np.array([self.start_xy[0], self.start_xy[1], 0.0]), 0.0)
        stand = standing_pose_rad(plant.params, plant.gait)
        self.stand_rad: NDArray[np.float64] = np.asarray(stand, dtype=float).reshape(4, 3)
        stand_deg = np.round(np.degrees(self.stand_rad)).astype(np.int64)
        self.stand_deg: tuple[int, int, int] = (
            int(stand_deg[0, 0]),
            int(stand_deg[0, 1]),
            int(stand_deg[0, 2]),
        )
        self.stm = StmLayer(stand_deg)
        self._sent = self.stm.angles_deg  # the servos hold the standing pose of the reset
        self.tap = MeasurementTap(plant.sensing)
        self.measures = plant.sensing.name != "onboard"
        if not self.measures:
            say(
                f"the {plant.sensing.name!r} sensor measures no absolute pose: the mocap topics "
                f"carry the robot's own estimate at {FALLBACK_RATE_HZ:g} Hz"
            )
        self._next_estimate_s = self.clock_s
        self._last_encoder = plant.encoder_rad()
        self._last_encoder_s = self.clock_s
        self.encoder_rate = np.zeros(12)

    # ------------------------------------------------------------------ state
    @property
    def clock_s(self) -> float:
        """The sim time [s]."""
        return self.plant.clock_s

    @property
    def tick_s(self) -> float:
        """The control tick [s] (the executor's sample period)."""
        return float(self.plant.config.executor.sample_period_s)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The 12 joints' names (the MJCF's and the exported URDF's), in servo order."""
        return tuple(self.plant.layout.joint_names)

    def tilt_deg(self) -> float:
        """The tilt the robot estimates from its own attitude [deg]."""
        pose = self.plant.observe()
        c = math.cos(pose.roll_rad) * math.cos(pose.pitch_rad)
        return math.degrees(math.acos(max(-1.0, min(1.0, c))))

    # ------------------------------------------------------------------ tick
    def run_executor(self, executor: GaitExecutor) -> tuple[int, NDArray[np.int8] | None]:
        """The executor's part of a tick at the current sim time: run what is due, hand the
        20 Hz command array (when sent now) to the stm layer; ``(requests to publish, the
        array sent or None)``."""
        now = self.clock_s
        requests = executor.step(now)
        array = executor.publish_due(now)
        if array is not None:
            self.stm.take_angles(array, "/angles_control_mg")
        return requests, array

    def command_servos(self) -> None:
        """Send the stm layer's goals to the servos when they changed."""
        deg = self.stm.angles_deg
        if not np.array_equal(deg, self._sent):
            self.plant.sim.servos.command(self.stm.goals_rad())
            self._sent = deg

    def legs_tick(self) -> None:
        """One control tick on the legs (the rotors off).

        Raises
        ------
        PlantFailure
            The twin fell, collided or diverged.
        """
        self.plant.sim.rotors.off()
        self.plant.sim.walk_tick("walking")

    def after_tick(self) -> None:
        """Encoder rates over the tick."""
        enc = self.plant.encoder_rad()
        dt = self.clock_s - self._last_encoder_s
        if dt > 0:
            self.encoder_rate = (enc - self._last_encoder) / dt
        self._last_encoder, self._last_encoder_s = enc, self.clock_s

    def mocap_poses(self) -> list[MocapPose]:
        """The poses to publish after this tick: the sensor's measurements since the last
        call (or the estimate at :data:`FALLBACK_RATE_HZ`, for a sensor with none)."""
        taken = self.tap.take()
        if self.measures:
            return measured_poses(taken, self.marker)
        now = self.clock_s
        if now + 1e-9 < self._next_estimate_s:
            return []
        self._next_estimate_s += (
            1.0
            / FALLBACK_RATE_HZ
            * max(1, math.floor((now - self._next_estimate_s) * FALLBACK_RATE_HZ) + 1)
        )
        s = self.plant.flight_state()
        return [estimated_pose(now, s.position_m, s.rotation, self.marker)]
