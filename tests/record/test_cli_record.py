"""``mission --record`` and ``experiment --record`` on the command line: the bag beside the
other outputs, written for a failed mission too, nothing left by bad paths or an interrupt."""

from __future__ import annotations

import json
import sys

import pytest

from morphomove.cli import EXIT_SIGINT, EXIT_SIGTERM, Terminated, main
from morphomove.cli.mission import _on_plant

from .conftest import read_mcap


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir())


def test_mission_record_writes_the_bag_with_the_json(tmp_path, capsys):
    bag, js = tmp_path / "run", tmp_path / "run.json"
    code = main(["mission", "--sim", "kinematic", "--record", str(bag), "--json", str(js)])
    assert code == 0
    assert "(rosbag2, MCAP)" in capsys.readouterr().out
    counts, _, _ = read_mcap(bag)
    assert counts["/tf"] == len(json.loads(js.read_text())["trajectory"])
    assert _leftovers(tmp_path) == ["run", "run.json"]  # no temporary left
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "run.mcap"]


def test_a_failing_mission_still_writes_its_bag(tmp_path):
    bag = tmp_path / "blind"
    code = main(
        ["mission", "hidden-wall", "--sim", "kinematic", "--no-replan", "--record", str(bag)]
    )
    assert code == 4  # collided with the hidden wall
    counts, _, _ = read_mcap(bag)
    assert counts["/tf"] > 0 and counts["/mission/events"] >= 2


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--record", "{tmp}/exists"], "exists already"),
        (["--record", "{tmp}/no/such/folder/bag"], "does not exist"),
        (["--record", "{tmp}/same", "--json", "{tmp}/same"], "also the --json output"),
        (["--record", ""], "empty"),
    ],
)
def test_bad_record_path_exits_2_before_any_work(argv, needle, tmp_path, capsys):
    (tmp_path / "exists").mkdir()
    args = [a.format(tmp=tmp_path) for a in argv]
    assert main(["mission", "--sim", "kinematic", *args]) == 2
    err = capsys.readouterr().err
    assert "--record" in err and needle in err
    assert _leftovers(tmp_path) == ["exists"]


@pytest.mark.parametrize(
    ("signal_exc", "code"), [(KeyboardInterrupt, EXIT_SIGINT), (Terminated, EXIT_SIGTERM)]
)
def test_an_interrupt_while_writing_leaves_no_temporary(signal_exc, code, tmp_path, monkeypatch):
    import morphomove.record.recorder as recorder

    real = recorder.write_bag

    def interrupted(path, messages):
        real(path, messages)  # the whole bag in its temporary directory, then the signal
        raise signal_exc

    monkeypatch.setattr(recorder, "write_bag", interrupted)
    bag, js = tmp_path / "run", tmp_path / "run.json"
    assert main(["mission", "--sim", "kinematic", "--record", str(bag), "--json", str(js)]) == code
    assert _leftovers(tmp_path) == []  # neither the bag, nor its temporary, nor the JSON


def test_record_without_rosbags_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "rosbags", None)  # import rosbags -> ImportError
    assert main(["mission", "--sim", "kinematic", "--record", str(tmp_path / "b")]) == 2
    assert "morphomove[record]" in capsys.readouterr().err
    assert _leftovers(tmp_path) == []


def test_experiment_record_writes_one_bag_per_controller(tmp_path, capsys):
    out = tmp_path / "exp"
    assert main(["experiment", "straight-line", "--record", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["mpc", "open-loop"]
    for name in ("mpc", "open-loop"):
        counts, _, _ = read_mcap(out / name)
        assert counts["/mpc/substeps"] > 0 and counts["/planned_path"] == 1
    assert _leftovers(tmp_path) == ["exp"]


def test_experiment_record_refuses_paper_table(tmp_path, capsys):
    assert main(["experiment", "paper-table", "--record", str(tmp_path / "t")]) == 2
    assert "--record" in capsys.readouterr().err


class _Plant:
    """A stand-in rendering plant: records the frame hook it is given."""

    class capabilities:
        renders = True
        name = "fake"

    model = None

    def __init__(self):
        self.hook = None

    def set_frame_hook(self, hook):
        self.hook = hook


def test_video_and_record_hooks_are_composed():
    calls = []

    class Video:  # a stand-in for the command's private _Video: _on_plant calls its _frame
        def attach(self, plant):
            plant.set_frame_hook(self._frame)

        def _frame(self, model, data):
            calls.append("video")

    class Recorder:
        frame_hook = None

        def attach(self, plant):
            self.frame_hook = lambda m, d: calls.append("record")
            plant.set_frame_hook(self.frame_hook)

    plant = _Plant()
    _on_plant(Video(), Recorder())(plant)
    plant.hook(None, None)
    assert calls == ["video", "record"]
    assert _on_plant(None, None) is None
