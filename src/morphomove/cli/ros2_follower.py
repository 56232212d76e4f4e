"""``morphomove ros2 follower [SCENARIO]``: MorphoMove's walk MPC as a drop-in for the authors'
``mpc_node`` (:mod:`morphomove.ros2.follower_node`).

It runs until SIGINT or SIGTERM (or ``--duration``), answering the gait executor's requests;
the scenario gives the robot's parameters (default the default mission's), ``--robot`` picks
another robot profile. Without the ``ros2`` extra it exits 2 with the pip command.
"""

from __future__ import annotations

import argparse
import gc
import math
import time
from typing import Any

from morphomove import roles
from morphomove.cli.mission import DEFAULT_SCENARIO
from morphomove.cli.options import (
    add_scenario_argument,
    finite_float,
    horizon_int,
    non_negative_int,
    positive_float,
    registered_in,
    walk_controller,
)

__all__ = ["register", "run"]


def _fraction(text: str) -> float:
    """argparse ``type`` of ``--bound-fraction``: a number in (0, 1]."""
    value = positive_float(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f"must be within (0, 1], got {text}")
    return value


def _robot_name(text: str) -> str:
    """argparse ``type`` of ``--robot``: a robot profile (``roles.ROBOTS``)."""
    return registered_in(roles.ROBOTS, text)


def register(group: Any) -> None:
    """Add ``follower`` to the ``ros2`` group's sub-parsers ``group``."""
    p = group.add_parser(
        "follower",
        help="MorphoMove's walk MPC as a drop-in for the authors' mpc_node",
        description="Answer the gait executor's /request_angles with 8 x 200 whole-degree "
        "gait cycles planned by MorphoMove's walk MPC from /vicon/morphogear, through the "
        "/corner_points; 'initial' on /morphogear_sudo_cmd once every corner is reached. "
        "Runs until Ctrl-C (or --duration).",
    )
    add_scenario_argument(p, DEFAULT_SCENARIO)
    p.add_argument(
        "--robot",
        type=_robot_name,
        default=None,
        metavar="NAME",
        help="robot profile: paper or lab (default: the scenario's simulator.robot)",
    )
    p.add_argument(
        "--horizon",
        type=horizon_int,
        default=None,
        metavar="N",
        help="MPC horizon N (default: the scenario's controller.horizon, the paper's 3; the "
        "authors' node uses 5)",
    )
    p.add_argument(
        "--corner-switch-m",
        type=positive_float,
        default=0.15,
        metavar="M",
        help="a corner counts as reached within this distance [m] (0.15, the authors')",
    )
    p.add_argument(
        "--bound-fraction",
        type=_fraction,
        default=None,
        metavar="F",
        help="bound the sub-steps by F x a_max (the authors' 0.85; default: the package's "
        "own bound, what the servos carry)",
    )
    p.add_argument(
        "--controller",
        type=walk_controller,
        default="mpc",
        metavar="NAME",
        help="walk controller: mpc (default), open-loop or another registered one",
    )
    p.add_argument(
        "--seed",
        type=non_negative_int,
        default=0,
        help="seed (0); the follower's decisions draw nothing, it is taken for the same "
        "command line as the robot's",
    )
    _add_marker_options(p)
    p.add_argument(
        "--duration",
        type=positive_float,
        default=None,
        metavar="S",
        help="stop after S seconds of wall time (default: run until Ctrl-C)",
    )
    p.set_defaults(func=run)


def _add_marker_options(p: argparse.ArgumentParser) -> None:
    """``--marker-yaw-deg`` and ``--marker-axes``: the mocap rigid body's frame, the same
    options with the same meaning as ``morphomove ros2 robot``'s."""
    from morphomove.ros2.marker_frame import AXIS_ORDERS

    p.add_argument(
        "--marker-yaw-deg",
        type=finite_float,
        default=0.0,
        metavar="DEG",
        help="yaw of the mocap rigid body's x axis from the body's x axis [deg] (0)",
    )
    p.add_argument(
        "--marker-axes",
        choices=AXIS_ORDERS,
        default="xyzw",
        help="what the rotation fields (x, y, z, w) of /vicon/morphogear hold (xyzw, ROS; "
        "wxyz: as the authors' node reads them)",
    )


def run(args: argparse.Namespace) -> int:
    """Build the follower, spin it until the signal or ``--duration``; print what it sent."""
    from morphomove.ros2 import require_rclpy

    require_rclpy("morphomove ros2 follower")

    from rclpy.executors import SingleThreadedExecutor

    from morphomove.ros2.follower_node import FollowerNode, FollowerOptions
    from morphomove.ros2.follower_setup import follower_gait, follower_settings
    from morphomove.ros2.graph import ros_session
    from morphomove.ros2.marker_frame import MarkerFrame
    from morphomove.world.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.robot is not None:
        scenario = scenario.with_overrides([("simulator.robot", args.robot)])
    settings = follower_settings(
        scenario,
        horizon=args.horizon,
        corner_switch_m=args.corner_switch_m,
        bound_fraction=args.bound_fraction,
        controller=args.controller,
    )
    options = FollowerOptions(
        params=scenario.params,
        gait=follower_gait(scenario.params, settings),
        settings=settings,
        marker_frame=MarkerFrame(args.marker_yaw_deg, args.marker_axes),
    )
    with ros_session() as context:
        node = FollowerNode(context, options)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        # everything built so far lives for the run: out of the collector's way, so that a
        # full collection during a request walks only what the decisions allocate
        gc.collect()
        gc.freeze()
        end = None if args.duration is None else time.monotonic() + args.duration
        try:  # the line inside: a signal right after it still prints the summary
            n = settings.walk.mpc.horizon
            print(f"follower ready ({settings.controller}, N = {n})", flush=True)
            while context.ok() and (end is None or time.monotonic() < end):
                executor.spin_once(timeout_sec=0.05)
        finally:
            print(_summary(node), flush=True)
            executor.shutdown()
            node.destroy_node()
    return 0


def _summary(node: Any) -> str:
    """One line: the cycles sent and the in-process decision times."""
    times = sorted(node.cycle.decision_times_s)
    initial = "sent" if node.initial_sent else "not sent"
    text = f"follower: {node.cycles_sent} cycles sent, initial {initial}"
    if times:
        p50 = times[len(times) // 2]
        p99 = times[min(len(times) - 1, math.ceil(0.99 * len(times)) - 1)]
        text += f", decision {1e3 * p50:.2f} ms median, {1e3 * p99:.2f} ms p99"
    if node.dropped:
        text += f", {node.dropped} malformed messages dropped"
    return text
