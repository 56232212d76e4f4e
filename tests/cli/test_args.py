"""Shared CLI argument checks: integer options (``--seed``, ``--horizon``) and output paths.

Both must fail with exit 2 naming the option before any work, never with a late traceback
(exit 1) or after some outputs were already written.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from morphomove.cli import (
    check_output_paths,
    horizon_int,
    main,
    non_negative_float,
    non_negative_int,
    planner_name,
)
from morphomove.errors import ScenarioError


def _usage_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    return capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["experiment", "straight-line", "--seed", "-1"],
        ["compare", "--random", "2", "--seed", "-5"],
        ["compare", "--random", "0", "--seed", "x"],
    ],
)
def test_negative_seed_is_a_usage_error(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert "--seed" in _usage_error(argv, capsys)


def test_horizon_one_is_a_usage_error_that_says_why(capsys: pytest.CaptureFixture[str]) -> None:
    err = _usage_error(["experiment", "straight-line", "--horizon", "1"], capsys)
    assert "--horizon" in err and "two sub-steps" in err


def test_argument_types() -> None:
    assert non_negative_int("0") == 0 and non_negative_int("7") == 7
    assert horizon_int("2") == 2
    for bad in ("-1", "1.5", ""):
        with pytest.raises(argparse.ArgumentTypeError):
            non_negative_int(bad)
    with pytest.raises(argparse.ArgumentTypeError):
        horizon_int("1")
    assert non_negative_float("0") == 0.0 and non_negative_float("0.25") == 0.25
    for bad in ("-0.1", "nan", "inf", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            non_negative_float(bad)


def test_planner_name_is_checked_against_the_registry() -> None:
    from morphomove.planning.base import planner_names

    for name in planner_names():
        assert planner_name(name) == name
    with pytest.raises(argparse.ArgumentTypeError, match="known are distance, energy"):
        planner_name("teleport")


@pytest.mark.parametrize("command", ["plan", "mission"])
def test_objective_is_a_usage_error_in_plan_and_mission(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _usage_error([command, "paper-barrier", "--objective", "nope"], capsys)
    assert "--objective" in err and "unknown planner 'nope'" in err


def test_bad_output_path_fails_before_any_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    png = tmp_path / "q.png"
    code = main(["plan", "paper-barrier", "--plot", str(png), "--json", str(afile / "x.json")])
    assert code == 2
    err = capsys.readouterr().err
    assert "--json" in err and "not a directory" in err
    assert not png.exists()  # nothing written before the check


@pytest.mark.parametrize(
    "argv",
    [
        ["gait", "--plot", "{png}", "--json", "{dir}"],
        ["experiment", "straight-line", "--plot", "{png}", "--json", "{dir}"],
        ["compare", "--random", "0", "--plot", "{png}", "--json", "{dir}"],
    ],
)
def test_directory_output_is_exit_2_in_every_command(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "q.png"
    argv = [a.format(png=png, dir=tmp_path) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--json" in err and "directory" in err
    assert not png.exists()


def test_check_output_paths(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("")
    check_output_paths({"--json": str(tmp_path / "x.json"), "--plot": None})
    check_output_paths({"--json": "/dev/null", "--plot": "/dev/null"})  # checked, not written
    with pytest.raises(ScenarioError, match="--plot"):
        check_output_paths({"--plot": str(tmp_path / "f" / "sub" / "x.png")})
    with pytest.raises(ScenarioError, match=r"--plot.*also the --json"):
        check_output_paths({"--json": str(tmp_path / "a.png"), "--plot": str(tmp_path / "a.png")})
    with pytest.raises(ScenarioError, match=r"--json.*empty"):
        check_output_paths({"--json": ""})
    with pytest.raises(ScenarioError, match=r"--json.*does not exist"):
        check_output_paths({"--json": str(tmp_path / "new" / "deeper" / "x.json")})
    with pytest.raises(ScenarioError, match=r"--video.*\.mp4"):
        check_output_paths({"--video": str(tmp_path / "v.avi")})
    with pytest.raises(ScenarioError, match=r"--video.*regular file"):
        check_output_paths({"--video": "/dev/null"})
    with pytest.raises(ScenarioError, match=r"--schedule-plot.*\.png"):
        check_output_paths({"--schedule-plot": str(tmp_path / "s")})


LONG_NAME = "a" * 245 + ".json"
"""A legal 250-byte file name whose temporary name (10 bytes more) would not fit."""


@pytest.mark.parametrize(
    ("argv", "option", "says"),
    [
        (["plan", "{sc}", "--plot", "plan"], "--plot", "it has no file ending"),
        (["plan", "{sc}", "--plot", "x.xyz"], "--plot", ".xyz is not a known format"),
        (["plan", "{sc}", "--plot", "/nonexistent/dir/x.png"], "--plot", "does not exist"),
        (["gait", "--plot", "noext"], "--plot", "use one of .png"),
        (["mission", "--sim", "kinematic", "--plot", "mplot"], "--plot", "no file ending"),
        (["mission", "--video", "v.mkv"], "--video", "use one of .mp4"),
        (["plan", "{sc}", "--json", LONG_NAME], "--json", "250 bytes long"),
        (["mission", "--sim", "kinematic", "--json", "loop.json"], "--json", "link loop"),
    ],
)
def test_a_bad_output_path_is_exit_2_naming_the_option_before_any_work(
    argv: list[str],
    option: str,
    says: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import morphomove.world.scenario as scenario_module

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("the command started its work before checking its outputs")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(scenario_module, "load_scenario", no_work)
    (tmp_path / "loop.json").symlink_to(tmp_path / "loop.json")
    good = tmp_path / "good.json"
    argv = [a.format(sc="paper-barrier") for a in argv] + (
        ["--json", str(good)] if "--json" not in argv else []
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert option in err and says in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop.json"]  # nothing written
    assert not Path("/nonexistent").exists()
