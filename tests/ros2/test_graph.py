"""The live graph of ``morphomove ros2 robot`` (a subprocess): every topic of the table is on
it with its type, ``/robot_description`` reaches a late subscriber, SIGTERM ends it (143)."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from morphomove.ros2.graph import create_subscription, ros_session
from morphomove.ros2.topics import (
    CONVENTION_TOPICS,
    EXECUTOR_TOPICS,
    FLIGHT_TOPICS,
    MOCAP_TOPICS,
    ROBOT_TOPICS,
    STM_TOPICS,
    topic,
)

FLIGHT_MODULE = importlib.util.find_spec("morphomove.ros2.flight_node") is not None
"""The flight node emulation is its own module: its topics are on the graph only with it."""

CONDITIONAL = {t.name: "the flight module (morphomove.ros2.flight_node)" for t in FLIGHT_TOPICS}
"""Topics of :data:`ROBOT_TOPICS` that are served only with a module that may be absent."""

SRC = Path(__file__).resolve().parents[2] / "src"


def expected_topics() -> dict[str, str]:
    """The name and type of every topic the robot serves here (lockstep, executor on)."""
    want = {t.name: t.type_name for t in ROBOT_TOPICS}
    if not FLIGHT_MODULE:
        for name in CONDITIONAL:
            want.pop(name)
    return want


@pytest.fixture
def robot_process(ros_domain: int) -> Iterator[subprocess.Popen[str]]:
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    argv = [sys.executable, "-m", "morphomove", "ros2", "robot", "--lockstep"]
    proc = subprocess.Popen(
        [*argv, "--answer-timeout", "600", "--duration", "600"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=30)


def test_the_table_covers_every_part_of_the_robot() -> None:
    parts = STM_TOPICS + EXECUTOR_TOPICS + MOCAP_TOPICS + FLIGHT_TOPICS + CONVENTION_TOPICS
    assert {t.name for t in ROBOT_TOPICS} == {t.name for t in parts}
    assert topic("/angles_control_mg").direction == "out"
    assert topic("/angles_control_mg").rate_hz == 20.0
    assert set(CONDITIONAL) <= {t.name for t in ROBOT_TOPICS}


def test_every_topic_and_type_is_on_the_live_graph(
    robot_process: subprocess.Popen[str],
) -> None:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    want = expected_topics()
    with ros_session() as context:
        node = Node("graph_probe", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        descriptions: list[str] = []
        create_subscription(
            node, topic("/robot_description"), lambda m: descriptions.append(m.data)
        )
        end = time.monotonic() + 60.0
        seen: dict[str, list[str]] = {}
        while time.monotonic() < end and robot_process.poll() is None:
            seen = dict(node.get_topic_names_and_types())
            if all(n in seen for n in want) and descriptions:
                break
            executor.spin_once(timeout_sec=0.1)
        missing = sorted(n for n in want if n not in seen)
        assert not missing, f"not on the graph: {missing}"
        for name, type_name in want.items():
            assert type_name in seen[name], f"{name}: {seen[name]} instead of {type_name}"
        # latched: the URDF reached a subscriber that joined after it was sent
        assert descriptions and descriptions[0].lstrip().startswith("<")
        assert "front_left_theta1" in descriptions[0]
        executor.shutdown(timeout_sec=0.0)
        node.destroy_node()
    robot_process.send_signal(signal.SIGTERM)
    _, err = robot_process.communicate(timeout=30)
    assert robot_process.returncode == 143, err
    assert "interrupted (SIGTERM)" in err
