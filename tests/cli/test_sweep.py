import json
from collections.abc import Iterator
from typing import NoReturn

import pytest

from morphomove import roles
from morphomove.cli import main
from morphomove.errors import ScenarioError

SWEEP = """\
controllers: [mpc]
seeds: 2
grid:
  controller.r: [0.2, 2.0]
  simulator.sensor: [ideal, sonar]
"""


def _broken_sonar() -> NoReturn:
    raise ScenarioError("the sonar is not connected", "simulator.sensor")


@pytest.fixture
def sonar() -> Iterator[None]:
    """A registered sensor that passes validation and fails when a trial builds it (the trials
    run in this process: --jobs 1)."""
    with roles.SENSORS.registered("sonar", _broken_sonar):
        yield


def test_sweep_writes_the_table_summary_and_plot_and_resumes(tmp_path, capsys, sonar):
    spec, out, png = tmp_path / "s.yaml", tmp_path / "out", tmp_path / "s.png"
    spec.write_text(SWEEP)
    argv = ["sweep", str(spec), "--out", str(out), "--jobs", "1", "--plot", str(png)]
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "8 trials (0 resumed, 8 run), 4 failed" in cap.out and png.exists()
    lines = cap.err.splitlines()
    assert len(lines) == 8 and lines[-1].startswith("[8/8, 4 failed, ETA")
    assert "failed (ScenarioError" in cap.err and "\x1b" not in cap.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == 8 and [c["failed"] for c in summary["cells"]] == [0, 2, 0, 2]
    assert (out / "results.parquet").is_file() and (out / "results.csv").is_file()
    assert main(argv) == 0  # again: everything resumed, nothing run
    cap = capsys.readouterr()
    assert "(8 resumed, 0 run)" in cap.out and "resuming: 8 of 8" in cap.err


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("grid:\n  controller.horizn: [3]\n", "controller.horizn"),
        ("grid:\n  world.size_m: [[1, 1, 1]]\n", "world.size_m"),
        ("seeds: many\n", "seeds"),
        ("[1, 2]\n", "SPEC"),
    ],
)
def test_bad_sweep_files_exit_2_naming_the_key_before_any_work(tmp_path, capsys, text, key):
    spec, out = tmp_path / "s.yaml", tmp_path / "out"
    spec.write_text(text)
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert key in err and "Traceback" not in err
    assert not out.exists()


def test_bad_options_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "s.yaml"
    spec.write_text("seeds: 1\n")
    assert main(["sweep", "missing.yaml", "--out", "o"]) == 2
    err = capsys.readouterr().err
    assert "'missing.yaml': No such file" in err and not (tmp_path / "o").exists()
    (tmp_path / "file").write_text("")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "file")]) == 2
    assert "--out" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--backend", "slurm"])
    assert info.value.code == 2 and "--backend" in capsys.readouterr().err


def test_paper_table_json_is_the_same_for_any_jobs(tmp_path, capsys):
    docs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"t{jobs}.json"
        argv = ["experiment", "paper-table", "--seeds", "2", "--jobs", jobs, "--json", str(out)]
        assert main(argv) == 0
        docs.append(out.read_text())
    assert docs[0] == docs[1]
    err = capsys.readouterr().err.splitlines()
    assert err[:4] == err[4:] and err[0].startswith("seed 0 mpc: RMSE")  # progress in order


def test_the_eta_counts_whole_bursts_of_results():
    """A dozen results arriving at once: the estimate waits for the burst to end instead of
    promising minutes from its first result."""
    from morphomove.cli.sweep import Eta

    now = [0.0]
    eta = Eta(lambda: now[0], min_results=1)
    now[0] = 0.6
    first = [eta.result(48) for _ in range(12)]  # one burst of 12 at 0.6 s
    assert first == ["?"] * 12
    now[0] = 1.2
    assert eta.result(48) == "2 s"  # 12 trials took 0.6 s: 35 left take 1.75 s
    one_by_one = Eta(lambda: now[0], min_results=1)
    now[0] += 1.0
    assert one_by_one.result(3) == "?"
    now[0] += 1.0
    assert one_by_one.result(3) == "1 s"  # 1 s per trial, one left


def test_the_eta_waits_for_enough_results_then_follows_the_latest_rate():
    """A slow first trial (the workers start, the kernels compile) does not set the estimate:
    none before ETA_MIN_RESULTS, then a moving average that forgets the start."""
    from morphomove.cli.sweep import ETA_MIN_RESULTS, ETA_WINDOW, Eta

    now = [0.0]
    eta = Eta(lambda: now[0])
    now[0] = 100.0  # the first trial took 100 s
    shown = [eta.result(10**6)]
    for _ in range(ETA_MIN_RESULTS - 1):
        now[0] += 1.0
        shown.append(eta.result(10**6))
    assert shown == ["?"] * ETA_MIN_RESULTS
    for _ in range(3 * ETA_WINDOW):
        now[0] += 0.1
        text = eta.result(10_000)
    left = 10_000 - ETA_MIN_RESULTS - 3 * ETA_WINDOW
    minutes = float(text.removesuffix(" min"))
    assert abs(minutes - left * 0.1 / 60) <= 0.1  # 0.1 s per trial now, the slow start forgotten


def test_no_resume_runs_every_trial_again(tmp_path, capsys):
    spec, out = tmp_path / "s.yaml", tmp_path / "out"
    spec.write_text("controllers: [open-loop]\nseeds: 2\n")
    argv = ["sweep", str(spec), "--out", str(out), "--jobs", "1"]
    assert main(argv) == 0
    assert main([*argv, "--no-resume"]) == 0
    assert "2 trials (0 resumed, 2 run)" in capsys.readouterr().out
    assert json.loads((out / "summary.json").read_text())["schema_version"] == 2


def test_validating_many_cells_says_how_far_it_is_every_two_seconds(capsys):
    from morphomove.cli.sweep import CHECK_NOTICE_S, _cell_progress

    now = [0.0]
    report = _cell_progress(lambda: now[0])
    report(1, 1000)  # at once: nothing yet
    now[0] = CHECK_NOTICE_S
    report(100, 1000)  # 2 s for 100 cells: 18 s left
    now[0] += 0.5
    report(125, 1000)  # too soon after the last line
    assert capsys.readouterr().err.splitlines() == ["checking cells: 100 of 1,000, 18 s left"]
