"""``morphomove compare`` and the new scenario keys through the CLI (exit codes, JSON)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from morphomove.cli import main


def test_compare_json_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp.json"
    code = main(["compare", "--random", "2", "--objectives", "energy", "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    assert data["objectives"] == ["paper", "energy"]
    names = [r["name"] for r in data["scenarios"]]
    assert "paper-barrier" in names and len(names) == data["n_scenarios"]
    summary = {s["objective"]: s for s in data["summary"]}
    assert summary["energy"]["energy_worse"] == 0
    assert summary["energy"]["energy_ratio_median"] <= 1.0
    for row in data["scenarios"]:
        assert row["results"]["energy"]["status"] == "ok"
    captured = capsys.readouterr()
    assert "[1/" in captured.err  # progress on stderr
    assert "objective" in captured.out
    from morphomove.viz.compare_plot import compare_figure

    ticks = [t.get_text() for t in compare_figure(data).axes[0].get_xticklabels()]
    assert sorted(ticks) == sorted(names)  # every scenario named on the x axis


def test_compare_bad_objective_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--random", "0", "--objectives", "cheapest"]) == 2
    assert "--objectives" in capsys.readouterr().err


def test_compare_negative_random_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:  # argparse type: a usage error
        main(["compare", "--random", "-1"])
    assert info.value.code == 2
    assert "--random" in capsys.readouterr().err


@pytest.mark.parametrize("text", [",", " , ,", ""])
def test_compare_empty_objectives_exit_2(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--random", "0", "--objectives", text]) == 2
    assert "--objectives" in capsys.readouterr().err


BASE = {
    "world": {"size_m": [2.0, 2.0, 1.0], "resolution_m": 0.1},
    "start": [0.5, 0.5, 0.0],
    "goal": [1.5, 1.5, 0.0],
}


@pytest.mark.parametrize(
    ("section", "patch", "key"),
    [
        ("planner", {"shortcut": "yes"}, "planner.shortcut"),
        ("planner", {"sensor_range_m": 0.0}, "planner.sensor_range_m"),
        ("planner", {"sensor_range_m": -1.0}, "planner.sensor_range_m"),
        (
            "world",
            {"hidden_obstacles": [{"box": {"min": [1, 1, 0], "max": [0, 2, 1]}}]},
            "world.hidden_obstacles.0.box",
        ),
        ("world", {"hidden_obstacles": [{"wall": {}}]}, "world.hidden_obstacles.0"),
        ("robot", {"fly_speed_m_s": 0.0}, "robot.fly_speed_m_s"),
        ("robot", {"rotor_figure_of_merit": 2.0}, "robot.rotor_figure_of_merit"),
    ],
)
def test_bad_new_keys_exit_2_naming_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], section: str, patch: dict, key: str
) -> None:
    data = json.loads(json.dumps(BASE))
    data.setdefault(section, {}).update(patch)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["plan", str(path)]) == 2
    assert key in capsys.readouterr().err


def test_plan_objective_energy_json(tmp_path: Path) -> None:
    out = tmp_path / "p.json"
    assert main(["plan", "paper-barrier", "--objective", "energy", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["objective"] == "energy" and data["energy_j"] > 0 and data["time_s"] > 0
    out2 = tmp_path / "p2.json"
    assert main(["plan", "paper-barrier", "--json", str(out2)]) == 0
    paper = json.loads(out2.read_text())
    assert paper["objective"] == "paper"
    assert data["energy_j"] <= paper["energy_j"]


def test_plan_no_shortcut_flag(tmp_path: Path) -> None:
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["plan", "detour", "--objective", "energy", "--json", str(a)]) == 0
    assert main(["plan", "detour", "--objective", "energy", "--no-shortcut", "--json", str(b)]) == 0
    short, raw = json.loads(a.read_text()), json.loads(b.read_text())
    assert short["shortcut"] is True and raw["shortcut"] is False
    assert short["energy_j"] < raw["energy_j"]
    assert sum(len(s["points"]) for s in short["segments"]) < sum(
        len(s["points"]) for s in raw["segments"]
    )


def test_compare_progress_is_plain_lines_when_not_a_terminal(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["compare", "--random", "0", "--objectives", "energy"]) == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if not line.startswith("compiling the planning")]
    assert lines and all(line.startswith("[") for line in lines)
    assert "\x1b" not in err


def _without_times(doc: object) -> object:
    """``doc`` without its planning times (the clock's, not the planner's)."""
    if isinstance(doc, dict):
        return {k: _without_times(v) for k, v in doc.items() if "planning_time" not in k}
    if isinstance(doc, list):
        return [_without_times(v) for v in doc]
    return doc


def test_compare_gives_the_same_plans_for_any_jobs(tmp_path: Path, capsys) -> None:
    docs = []
    for jobs in ("1", "2"):
        out = tmp_path / f"cmp{jobs}.json"
        argv = ["compare", "--random", "2", "--objectives", "energy", "--jobs", jobs]
        assert main([*argv, "--json", str(out)]) == 0
        docs.append(json.loads(out.read_text()))
    assert _without_times(docs[0]) == _without_times(docs[1])
    assert [r["name"] for r in docs[1]["scenarios"]][-2:] == ["random-wall-00", "random-gaps-01"]
    err = capsys.readouterr().err
    assert "[1/" in err


def test_compare_resumes_from_its_folder(tmp_path: Path, capsys) -> None:
    kept, first, again = tmp_path / "kept", tmp_path / "a.json", tmp_path / "b.json"
    argv = ["compare", "--random", "1", "--objectives", "energy", "--jobs", "1"]
    assert main([*argv, "--resume", str(kept), "--json", str(first)]) == 0
    doc = json.loads(first.read_text())
    assert doc["schema_version"] == 2 and next(iter(doc)) == "schema_version"
    assert len(list(kept.glob("*.pickle"))) == doc["n_scenarios"]  # one file per scenario
    assert main([*argv, "--resume", str(kept), "--json", str(again)]) == 0
    assert json.loads(again.read_text()) == doc  # read back whole: the same numbers and times
    (tmp_path / "f").write_text("")
    assert main([*argv, "--resume", str(tmp_path / "f")]) == 2
    assert "--resume" in capsys.readouterr().err
