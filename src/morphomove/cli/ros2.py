"""``morphomove ros2 {robot,follower,mission}``: MorphoMove on a live ROS 2 graph.

A group of sub-commands, one thin module each (:data:`ROS2_COMMAND_MODULES`); without the
``ros2`` extra every one of them exits 2 with the pip command that installs it.
"""

from __future__ import annotations

import argparse
import importlib
from typing import Any

__all__ = ["ROS2_COMMAND_MODULES", "register"]

ROS2_COMMAND_MODULES = ("ros2_robot", "ros2_follower", "ros2_mission")
"""The group's sub-command modules in :mod:`morphomove.cli`, in help order (a module that does
not exist yet is skipped)."""


def register(sub: Any) -> None:
    """Add ``ros2`` and its sub-commands to the ``morphomove`` parser's ``sub``."""
    p = sub.add_parser(
        "ros2",
        help="run MorphoMove on a live ROS 2 graph (the real robot's topics)",
        description="The twin as a ROS 2 robot, MorphoMove's MPC as a drop-in for the "
        "authors' mpc_node, and the whole mission over ROS 2. Needs the ros2 extra: "
        "pip install 'morphomove[ros2]'.",
    )
    group = p.add_subparsers(dest="ros2_command", metavar="{robot,follower,mission}")
    group.required = True
    for name in ROS2_COMMAND_MODULES:
        try:
            module = importlib.import_module(f"morphomove.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"morphomove.cli.{name}":
                raise
            continue
        module.register(group)
    p.set_defaults(func=_no_command)


def _no_command(args: argparse.Namespace) -> int:  # pragma: no cover - argparse requires one
    return 2
