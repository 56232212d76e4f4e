"""Smoke test of ``benchmarks/bench_ros2.py`` beyond the rows contract: a tiny run writes the
latency, message-rate and decision figures of every request pattern (never a time asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_ros2.py"


@pytest.mark.slow
def test_bench_ros2_writes_every_figure(tmp_path):
    out = tmp_path / "ros2.json"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    figures = json.loads(out.read_text())["ros2"]
    for pattern in ("cycle-rate", "20hz", "back-to-back"):
        f = figures[pattern]
        assert set(f) >= {"requests", "p50_s", "p99_s", "max_s", "wall_s", "messages_per_second"}
        assert f["requests"] > 0 and f["p50_s"] <= f["p99_s"] <= f["max_s"]
    assert set(figures["decision_in_process"]) >= {"samples", "p50_s", "p99_s", "cpu_p50_s"}
    assert set(figures["decision_in_follower"]) == {"p50_s", "p99_s"}
    assert figures["decision_in_follower"]["p50_s"] is not None  # the follower printed them
