"""``morphomove ros2 robot [SCENARIO] [--seed N] [--set KEY=VALUE ...] [--realtime |
--lockstep] [--no-gait-executor] [--robot NAME] [--marker-yaw-deg DEG] [--marker-axes ORDER]
[--duration S] [--pause-mocap START:DUR] [--answer-timeout S]``: the twin as the real
MorphoGear on a ROS 2 graph.

The twin is built from the scenario (default the default mission's) and seed exactly as
``morphomove mission`` builds it (:class:`~morphomove.ros2.robot_node.RobotNode`); ``--robot
NAME`` is ``--set simulator.robot=NAME`` (``lab``: the authors' hardware, whose leg lengths
their nodes assume). It runs until ``--duration`` sim seconds pass or SIGINT / SIGTERM
(exit 130 / 143, the node's endpoints removed). Without the ``ros2`` extra it exits 2 with the
pip command. Exit codes: 0 the duration ran out; 1 the twin fell, collided or diverged;
2 invalid input.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from morphomove.cli.mission import DEFAULT_SCENARIO
from morphomove.cli.options import (
    OPTION_KEYS,
    add_scenario_argument,
    add_set_option,
    finite_float,
    non_negative_int,
    positive_float,
    set_overrides,
)

__all__ = ["DEFAULT_SCENARIO", "parse_pause", "register", "run"]


def parse_pause(text: str) -> tuple[float, float]:
    """argparse ``type`` of ``--pause-mocap``: ``START:DUR`` [sim s], start >= 0, dur > 0."""
    start, sep, length = text.partition(":")
    try:
        a, b = float(start), float(length)
    except ValueError:
        a = b = float("nan")
    if not sep or not (math.isfinite(a) and a >= 0 and math.isfinite(b) and b > 0):
        raise argparse.ArgumentTypeError(
            f"expected START:DURATION in sim seconds (start >= 0, duration > 0), got {text!r}"
        )
    return a, b


def _marker_axes(text: str) -> str:
    from morphomove.ros2.mocap import AXIS_ORDERS

    if text not in AXIS_ORDERS:
        raise argparse.ArgumentTypeError(f"must be one of {', '.join(AXIS_ORDERS)}, got {text!r}")
    return text


def register(group: Any) -> None:
    """Add ``robot`` to the ``ros2`` group."""
    p = group.add_parser(
        "robot",
        help="the twin as the real MorphoGear on a ROS 2 graph (its topics, names, types)",
        description="The MuJoCo twin speaking the real robot's topics: the stm layer, the "
        "gait executor, motion capture, the flight node, /clock, /joint_states, "
        "/robot_description, /diagnostics. Runs until --duration or Ctrl-C.",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    p.add_argument(
        "--seed", type=non_negative_int, default=0, help="seed of the plant, as mission (0)"
    )
    add_set_option(p, "applied to the scenario before the twin is built; not with --robot")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument(
        "--realtime",
        dest="clock",
        action="store_const",
        const="realtime",
        help="pace sim time to the wall clock (the default)",
    )
    clock.add_argument(
        "--lockstep",
        dest="clock",
        action="store_const",
        const="lockstep",
        help="run as fast as the physics allows, publish /clock, and stop sim time while "
        "the executor waits for the answer to its request",
    )
    p.set_defaults(clock="realtime")
    _add_robot_options(p)
    p.set_defaults(func=run)


def _add_robot_options(p: argparse.ArgumentParser) -> None:
    """The options of the robot itself: executor, profile, marker frame, run limits."""
    p.add_argument(
        "--no-gait-executor",
        dest="gait_executor",
        action="store_false",
        help="take raw angles only (/angles_control, /angles_control_mg); no executor topics",
    )
    p.add_argument(
        "--robot",
        metavar="NAME",
        default=None,
        help="robot profile (simulator.robot), e.g. lab: the authors' hardware",
    )
    p.add_argument(
        "--marker-yaw-deg",
        type=finite_float,
        default=0.0,
        metavar="DEG",
        help="yaw of the mocap rigid body's x axis from the body's [deg] (0)",
    )
    p.add_argument(
        "--marker-axes",
        type=_marker_axes,
        default="xyzw",
        metavar="ORDER",
        help="quaternion components in the message's x, y, z, w fields: xyzw (ROS, the "
        "default) or wxyz (scalar first)",
    )
    p.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        metavar="S",
        help="stop after S simulated seconds (default: run until SIGINT/SIGTERM)",
    )
    p.add_argument(
        "--pause-mocap",
        type=parse_pause,
        default=None,
        metavar="START:DUR",
        help="publish no mocap pose from START for DUR sim seconds (fault injection)",
    )
    p.add_argument(
        "--answer-timeout",
        type=positive_float,
        default=None,
        metavar="S",
        help="--lockstep: wall seconds to wait for the answer to a request (or for a first "
        "message at the start) before the clock runs on (10)",
    )


def run(args: argparse.Namespace) -> int:
    """Build the twin, run the node; exit 0 (duration), 1 (twin failure)."""
    from morphomove.ros2 import require_rclpy

    require_rclpy("morphomove ros2 robot")
    from morphomove.errors import ScenarioError
    from morphomove.world.overrides import attributed
    from morphomove.world.scenario import load_scenario

    sets = set_overrides(args, {**OPTION_KEYS, "robot": "simulator.robot"})
    if args.robot is not None:
        sets = (*sets, ("simulator.robot", args.robot))
    scenario = load_scenario(args.scenario)
    if sets:
        scenario = attributed(scenario.with_overrides, sets)
    from morphomove.ros2.mocap import MarkerFrame
    from morphomove.ros2.robot_node import RobotOptions

    try:
        options = RobotOptions(
            scenario=scenario,
            seed=args.seed,
            clock=args.clock,
            gait_executor=args.gait_executor,
            marker=MarkerFrame(args.marker_yaw_deg, args.marker_axes),
            pause_mocap=args.pause_mocap,
            duration_s=args.duration,
            **({} if args.answer_timeout is None else {"answer_timeout_s": args.answer_timeout}),
        )
    except ValueError as exc:  # pragma: no cover - argparse checks each option first
        raise ScenarioError(str(exc), "options") from None
    return _serve(options)


def _serve(options: Any) -> int:
    from morphomove.ros2.graph import ros_session
    from morphomove.ros2.robot_node import RobotNode

    def say(text: str) -> None:
        print(f"[robot] {text}", file=sys.stderr, flush=True)

    with ros_session() as context:
        robot = RobotNode(context, options, say)
        try:
            info = robot.describe()
            say(
                f"{info['node']}: {info['scenario']} (robot {info['robot']}, seed "
                f"{info['seed']}), {info['clock']} clock, gait executor "
                f"{'on' if info['gait_executor'] else 'off'}, standing at {info['start_m']}"
            )
            result = robot.run()
        finally:
            robot.close()
    say(
        f"ended ({result.ended}) after {result.sim_s:.2f} s of sim time, {result.wall_s:.2f} s "
        f"of wall time, {result.cycles} gait cycles, {len(robot.dropped)} messages dropped"
    )
    if result.ended == "failure":
        print(f"morphomove ros2 robot: {result.status}: {result.message}", file=sys.stderr)
        return 1
    return 0
