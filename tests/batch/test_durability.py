"""A sweep loses nothing it finished: rows stream into a write-ahead file as trials end, an
interrupt writes them all, a kill keeps them for the next run, and one run holds ``--out``."""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from morphomove.batch.backends import LocalBackend, in_process, stream
from morphomove.batch.out_folder import FolderLock, check_out_folder
from morphomove.batch.store import RESULTS_PARQUET, RESULTS_WAL, ResultStore
from morphomove.batch.sweep import load_sweep, make_sweep, run_sweep
from morphomove.cli import EXIT_SIGTERM, main
from morphomove.errors import ScenarioError

from .conftest import table_without_timing

LONG_SWEEP = """\
kind: walk
controllers: [open-loop]
seeds: 400
"""
"""400 kinematic open-loop walks: long enough to be interrupted in the middle."""

WAIT_S = 240.0
"""Longest wait for a subprocess's progress lines or its end (imports, a loaded machine)."""


def _square(x: int) -> int:
    return x * x


def test_the_local_backend_streams_every_item_once_with_its_index():
    backend = LocalBackend(2)
    got = dict(stream(backend, _square, list(range(40))))
    assert got == {i: i * i for i in range(40)}
    assert dict(stream(in_process(), _square, [3, 4])) == {0: 9, 1: 16}


def test_a_killed_run_leaves_its_rows_in_the_write_ahead_file(tmp_path):
    out = tmp_path
    sweep = make_sweep({"controllers": ["open-loop"], "seeds": 3})
    complete = run_sweep(sweep, out / "complete", in_process())
    rows = pq.read_table(out / "complete" / RESULTS_PARQUET).to_pylist()
    store = ResultStore(out / "killed")
    store.start()
    for row in rows[:2]:
        store.add({k: v for k, v in row.items() if v is not None})
    # the process dies here: no flush, no close; the last line is torn
    with open(out / "killed" / RESULTS_WAL, "a", encoding="utf-8") as f:
        f.write('{"spec_hash": "tor')
    assert not (out / "killed" / RESULTS_PARQUET).exists()
    outcome = run_sweep(sweep, out / "killed", in_process())
    assert outcome.resumed == 2 and outcome.ran == 1
    assert table_without_timing(out / "killed") == table_without_timing(out / "complete")
    assert not (out / "killed" / RESULTS_WAL).exists()
    assert complete.ran == 3


def test_resuming_from_a_table_that_is_not_a_sweeps_is_exit_2_before_any_trial(
    tmp_path, monkeypatch, capsys
):
    out = tmp_path / "out"
    out.mkdir()
    pq.write_table(pa.table({"spec_hash": ["x"], "trial": [0]}), out / RESULTS_PARQUET)
    spec = tmp_path / "s.yaml"
    spec.write_text("controllers: [open-loop]\n")
    ran: list[object] = []
    monkeypatch.setattr("morphomove.batch.sweep.trial_runner", lambda specs: ran.append)
    assert main(["sweep", str(spec), "--out", str(out), "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert "--out: cannot resume" in err and "'status' column" in err and ran == []
    assert "Traceback" not in err


def test_a_second_run_into_a_held_folder_is_exit_2_naming_the_holder(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text("controllers: [open-loop]\n")
    out = tmp_path / "out"
    with FolderLock(out):
        with pytest.raises(ScenarioError, match="in use by another run"):
            check_out_folder(out)
        assert main(["sweep", str(spec), "--out", str(out), "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert f"pid {os.getpid()} on " in err and "--out: " in err
    assert main(["sweep", str(spec), "--out", str(out), "--jobs", "1"]) == 0  # released


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("", "give a folder name"),
        ("{spec}", "exists and is not a folder"),
        ("{tmp}/a/b", "does not exist"),
    ],
)
def test_an_out_folder_that_cannot_take_the_results_is_exit_2(tmp_path, capsys, out, message):
    spec = tmp_path / "s.yaml"
    spec.write_text("controllers: [open-loop]\n")
    out = out.replace("{spec}", str(spec)).replace("{tmp}", str(tmp_path))
    assert main(["sweep", str(spec), "--out", out, "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert "--out: " in err and message in err and "Traceback" not in err


def test_an_out_folder_that_cannot_be_written_is_exit_2_before_any_trial(tmp_path, capsys):
    """A folder no one may write into, root included (a process's /proc folder; a folder made
    read-only with chmod is writable for root, which CI runs as)."""
    spec = tmp_path / "s.yaml"
    spec.write_text("controllers: [open-loop]\n")
    locked = Path("/proc/1")
    assert locked.is_dir() and not os.access(locked, os.W_OK)
    assert main(["sweep", str(spec), "--out", str(locked / "out"), "--jobs", "1"]) == 2
    assert "cannot write into" in capsys.readouterr().err


def _sweep_process(spec: Path, out: Path, *extra: str) -> subprocess.Popen[str]:
    code = "import sys; from morphomove.cli import main; sys.exit(main(sys.argv[1:]))"
    argv = [sys.executable, "-c", code, "sweep", str(spec), "--out", str(out), *extra]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _progress_lines(proc: subprocess.Popen[str], count: int) -> list[str]:
    """The first ``count`` per-trial lines on the subprocess's stderr (bounded wait)."""
    assert proc.stderr is not None
    lines: list[str] = []
    selector = selectors.DefaultSelector()
    selector.register(proc.stderr, selectors.EVENT_READ)
    end = time.monotonic() + WAIT_S
    while len(lines) < count and time.monotonic() < end and proc.poll() is None:
        if selector.select(timeout=1.0):
            line = proc.stderr.readline()
            if line.startswith("["):
                lines.append(line)
    return lines


@pytest.mark.slow
def test_sigterm_keeps_every_trial_finished_before_it_and_resume_completes(tmp_path):
    spec = tmp_path / "long.yaml"
    spec.write_text(LONG_SWEEP)
    out = tmp_path / "out"
    proc = _sweep_process(spec, out, "--jobs", "2")
    try:
        before = _progress_lines(proc, 30)
        assert len(before) == 30, "the sweep printed no progress"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=WAIT_S)
    finally:
        proc.kill()
    assert proc.returncode == EXIT_SIGTERM, err
    assert "Traceback" not in err
    kept = pq.read_table(out / RESULTS_PARQUET).num_rows
    assert 30 <= kept < 400  # every trial reported before the signal, and the sweep was cut
    second = _sweep_process(spec, out, "--jobs", "2")
    stdout, err = second.communicate(timeout=WAIT_S)
    assert second.returncode == 0, err
    assert f"400 trials ({kept} resumed, {400 - kept} run)" in stdout
    assert main(["sweep", str(spec), "--out", str(tmp_path / "whole"), "--jobs", "2"]) == 0
    assert table_without_timing(out) == table_without_timing(tmp_path / "whole")


@pytest.mark.slow
def test_two_sweeps_into_one_folder_the_second_exits_2_at_once(tmp_path):
    spec = tmp_path / "long.yaml"
    spec.write_text(LONG_SWEEP.replace("400", "60"))
    out = tmp_path / "out"
    first = _sweep_process(spec, out, "--jobs", "1")
    try:
        assert len(_progress_lines(first, 1)) == 1
        second = _sweep_process(spec, out, "--jobs", "1")
        _, err = second.communicate(timeout=WAIT_S)
        assert second.returncode == 2 and "in use by another run (pid " in err, err
        stdout, err = first.communicate(timeout=WAIT_S)
    finally:
        first.kill()
    assert first.returncode == 0, err
    assert "60 trials (0 resumed, 60 run)" in stdout
    assert pq.read_table(out / RESULTS_PARQUET).num_rows == 60
    assert json.loads((out / "summary.json").read_text())["trials"] == 60


def test_load_sweep_reports_the_validation_of_many_cells(tmp_path):
    spec = tmp_path / "r.yaml"
    spec.write_text(
        "controllers: [open-loop]\nrandom:\n  samples: 2500\n  params:\n"
        "    controller.r: {loguniform: [0.02, 2.0]}\n"
    )
    seen: list[tuple[int, int]] = []
    sweep = load_sweep(spec, on_check=lambda done, cells: seen.append((done, cells)))
    assert len(sweep.trials) == 2500
    assert seen[0] == (1, 2500) and seen[-1] == (2500, 2500) and len(seen) == 4


def test_a_row_whose_fields_contradict_its_spec_hash_is_refused_before_any_trial(tmp_path):
    out = tmp_path / "out"
    sweep = make_sweep({"controllers": ["open-loop"], "seeds": 2})
    run_sweep(sweep, out, in_process())
    rows = pq.read_table(out / RESULTS_PARQUET).to_pylist()
    rows[1]["seed"] = rows[0]["seed"]  # an edited table
    pq.write_table(pa.Table.from_pylist(rows), out / RESULTS_PARQUET)
    with pytest.raises(ScenarioError, match=r"--out: cannot resume .* the row of trial 1 has seed"):
        run_sweep(sweep, out, in_process())


def test_a_sweep_file_larger_than_its_bound_is_refused_unread(tmp_path):
    from morphomove.world.yaml_files import MAX_FILE_BYTES

    spec = tmp_path / "big.yaml"
    spec.write_text("# " + "x" * MAX_FILE_BYTES + "\nseeds: 1\n")
    with pytest.raises(ScenarioError, match=r"SPEC: sweep file .* is larger than 1,000,000 bytes"):
        load_sweep(spec)
