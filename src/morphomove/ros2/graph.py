"""The ROS 2 plumbing every MorphoMove node shares: one rclpy context per session, endpoints
built from :mod:`~morphomove.ros2.topics`, and waiting for a match before a one-shot message.

With ROS 2's default (volatile) QoS a message published before discovery has matched the
receiver's subscription is lost: the authors' MPC node then never starts (facts file). Every
one-shot message a MorphoMove node sends therefore goes through :func:`wait_for_subscribers`
first, or uses a ``latched`` (transient-local) publisher where the receiver allows it.

Imports ``rclpy`` (the ``ros2`` extra) at module top: import it only after
:func:`morphomove.ros2.require_rclpy`.
"""

from __future__ import annotations

import importlib
import time
import weakref
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from morphomove.ros2.topics import QosKind, Topic

__all__ = [
    "create_publisher",
    "create_subscription",
    "message_class",
    "qos_profile",
    "ros_session",
    "spin_for",
    "spin_once",
    "wait_for_publishers",
    "wait_for_subscribers",
]


def message_class(type_name: str) -> Any:
    """The Python message class of ``package/msg/Type`` (imported on first use).

    Raises
    ------
    ImportError
        The message package is not installed (``tf2_msgs`` is not among the wheels).
    """
    package, _, message = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), message)


def qos_profile(kind: QosKind) -> QoSProfile:
    """The QoS of a :class:`~morphomove.ros2.topics.Topic`'s kind: ``default`` is rclpy's
    default (reliable, volatile, keep last 10); ``latched`` is reliable, transient local,
    keep last 1."""
    if kind == "latched":
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def create_publisher(node: Node, topic: Topic) -> Any:
    """A publisher of ``topic`` on ``node``, with the topic's type and QoS."""
    return node.create_publisher(message_class(topic.type_name), topic.name, qos_profile(topic.qos))


def create_subscription(node: Node, topic: Topic, callback: Callable[[Any], None]) -> Any:
    """A subscription to ``topic`` on ``node``, with the topic's type and QoS."""
    return node.create_subscription(
        message_class(topic.type_name), topic.name, callback, qos_profile(topic.qos)
    )


@contextmanager
def ros_session(args: list[str] | None = None) -> Iterator[Context]:
    """An initialised rclpy context of its own, shut down on exit (so that two sessions in one
    process, as the tests open them, never share state). Signal handlers are left to the
    caller (the command line's own SIGINT/SIGTERM handling ends the command cleanly)."""
    context = Context()
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        if context.ok():
            rclpy.shutdown(context=context)


_EXECUTORS: weakref.WeakKeyDictionary[Node, SingleThreadedExecutor] = weakref.WeakKeyDictionary()


def spin_once(node: Node, timeout_s: float) -> None:
    """Process at most one of ``node``'s callbacks, waiting up to ``timeout_s`` [s], on an
    executor of the node's own context (``rclpy.spin_once`` uses the global executor of the
    default context, which a :func:`ros_session` node is not in)."""
    executor = _EXECUTORS.get(node)
    if executor is None:
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        _EXECUTORS[node] = executor
    executor.spin_once(timeout_sec=timeout_s)


def spin_for(node: Node, duration_s: float, step_s: float = 0.01) -> None:
    """Process ``node``'s callbacks for ``duration_s`` [s] of wall time."""
    end = time.monotonic() + duration_s
    while time.monotonic() < end:
        spin_once(node, min(step_s, max(0.0, end - time.monotonic())))


def wait_for_subscribers(
    node: Node, publisher: Any, timeout_s: float, *, count: int = 1, step_s: float = 0.01
) -> bool:
    """Spin ``node`` until ``publisher`` has at least ``count`` matched subscriptions or
    ``timeout_s`` [s] pass; whether it matched."""
    end = time.monotonic() + timeout_s
    while publisher.get_subscription_count() < count:
        if time.monotonic() >= end:
            return False
        spin_once(node, step_s)
    return True


def wait_for_publishers(
    node: Node, subscription: Any, timeout_s: float, *, count: int = 1, step_s: float = 0.01
) -> bool:
    """Spin ``node`` until ``subscription`` has at least ``count`` matched publishers or
    ``timeout_s`` [s] pass; whether it matched."""
    end = time.monotonic() + timeout_s
    while node.count_publishers(subscription.topic_name) < count:
        if time.monotonic() >= end:
            return False
        spin_once(node, step_s)
    return True
