"""The robot node's tick (executor, stm layer, servos, physics; no ROS) reproduces the
in-process twin's command path: two gait cycles played through the emulated executor, with the
lockstep hold between them, leave the twin where ``TwinPlant.walk`` leaves it."""

from __future__ import annotations

import numpy as np

from morphomove.control.commands import WalkCommand
from morphomove.mission.setup import resolve_plant
from morphomove.ros2.executor import ExecutorConfig, GaitExecutor
from morphomove.ros2.joints import pack_theta
from morphomove.ros2.mocap import MarkerFrame
from morphomove.ros2.robot_node import COMPUTE_HOLD_S
from morphomove.ros2.robot_twin import RobotTwin
from morphomove.sim.twin.command_path import executor_samples
from morphomove.sim.twin.walk import hold, walk_schedule
from morphomove.world.scenario import load_scenario

COMMANDS = (
    WalkCommand(np.array([0.06, 0.09, 0.1, 0.1]), final=False),
    WalkCommand(np.array([0.1, 0.08, 0.1, 0.07]), final=False),
)


def test_two_cycles_through_the_executor_match_the_in_process_walk() -> None:
    scenario = load_scenario("paper-barrier")
    # in process: the executor's 100 ms before the first cycle, then the twin's own walk
    plant = resolve_plant("twin", scenario, 3)
    plant.reset(np.array([*scenario.start[:2], 0.0]), 0.0)
    hold(plant.sim, 0.1, [])
    for command in COMMANDS:
        plant.walk(command)
    want = plant.truth()
    # through the robot node's tick: a cycle arrives, plays, is asked for again
    twin = RobotTwin(scenario, 3, MarkerFrame(), lambda _t: None)
    ex = GaitExecutor(ExecutorConfig(stand_deg=twin.stand_deg))
    p, gait, state = twin.plant.params, twin.plant.gait, None
    for command in COMMANDS:
        sched = walk_schedule(command, state, p, gait)
        state = sched.end_state
        ex.receive_cycle(
            pack_theta(executor_samples(sched, twin.plant.config.executor)), twin.clock_s
        )
        asked = None
        while asked is None or twin.clock_s < asked + COMPUTE_HOLD_S - 1e-9:
            requests, _ = twin.run_executor(ex)
            if requests:
                asked = twin.clock_s
            twin.command_servos()
            twin.legs_tick()
    got = twin.plant.truth()
    assert abs(got.t_s - want.t_s) < 1e-9
    assert np.hypot(got.x_m - want.x_m, got.y_m - want.y_m) < 1e-6
    assert abs(got.yaw_rad - want.yaw_rad) < 1e-6
    assert got.x_m - scenario.start[0] > 0.3  # it walked
