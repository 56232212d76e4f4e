"""Smoke tests of the benchmark scripts: each runs (``--quick``) beside its peers and writes the
benchmark JSON contract. Times are not asserted (speed lives in the benchmarks themselves); what
is checked is that the scripts still run against the current code, that their own equal-result
checks pass (they exit non-zero otherwise), and the JSON shape."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"

EXPECTED_CASES = {
    "planner": {"2d-1024-4conn", "2d-256-4conn", "3d-128-6conn"},
    "gait": {"ik-100k"},  # ik-1m in a full run; --quick times 100,000 points
    "mpc": {"mpc-step"},
    "modal": {"modal-20m-energy", "repair"},
    "twin": {"twin-walk", "twin-fly", "estimator-step"},
    "load": {"load-1k", "load-10k", "load-10k-vs-nogc"},  # load-100k in a full run
    "aerial": {"fly-rrt-connect", "fly-bitstar", "site-100m-0.25m", "site-100m-0.05m"},
    "flight_mpc": {"flight-mpc-step", "flight-mpc-step-p99", "flight-mpc-step-cpu"},
    "record": {"record-cli", "record-cli-cpu", "record-paper-barrier", "record-write"},
    "ros2": {  # the follower over DDS between processes, and its decision in-process
        "follower-cycle-rate-p50",
        "follower-cycle-rate-p99",
        "follower-20hz-p50",
        "follower-20hz-p99",
        "decision-p50",
        "decision-p99",
    },
    "batch": {  # smaller batches and one pair with --quick; Ray and Dask on local clusters
        "paper-table-twin-20",
        "sweep-kinematic-200",
        "paper-table-kin-40",
        "ray-per-trial",
        "dask-per-trial",
    },
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED_CASES))
def test_benchmark_runs_and_writes_the_contract(name, tmp_path):
    out = tmp_path / f"{name}.json"
    proc = subprocess.run(
        [sys.executable, str(BENCHMARKS / f"bench_{name}.py"), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = json.loads(out.read_text())
    assert isinstance(data["machine"], str) and data["machine"]
    cases = {row["case"] for row in data["rows"]}
    assert EXPECTED_CASES[name] <= cases
    for row in data["rows"]:
        assert set(row) >= {"case", "ours_s", "peer", "peer_s", "ratio"}
        assert row["ours_s"] > 0 and row["peer_s"] > 0
        assert row["ratio"] == pytest.approx(row["ours_s"] / row["peer_s"])
    assert "ratio" in proc.stdout  # the table is printed too


def test_every_benchmark_script_is_smoke_tested():
    scripts = {p.stem.removeprefix("bench_") for p in BENCHMARKS.glob("bench_*.py")}
    assert scripts == set(EXPECTED_CASES)
