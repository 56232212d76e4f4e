"""The command line's edge: what the fuzzer (tests/test_fuzz.py) found, each fixed once at the
entry point. Long option values are quoted short; ``--horizon`` keeps the scenario's range;
a file name that is not UTF-8 prints; the console script prints no Python warnings (while a
caller of :func:`morphomove.cli.main`, the test suite first, still sees them)."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from morphomove.cli import MESSAGE_LIMIT_CHARS, bounded_message, horizon_int, main

SRC = str(Path(__file__).resolve().parents[2] / "src")


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    return {**env, "PYTHONPATH": SRC, **extra}


def test_a_long_option_value_is_quoted_short(capsys):
    with pytest.raises(SystemExit) as info:
        main(["mission", "--sim", "x" * 3000])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "unknown simulator 'xxxxx" in err and "x...': known are kinematic" in err
    assert len(err.encode("utf-8")) < 1024  # argparse echoed all 3000 characters


def test_a_long_output_path_is_quoted_short(capsys):
    assert main(["plan", "paper-barrier", "--json", "y" * 3000]) == 2
    err = capsys.readouterr().err
    assert err.startswith("morphomove plan: error: --json: cannot write 'yyyy")
    assert len(err.encode("utf-8")) < 1024


def test_an_output_name_no_file_system_can_hold_is_bad_input(capsys):
    """A lone surrogate (possible in a Python caller's argv, not a shell's) was an internal
    error (UnicodeEncodeError) when the output was opened."""
    assert main(["experiment", "straight-line", "--sim", "kinematic", "--json", "\ud800"]) == 2
    err = capsys.readouterr().err
    assert "--json: cannot write '\\ud800': the name has a character no file name" in err


def test_bounded_message_cuts_quoted_values_and_the_whole():
    assert bounded_message("got 'abc'") == "got 'abc'"
    short = bounded_message(f'got "{"z" * 100}" and {"w" * 2000}')
    assert short.startswith('got "' + "z" * 50 + '..."') and len(short) == MESSAGE_LIMIT_CHARS


def test_bounded_message_leaves_apostrophes_alone():
    """A quoted value ending in a bracket, then an apostrophe 60 characters on: the text
    between them was cut as if quoted, mid-sentence."""
    text = (
        "got '(0.5, 1)', which the solver refuses for this twin's contacts, as it says here in "
        "full (MuJoCo's useful range is 1 to about 100)"
    )
    assert bounded_message(text) == text


def test_the_horizon_option_keeps_the_scenarios_range():
    assert horizon_int("50") == 50
    with pytest.raises(argparse.ArgumentTypeError, match="between 2 and 50 sub-steps"):
        horizon_int("500")  # an MPC of 500 stages: ran for hours


def test_a_file_name_that_is_not_utf8_prints(tmp_path):
    """A strict UTF-8 stdout (a UTF-8 locale) cannot print the byte 0xff of a file name: the
    "wrote" line ended the command with an internal error after the file was written."""
    out = os.fsdecode(os.fsencode(str(tmp_path)) + b"/\xff.json")
    proc = subprocess.run(
        [sys.executable, "-m", "morphomove", "plan", "paper-barrier", "--json", out],
        capture_output=True,
        env=_env(PYTHONIOENCODING="utf-8:strict"),
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr.decode("utf-8", "replace")
    assert b"wrote " in proc.stdout and Path(out).is_file()


NOISY = textwrap.dedent(
    """
    import sys, warnings
    import numpy as np
    import morphomove.world.scenario as scenario
    real = scenario.load_scenario

    def noisy(source):
        np.float64(1e308) * np.float64(10.0)  # a numerical warning: overflow
        warnings.warn("a dependency's notice", FutureWarning)
        return real(source)

    scenario.load_scenario = noisy
    from morphomove.cli import main
    sys.argv = ["morphomove", *sys.argv[1:]]
    sys.exit(main())
    """
)
"""A console run of ``morphomove ARGS`` in which loading the scenario warns twice."""


@pytest.mark.parametrize(
    ("args", "shown"),
    [(["plan", "paper-barrier"], False), (["--debug", "plan", "paper-barrier"], True)],
)
def test_the_console_script_prints_no_warnings_unless_debugging(args, shown):
    proc = subprocess.run(
        [sys.executable, "-c", NOISY, *args],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert ("Warning" in proc.stderr) is shown, proc.stderr
    if shown:
        assert "RuntimeWarning: overflow" in proc.stderr and "FutureWarning" in proc.stderr


def test_a_python_caller_of_main_still_sees_the_warnings(monkeypatch, capsys):
    import morphomove.world.scenario as scenario

    real = scenario.load_scenario

    def noisy(source):
        np.float64(1e308) * np.float64(10.0)
        return real(source)

    monkeypatch.setattr(scenario, "load_scenario", noisy)
    with pytest.warns(RuntimeWarning, match="overflow"):
        assert main(["plan", "paper-barrier"]) == 0


def test_gait_refuses_a_sub_millimetre_step_and_a_huge_sample_count(capsys):
    assert main(["gait", "--step-length", "5e-324", "--json", "-"]) == 2
    err = capsys.readouterr().err
    assert "--step-length" in err and "5e-324" in err
    assert main(["gait", "--samples", "100000000"]) == 2
    assert "--samples" in capsys.readouterr().err


def test_plan_clearance_beyond_the_inflation_range_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["plan", "paper-barrier", "--clearance-m", "1e308"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--clearance-m" in err and len(err) < 400


def test_view_refuses_a_simulator_that_does_not_render(monkeypatch, capsys):
    # view takes its plant from the registry, by what the plant declares, not by its name
    monkeypatch.setenv("DISPLAY", ":99")
    assert main(["view", "paper-barrier", "--sim", "kinematic"]) == 2
    err = capsys.readouterr().err
    assert "the kinematic simulator does not render a scene; ones that do: twin" in err
