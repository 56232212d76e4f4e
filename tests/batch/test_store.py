import csv
from typing import NoReturn

import pyarrow.parquet as pq
import pytest

from morphomove import roles
from morphomove.batch import sweep as sweep_module
from morphomove.batch.backends import in_process
from morphomove.batch.kinds import run_trial
from morphomove.batch.out_folder import LOCK_FILE
from morphomove.batch.store import RESULTS_CSV, RESULTS_PARQUET, SUMMARY_JSON, table_of
from morphomove.batch.sweep import load_sweep, make_sweep, run_sweep
from morphomove.errors import ScenarioError


def _counting(calls, stop_after=None):
    def fake(spec):
        if stop_after is not None and len(calls) == stop_after:
            raise KeyboardInterrupt  # Ctrl-C while the next trial runs
        calls.append(spec.spec_hash)
        return run_trial(spec)

    return fake


def test_a_resumed_sweep_repeats_no_finished_trial(small_sweep, tmp_path, monkeypatch):
    sweep = load_sweep(small_sweep)
    out = tmp_path / "out"
    first: list[str] = []
    monkeypatch.setattr(sweep_module, "trial_runner", lambda specs: _counting(first, 5))
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep, out, in_process())
    saved = pq.read_table(out / RESULTS_PARQUET).to_pylist()
    assert [r["spec_hash"] for r in saved] == first  # every finished trial was written
    names = sorted(p.name for p in out.iterdir())
    assert names == [LOCK_FILE, RESULTS_CSV, RESULTS_PARQUET]  # no temporary, no write-ahead
    second: list[str] = []
    monkeypatch.setattr(sweep_module, "trial_runner", lambda specs: _counting(second))
    outcome = run_sweep(sweep, out, in_process())
    assert outcome.resumed == 5 and outcome.ran == len(sweep.trials) - 5
    assert not set(first) & set(second) and len(second) == len(set(second))
    rows = pq.read_table(out / RESULTS_PARQUET).to_pylist()
    assert [r["trial"] for r in rows] == list(range(len(sweep.trials)))
    third: list[str] = []
    monkeypatch.setattr(sweep_module, "trial_runner", lambda specs: _counting(third))
    assert run_sweep(sweep, out, in_process()).ran == 0 and third == []


def _broken_sonar() -> NoReturn:
    raise ScenarioError("the sonar is not connected", "simulator.sensor")


def test_a_failing_trial_does_not_stop_the_sweep(tmp_path):
    # a registered sensor passes validation and fails when its trials build it
    with roles.SENSORS.registered("sonar", _broken_sonar):
        grid = {"simulator.sensor": ["ideal", "sonar", "mocap"]}
        sweep = make_sweep({"seeds": 2, "grid": grid})
        outcome = run_sweep(sweep, tmp_path / "out", in_process())
    rows = pq.read_table(tmp_path / "out" / RESULTS_PARQUET).to_pylist()
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "failed", "ok", "ok"]
    failed = rows[2]
    assert "sonar" in failed["message"] and failed["rmse_m"] is None
    assert outcome.failed == 2 and outcome.summary["cells"][1]["failed"] == 2
    assert outcome.summary["cells"][1]["metrics"] == {}
    assert outcome.summary["cells"][2]["metrics"]["rmse_m"]["mean"] > 0
    with open(tmp_path / "out" / RESULTS_CSV, newline="") as f:
        assert [r["status"] for r in csv.DictReader(f)] == [r["status"] for r in rows]
    assert (tmp_path / "out" / SUMMARY_JSON).is_file()


def test_a_resumed_sweep_drops_rows_of_trials_no_longer_in_it(tmp_path):
    out = tmp_path / "out"
    run_sweep(make_sweep({"seeds": 3}), out, in_process())
    outcome = run_sweep(make_sweep({"seeds": 2}), out, in_process())
    assert outcome.resumed == 2 and outcome.ran == 0
    assert pq.read_table(out / RESULTS_PARQUET).num_rows == 2


def test_column_types_follow_the_values():
    table = table_of(
        [
            {"trial": 1, "cell": 0, "spec_hash": "b", "k": [1, 2], "n": 2, "x": 1.5},
            {"trial": 0, "cell": 0, "spec_hash": "a", "k": "text", "n": 3, "x": 2},
        ],
        ["k"],
    )
    assert table.column("trial").to_pylist() == [0, 1]  # sorted by trial
    assert table.column("k").to_pylist() == ["text", "[1, 2]"]
    assert str(table.schema.field("n").type) == "int64"
    assert str(table.schema.field("x").type) == "double"
