"""Request -> ``/theta_angles`` latency of ``morphomove ros2 follower`` over DDS between
processes, and its decision time in-process, against the authors' ``mpc_node``.

The follower runs as its own process (``morphomove ros2 follower``, on a random
``ROS_DOMAIN_ID``, discovery on this machine only); this script is the client: it publishes
``/vicon/morphogear`` at 100 Hz and ``/corner_points`` once (a long straight line, so that the
walk never ends), then ``/request_angles``, and times each request from just before its
``publish`` to the arrival of the ``/theta_angles`` that answers it (rclpy callbacks on both
sides, the client spinning in a tight loop). Three request patterns, in one follower run:

* ``cycle-rate``: as the gait executor asks: the next request 2.11 s after an answer (a 2.0 s
  cycle of 200 samples, then the executor's 0.1 s and 10 ms waits);
* ``20hz``: a request every 50 ms, answered or not;
* ``back-to-back``: the next request as soon as the answer arrives (the follower's capacity).

Messages per second are every message the client sent to the follower or got from it
(poses, requests, ``/trajectory_size`` and ``/theta_angles``) over the pattern's wall time.
Beside them, in the same run: the decision itself in this process
(:meth:`morphomove.ros2.cycle.FollowerCycle.decide`: corner switch, MPC, gait schedule,
executor sampling, packing), and the decision times the follower process measured and printed.

Peers: the authors' node's request -> ``/theta_angles`` figures from the facts file (measured
on this kind of 2-core machine, their ``kmpc`` run unchanged: 13.5 ms median and 17.9 ms p99 at
the real cycle rate, 14.5 / 24.8 ms at 20 Hz; not re-measured here, their code is not part of
this repository), and for the in-process decision IPOPT ``nlpsol`` built anew and solved for the
same MPC (``bench_mpc.py``'s ``ipopt-rebuild``, what their node does per request).

    .venv/bin/python benchmarks/bench_ros2.py --json bench_ros2.json [--quick]
"""

from __future__ import annotations

import math
import os
import random
import re
import signal
import subprocess
import sys
import time
from typing import Any

import numpy as np

from common import Row, machine, parse_args
from morphomove.io import write_json

KMPC_FACTS_S = {"cycle-rate": (0.0135, 0.0179), "20hz": (0.0145, 0.0248)}
"""The authors' node, request -> /theta_angles over DDS (facts file): (median, p99) [s]."""

CYCLE_GAP_S = 2.0 + 0.1 + 0.01
"""The executor's time from an answer to its next request: the cycle, then its two waits [s]."""

POSE_PERIOD_S = 0.01
"""The client's mocap rate (100 Hz)."""


def percentile(values: list[float], q: float) -> float:
    """The ``q``-th percentile of ``values`` (linear interpolation)."""
    return float(np.percentile(np.asarray(values, dtype=float), q)) if values else math.nan


class Client:
    """The benchmark's client node: poses at 100 Hz, corner points, timed requests."""

    def __init__(self, context: Any) -> None:
        from rclpy.node import Node

        from morphomove.ros2.graph import create_publisher, create_subscription, message_class
        from morphomove.ros2.topics import topic

        self.node = Node("bench_ros2_client", context=context)
        self.topic, self.message_class = topic, message_class
        names = ("/vicon/morphogear", "/corner_points", "/request_angles")
        self.pubs = {n: create_publisher(self.node, topic(n)) for n in names}
        self.subs = [
            create_subscription(self.node, topic("/theta_angles"), self._on_theta),
            create_subscription(self.node, topic("/trajectory_size"), self._on_size),
        ]
        self.sent_at: list[float] = []
        self.latencies: list[float] = []
        self.answers = 0
        self.messages = 0
        self.x = 0.0
        self.next_pose_at = 0.0

    def _on_theta(self, msg: Any) -> None:
        now = time.perf_counter()
        self.messages += 1
        self.answers += 1
        if self.sent_at:
            self.latencies.append(now - self.sent_at.pop(0))

    def _on_size(self, msg: Any) -> None:
        self.messages += 1

    def matched(self) -> bool:
        """Every endpoint of the client matched with the follower's."""
        return all(p.get_subscription_count() > 0 for p in self.pubs.values()) and all(
            s.get_publisher_count() > 0 for s in self.subs
        )

    def pose_due(self) -> None:
        """Publish the pose if the mocap period has passed."""
        now = time.perf_counter()
        if now < self.next_pose_at:
            return
        self.next_pose_at = now + POSE_PERIOD_S
        msg = self.message_class(self.topic("/vicon/morphogear").type_name)()
        msg.transform.translation.x = self.x
        msg.transform.rotation.w = 1.0
        self.pubs["/vicon/morphogear"].publish(msg)
        self.messages += 1

    def corners(self, length_m: float) -> None:
        """The straight line from the origin along +x."""
        from geometry_msgs.msg import Pose

        msg = self.message_class(self.topic("/corner_points").type_name)()
        for x in (0.0, length_m):
            p = Pose()
            p.position.x = x
            msg.poses.append(p)
        self.pubs["/corner_points"].publish(msg)

    def request(self) -> None:
        """One timed request; the pose walks on 10 cm per request."""
        self.x += 0.1
        msg = self.message_class(self.topic("/request_angles").type_name)()
        self.sent_at.append(time.perf_counter())
        self.pubs["/request_angles"].publish(msg)
        self.messages += 1


def run_pattern(client: Client, executor: Any, pattern: str, requests: int) -> dict[str, Any]:
    """``requests`` timed requests in ``pattern``; its latency and message figures."""
    client.latencies, client.sent_at, client.messages = [], [], 0
    t0 = time.perf_counter()
    next_at = t0
    sent = 0
    answered = client.answers
    while len(client.latencies) < requests:
        now = time.perf_counter()
        if sent < requests and now >= next_at and (pattern == "20hz" or not client.sent_at):
            client.request()
            sent += 1
            next_at = now + (0.05 if pattern == "20hz" else math.inf)
        if pattern != "20hz" and not client.sent_at and client.answers > answered:
            answered = client.answers
            next_at = time.perf_counter() + (CYCLE_GAP_S if pattern == "cycle-rate" else 0.0)
            continue
        client.pose_due()
        # block until a message comes or the next pose or request is due (no busy loop: the
        # follower shares the cores)
        wake = min(client.next_pose_at, next_at) - time.perf_counter()
        executor.spin_once(timeout_sec=max(0.0, wake))
        if now - t0 > 30 + requests * (CYCLE_GAP_S + 1):
            raise SystemExit(f"{pattern}: the follower stopped answering")
    wall = time.perf_counter() - t0
    lat = client.latencies
    return {
        "requests": len(lat),
        "p50_s": percentile(lat, 50),
        "p99_s": percentile(lat, 99),
        "max_s": max(lat),
        "wall_s": wall,
        "messages_per_second": client.messages / wall,
    }


def decision_in_process(samples: int) -> dict[str, Any]:
    """The follower's decision timed here: the same line, the pose walking on."""
    from morphomove.control.commands import BodyPose
    from morphomove.ros2.follower_setup import follower_settings, make_follower_cycle
    from morphomove.world.scenario import load_scenario

    scenario = load_scenario("paper-barrier")
    cycle = make_follower_cycle(scenario, follower_settings(scenario))
    cycle.start([(0.0, 0.0), (1000.0, 0.0)], BodyPose(0.0, 0.0, 0.0, 0.3, 0.0))
    cpu = []
    for k in range(samples + 1):
        c0 = time.thread_time()
        cycle.decide(BodyPose(0.0, 0.1 * k, 0.01 * math.sin(k), 0.3, 0.0))
        cpu.append(time.thread_time() - c0)
    times = cycle.decision_times_s[1:]  # the first one is the lead-in
    return {
        "samples": len(times),
        "p50_s": percentile(times, 50),
        "p99_s": percentile(times, 99),
        "cpu_p50_s": percentile(cpu[1:], 50),
        "cpu_p99_s": percentile(cpu[1:], 99),
    }


def ipopt_rebuild_s(samples: int) -> tuple[float, float]:
    """(median, p99) [s] of building IPOPT ``nlpsol`` anew and solving the same MPC."""
    import casadi as ca

    from bench_mpc import IPOPT_OPTS, ipopt_problem
    from morphomove.control.mpc import MPCConfig
    from morphomove.robot import DEFAULT_PARAMS

    cfg = MPCConfig()
    bound = DEFAULT_PARAMS.a_max_m
    p = np.concatenate(
        [
            [0.0, 0.0, 0.0],
            np.array([[0.08, 0.0], [0.17, 0.0], [0.25, 0.0]]).T.reshape(-1, order="F"),
        ]
    )
    times = []
    for _ in range(samples):
        t0 = time.perf_counter()
        nlp, n = ipopt_problem(cfg)
        solver = ca.nlpsol("mpc_ipopt", "ipopt", nlp, IPOPT_OPTS)
        solver(x0=np.zeros(n), p=p, lbx=-bound, ubx=bound)
        times.append(time.perf_counter() - t0)
    return percentile(times, 50), percentile(times, 99)


def follower_process(env: dict[str, str]) -> subprocess.Popen[str]:
    """``morphomove ros2 follower`` on the default scenario, in its own process."""
    return subprocess.Popen(
        [sys.executable, "-m", "morphomove", "ros2", "follower"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def follower_decisions(stdout: str) -> dict[str, Any]:
    """The decision times the follower printed on exit [s] (``None`` if not found)."""
    m = re.search(r"decision ([0-9.]+) ms median, ([0-9.]+) ms p99", stdout)
    if m is None:
        return {"p50_s": None, "p99_s": None}
    return {"p50_s": float(m.group(1)) / 1e3, "p99_s": float(m.group(2)) / 1e3}


def measure(quick: bool) -> dict[str, Any]:
    """Start the follower, run the three patterns against it, stop it; every figure."""
    from rclpy.executors import SingleThreadedExecutor

    from morphomove.ros2.graph import ros_session

    counts = (
        {"cycle-rate": 4, "20hz": 20, "back-to-back": 20}
        if quick
        else {"cycle-rate": 35, "20hz": 200, "back-to-back": 200}
    )
    domain = random.SystemRandom().randint(101, 200)
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    proc = follower_process(dict(os.environ))
    out: dict[str, Any] = {}
    try:
        with ros_session() as context:
            client = Client(context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(client.node)
            end = time.monotonic() + 60
            while not client.matched():
                if time.monotonic() > end or proc.poll() is not None:
                    raise SystemExit("the follower did not come up on the graph")
                executor.spin_once(timeout_sec=0.01)
            for _ in range(20):  # a pose first, then the corners: the first cycle unasked
                client.pose_due()
                executor.spin_once(timeout_sec=0.01)
            client.corners(1000.0)
            while client.answers < 1:
                client.pose_due()
                executor.spin_once(timeout_sec=POSE_PERIOD_S)
            for pattern, n in counts.items():
                out[pattern] = run_pattern(client, executor, pattern, n)
            executor.shutdown()
            client.node.destroy_node()
    finally:
        proc.send_signal(signal.SIGINT)
        stdout, _ = proc.communicate(timeout=30)
    out["decision_in_follower"] = follower_decisions(stdout)
    out["load_average_1min"] = os.getloadavg()[0]
    return out


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    from morphomove.ros2 import require_rclpy

    require_rclpy("benchmarks/bench_ros2.py")
    figures = measure(args.quick)
    figures["decision_in_process"] = decision_in_process(20 if args.quick else 200)
    ipopt = ipopt_rebuild_s(5 if args.quick else 30)
    rows: list[Row] = []
    for pattern in ("cycle-rate", "20hz"):
        peer = KMPC_FACTS_S[pattern]
        rows.append(
            Row(f"follower-{pattern}-p50", figures[pattern]["p50_s"], "kmpc-facts", peer[0])
        )
        rows.append(
            Row(f"follower-{pattern}-p99", figures[pattern]["p99_s"], "kmpc-facts", peer[1])
        )
    d = figures["decision_in_process"]
    rows.append(Row("decision-p50", d["p50_s"], "ipopt-rebuild", ipopt[0]))
    rows.append(Row("decision-p99", d["p99_s"], "ipopt-rebuild", ipopt[1]))
    print(f"machine: {machine()}")
    print(f"{'case':<26} {'ours [ms]':>10} {'peer':<14} {'peer [ms]':>10} {'ratio':>8}")
    for r in rows:
        ours, peer = 1e3 * r.ours_s, 1e3 * r.peer_s
        print(f"{r.case:<26} {ours:>10.3f} {r.peer:<14} {peer:>10.3f} {r.ratio:>8.3g}")
    for pattern in ("cycle-rate", "20hz", "back-to-back"):
        f = figures[pattern]
        print(
            f"{pattern}: {f['requests']} requests, p50 {1e3 * f['p50_s']:.2f} ms, "
            f"p99 {1e3 * f['p99_s']:.2f} ms, {f['messages_per_second']:.0f} messages/s"
        )
    if args.json:
        write_json(
            args.json, {"machine": machine(), "rows": [r.to_json() for r in rows], "ros2": figures}
        )


if __name__ == "__main__":
    main()
