"""The batch commands refuse the unbounded and the malformed at once: exit 2 naming the key or
argument, no traceback, a short message, nothing allocated for a count over its bound."""

from __future__ import annotations

import argparse
import sys

import pytest

from morphomove.batch.limits import MAX_RANDOM_WORLDS, MAX_SEEDS, check_count
from morphomove.batch.sweep import MAX_TRIALS, make_sweep
from morphomove.cli import main
from morphomove.cli.options import LIVE_PORT_DEFAULT, live_port, port_number
from morphomove.errors import ScenarioError


def _bomb() -> str:
    """Nine nested aliases: 9 ** 9 leaves once expanded."""
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    return "\n".join(lines) + "\nfixed:\n  controller.q_diag: *a8\n"


AXIS = "[" + ", ".join(str(0.01 * (i + 1)) for i in range(10_000)) + "]"
"""A grid axis of 10,000 values: three of them are 10 ** 12 cells."""


@pytest.mark.parametrize(
    ("text", "key", "words"),
    [
        (_bomb(), "fixed.controller.q_diag", "aliases expand to"),
        ("grid: " + "[" * 6000 + "]" * 6000 + "\n", "grid", "nest deeper than 64"),
        ("seeds: 2\nseeds: 3\n", "seeds", "appears twice"),
        ("controllers: [open-loop]\nrandom:\n  samples: 2\n  params:\n"
         "    controller.horizon: {integers: [2, 1e23]}\n",
         "random.params.controller.horizon.integers.1", "integer"),
        ("controllers: [open-loop]\nrandom:\n  samples: 2\n  params:\n"
         "    controller.horizon: {integers: [2, 100000000000000000000000]}\n",
         "random.params.controller.horizon", "within +-"),
        (f"grid:\n  controller.r: {AXIS}\n  controller.q_diag.0: {AXIS}\n"
         f"  controller.q_diag.1: {AXIS}\n", "grid", "1,000,000,000,000 trials is more than"),
        ("seeds: 1000000000\n", "seeds", "less than or equal to 1000000"),
        ("controllers: [mpc, open-loop]\nseeds: 600000\n", "seeds", "1,200,000 trials"),
    ],
)  # fmt: skip
def test_a_bad_or_unbounded_sweep_file_is_exit_2_naming_the_key(tmp_path, capsys, text, key, words):
    spec = tmp_path / "s.yaml"
    spec.write_text(text)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert f"error: {key}" in err and words in err, err[:500]
    assert "Traceback" not in err and len(err.encode()) < 2048
    assert not (tmp_path / "out").exists()


def test_a_grid_is_counted_as_the_product_of_its_axes_not_built():
    axis = [0.01 * (i + 1) for i in range(10_000)]
    grid = {"controller.r": axis, "controller.q_diag.0": axis, "controller.q_diag.1": axis}
    with pytest.raises(ScenarioError, match="1,000,000,000,000 trials is more than 1,000,000"):
        make_sweep({"grid": grid})  # 10 ** 12 cells: refused before one is built
    assert MAX_TRIALS == 1_000_000


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["experiment", "paper-table", "--seeds", "1000000000"], "--seeds"),
        (["experiment", "paper-table", "--seeds", "9" * 5000], "--seeds"),
        (["compare", "--random", "1000000000"], "--random"),
        (["compare", "--jobs", "99999999999999999999"], "--jobs"),
        (["sweep", "x.yaml", "--out", "o", "--jobs", "0"], "--jobs"),
    ],
)
def test_a_count_over_its_bound_is_exit_2_naming_the_option(capsys, argv, option):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and "Traceback" not in err and len(err.encode()) < 2048


def test_the_api_checks_its_counts_too():
    from morphomove.batch.compare import suite_sources

    with pytest.raises(ScenarioError, match="n_random: must be an integer from 0 to"):
        suite_sources(MAX_RANDOM_WORLDS + 1, 0)
    with pytest.raises(ScenarioError, match="seeds: expected an integer"):
        check_count(1.5, 1, MAX_SEEDS, "seeds")
    assert check_count(MAX_SEEDS, 1, MAX_SEEDS, "seeds") == MAX_SEEDS


def test_plan_refuses_an_output_that_is_its_scenario_file(tmp_path, capsys):
    scenario = tmp_path / "s.yaml"
    scenario.write_text("world: {size_m: [2, 2, 1]}\nstart: [0.2, 0.2, 0]\ngoal: [1.8, 1.8, 0]\n")
    before = scenario.read_bytes()
    link = tmp_path / "link.json"
    link.symlink_to(scenario)
    for out in (str(scenario), str(link), f"{tmp_path}/./s.yaml"):
        assert main(["plan", str(scenario), "--json", out]) == 2
        err = capsys.readouterr().err
        assert "--json: " in err and "is the SCENARIO input" in err
    assert scenario.read_bytes() == before


def test_live_port_is_a_tcp_port_and_needs_live():
    for good in ("0", "8765", "65535"):
        assert port_number(good) == int(good)
    for bad in ("70000", "-1", "x", "9" * 100):
        with pytest.raises(argparse.ArgumentTypeError):
            port_number(bad)
    assert live_port(argparse.Namespace(live=True, live_port=None)) == LIVE_PORT_DEFAULT
    assert live_port(argparse.Namespace(live=True, live_port=0)) == 0
    assert live_port(argparse.Namespace(live=False, live_port=None)) is None
    with pytest.raises(ScenarioError, match="--live-port: serves nothing without --live"):
        live_port(argparse.Namespace(live=False, live_port=9000))


def test_a_missing_batch_engine_is_exit_2_with_its_pip_command(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray: ImportError
    spec = tmp_path / "s.yaml"
    spec.write_text("controllers: [open-loop]\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--backend", "ray"]) == 2
    err = capsys.readouterr().err
    assert "--backend ray needs the 'ray' extra" in err and "pip install 'morphomove[ray]'" in err


def test_a_missing_record_extra_is_exit_2_with_its_pip_command(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("morphomove.cli.experiment.RECORD_MODULES", ("no_such_module_here",))
    argv = ["experiment", "straight-line", "--record", str(tmp_path / "bag")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--record needs the 'record' extra" in err and "pip install 'morphomove[record]'" in err


def test_the_live_view_refuses_a_port_no_socket_has():
    pytest.importorskip("rosbags")
    from morphomove.record.live import MAX_PORT, check_port

    assert check_port(0) == 0 and check_port(MAX_PORT) == MAX_PORT
    for bad in (70000, -1, True, 8765.0, "8765"):
        with pytest.raises(ScenarioError, match="--live-port: must be a TCP port"):
            check_port(bad)
