"""``morphomove ros2 mission [SCENARIO] [--seed N] [--objective NAME] [--json OUT] [--plot
OUT.png] [--record OUT] [--follower in-process|external] [--use-sim-time] ...``: the whole
walk-fly-walk mission on a live ROS 2 graph.

The same mission as ``morphomove mission`` (:func:`morphomove.mission.runner.run_mission`, the
same planner, walk follower and outputs), executed on whatever robot answers on the real
MorphoGear's topics: the twin behind them (``morphomove ros2 robot``) or the robot itself. The
robot is one more plant, :class:`~morphomove.ros2.ros_plant.RosPlant`, built here (not a
registry kind: it needs this command's live node). ``--follower external`` leaves the walk legs
to a separate follower node (``/corner_points`` out, ``initial`` back); the default decides every
gait cycle in-process. The mission follows the robot's ``/clock`` when it publishes one (a
robot run with ``--lockstep``; ``--use-sim-time`` from the start). The options that describe
a simulated plant (``--sim``, ``--disturbance``, ``--sensor``, ``--video``, ``--live``,
``--flight-controller``) have no meaning on a live robot and are not offered; ``--seed`` is
recorded.

The planner inflates obstacles by the twin's clearance for the same robot, as ``morphomove
mission`` plans for the twin, so that both plan the same route.

Exit codes: as ``mission`` (0 reached, 2 invalid input, 3 no path, 4 the mission ended without
reaching the goal), and 5: the robot did not answer (its topics absent at the start, after 10 s,
each one named; or its pose or executor silent during the run: then the JSON and figure are
written with status ``aborted``); 130 after Ctrl-C (``/stop_mpc`` sent, the robot landed if it
flew, the outputs written with status ``aborted``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from typing import Any

from morphomove.cli.mission import DEFAULT_SCENARIO as MISSION_DEFAULT
from morphomove.cli.options import (
    OPTION_KEYS,
    add_objective_option,
    add_scenario_argument,
    add_set_option,
    check_output_paths,
    horizon_int,
    non_negative_float,
    non_negative_int,
    walk_controller,
)
from morphomove.mission.options import DEFAULT_WALKER

__all__ = ["DEFAULT_SCENARIO", "FOLLOWERS", "register", "run"]

DEFAULT_SCENARIO = MISSION_DEFAULT
"""The default mission, as ``morphomove mission``'s."""


FOLLOWERS = ("in-process", "external")
"""Who follows the walk legs: the mission's own walk follower, or a separate follower node."""


def register(group: Any) -> None:
    """Add ``mission`` to the ``ros2`` group."""
    p = group.add_parser(
        "mission",
        help="plan and execute a walk/fly mission on a live ROS 2 robot",
        description="Plan a scenario and execute it on the robot that answers on the "
        "MorphoGear topics (the twin behind them, or the real robot).",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed, recorded (0)")
    add_objective_option(p)
    p.add_argument(
        "--controller",
        type=walk_controller,
        default=DEFAULT_WALKER,
        help="walk controller with --follower in-process: mpc (default) or another one",
    )
    p.add_argument("--horizon", type=horizon_int, default=None, help="MPC horizon N")
    add_set_option(p, "applied to the scenario before planning")
    p.add_argument("--no-replan", action="store_true", help="keep the first plan")
    p.add_argument("--json", metavar="OUT", default=None, help="write the mission as JSON")
    p.add_argument("--plot", metavar="OUT.png", default=None, help="write a figure")
    p.add_argument(
        "--record", metavar="OUT", default=None, help="write a ROS 2 bag of what the mission saw"
    )
    p.add_argument(
        "--follower",
        choices=FOLLOWERS,
        default="in-process",
        help="in-process (default): the mission decides every gait cycle; external: the walk "
        "legs go to a separate follower node (/corner_points, then 'initial')",
    )
    p.add_argument(
        "--use-sim-time",
        action="store_true",
        help="follow the robot's /clock from the start (it is followed anyway once found: a "
        "robot run with --lockstep publishes it)",
    )
    p.add_argument(
        "--robot-wait",
        type=non_negative_float,
        default=10.0,
        metavar="S",
        help="wait this long for the robot's topics at the start (10 s)",
    )
    p.add_argument(
        "--marker-yaw-deg",
        type=float,
        default=0.0,
        metavar="DEG",
        help="the mocap marker frame's yaw on the body (0)",
    )
    p.set_defaults(
        func=run, sim="ros2", disturbance=None, sensor=None, flight_controller=None, video=None
    )


def run(args: argparse.Namespace) -> int:
    """Plan, execute on the live robot, report, write (module docstring)."""
    from morphomove.cli.options import set_overrides
    from morphomove.ros2 import require_rclpy
    from morphomove.world.overrides import attributed
    from morphomove.world.scenario import load_scenario

    require_rclpy("morphomove ros2 mission")
    sets = set_overrides(args, OPTION_KEYS)
    outputs = {"--json": args.json, "--plot": args.plot}
    check_output_paths(outputs, inputs={"SCENARIO": args.scenario})
    if args.record is not None:
        from morphomove.record.bag import check_record_path

        check_record_path(args.record, outputs)
    scenario = load_scenario(args.scenario)
    if sets:
        scenario = attributed(scenario.with_overrides, sets)
    from morphomove.ros2.graph import ros_session
    from morphomove.ros2.mission_node import MissionNode

    with ros_session() as context:
        node = MissionNode(context, use_sim_time=args.use_sim_time)
        try:
            return _execute(args, scenario, node, sets)
        finally:
            node.close()


def twin_clearance_m(params: Any) -> float:
    """The clearance the twin of ``params`` declares (its propeller tips plus the margin)."""
    from morphomove.gait.schedule import standing_pose_rad
    from morphomove.ros2.gait_cycles import robot_gait
    from morphomove.sim.twin.model import build_model, layout
    from morphomove.sim.twin.nominal import CLEARANCE_MARGIN_M
    from morphomove.sim.twin.state import index_model, robot_radius_m

    model = build_model(params)
    stand = standing_pose_rad(params, robot_gait(params))
    return robot_radius_m(model, index_model(model, layout(params)), stand) + CLEARANCE_MARGIN_M


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _plant(args: argparse.Namespace, scenario: Any, node: Any) -> Any:
    """The :class:`~morphomove.ros2.ros_plant.RosPlant` of the command line, once the robot's
    walking topics are there (:meth:`~morphomove.ros2.ros_plant.RosPlant.wait_for_robot`)."""
    import math

    from morphomove.cli import Terminated, raise_if_interrupted
    from morphomove.ros2.ros_plant import RosPlant, RosPlantConfig

    config = RosPlantConfig(
        robot_wait_s=args.robot_wait, yaw_offset_rad=math.radians(args.marker_yaw_deg)
    )
    size = tuple(float(v) for v in scenario.spec.world.size_m)
    plant = RosPlant(
        node,
        scenario.params,
        (size[0], size[1], size[2]),
        config,
        say=_say,
        check_interrupt=raise_if_interrupted,
        interrupts=(KeyboardInterrupt, Terminated),
    )
    plant.external_follower = args.follower == "external"
    plant.needs_flight = False  # the first wait: what every mission needs, before any work
    plant.wait_for_robot()
    if not node.use_sim_time and node.follow_robot_clock():
        _say("the robot publishes /clock: following its simulated time")
    plant.config = replace(plant.config, clearance_m=twin_clearance_m(scenario.params))
    return plant


def _execute(args: argparse.Namespace, scenario: Any, node: Any, sets: Any) -> int:
    from morphomove.cli import Terminated
    from morphomove.cli.mission import _recorder, _walker, mission_options, report_mission
    from morphomove.errors import MissionFailedError
    from morphomove.mission.options import MissionHooks
    from morphomove.mission.runner import run_mission
    from morphomove.planning.plan import Mode
    from morphomove.progress import notice_first_compile
    from morphomove.ros2.external import ExternalFollower

    plant = _plant(args, scenario, node)
    notice_first_compile()

    def on_plan(plan: Any) -> None:
        plant.needs_flight = any(s.mode is Mode.FLY for s in plan.segments)

    recorder = _recorder(args)
    walker = ExternalFollower(plant) if plant.external_follower else None
    if recorder is not None:
        walker = recorder.wrap_walker(walker if walker is not None else _walker(args, scenario))
    options = replace(mission_options(args, walker), plant=plant)
    try:
        result = run_mission(scenario, options, MissionHooks(progress=_say, on_plan=on_plan))
    except (KeyboardInterrupt, Terminated):
        plant.stop()  # interrupted outside the plant's waits: stop the robot, no outputs
        raise
    report_mission(args, result, scenario, sets, recorder, interrupted_writes=True)
    if plant.interrupted:
        raise KeyboardInterrupt
    if plant.unavailable is not None:
        raise plant.unavailable
    if not result.status.ok:
        raise MissionFailedError(f"{result.status.value}: {result.message}")
    return 0
