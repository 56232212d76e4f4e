"""``benchmarks/bench_twin.py``: rows and real-time factors from run times, and ``--baseline``
timing a git revision's package beside this one in the same run (times are not asserted)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _bench():  # type: ignore[no-untyped-def]
    sys.path.insert(0, str(BENCHMARKS))  # bench_twin imports benchmarks/common.py
    spec = importlib.util.spec_from_file_location("bench_twin", BENCHMARKS / "bench_twin.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_twin"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_rows_take_the_median_and_factors_are_simulated_over_measured() -> None:
    bench = _bench()
    times = {"twin-fly": ([3.0, 1.0, 2.0], 30.0), "estimator-step": ([1e-5, 3e-5, 2e-5], 0.004)}
    rows = bench.rows_of(times, "@old")
    assert [(r.case, r.ours_s, r.peer) for r in rows] == [
        ("twin-fly@old", 2.0, "real-time"),
        ("estimator-step@old", 2e-5, "tick-4ms"),
    ]
    assert bench.realtime_factors(rows, "@old") == {"twin-fly": 15.0}
    assert bench.label("main", "0123456789abcdef") == "main"
    assert bench.label("0123456789abcdef", "0123456789abcdef") == "01234567"


def _in_git() -> bool:
    root = BENCHMARKS.parent
    proc = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True)
    return proc.returncode == 0


@pytest.mark.slow
@pytest.mark.skipif(not _in_git(), reason="needs the git repository")
def test_baseline_times_both_trees_and_reports_the_speedup_and_load(tmp_path: Path) -> None:
    out = tmp_path / "twin.json"
    args = ["--quick", "--baseline", "HEAD", "--json", str(out)]
    proc = subprocess.run(
        [sys.executable, str(BENCHMARKS / "bench_twin.py"), *args],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = json.loads(out.read_text())
    cases = {row["case"] for row in data["rows"]}
    assert {"twin-fly", "twin-fly@HEAD", "estimator-step@HEAD"} <= cases
    assert (
        set(data["speedup"])
        == set(data["realtime_factor"])
        == set(data["baseline"]["realtime_factor"])
    )
    assert all(x > 0 for x in data["speedup"].values())
    assert len(data["baseline"]["commit"]) == 40
    assert len(data["load"]["before"]) == 3 and data["load"]["cores_usable"]
