"""``morphomove.io``: whole-or-nothing files, links followed, devices and FIFOs written into,
permissions as ``open()`` gives them. Only FIFOs and pipes stand in for devices here: a test
never writes to a real device node."""

from __future__ import annotations

import errno
import json
import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from morphomove.errors import OutputError
from morphomove.io import Outputs, hold_signals, output_path_problem, write_atomic, write_json


@pytest.fixture
def umask_027() -> Iterator[None]:
    old = os.umask(0o027)
    try:
        yield
    finally:
        os.umask(old)


def test_write_json_whole_and_atomic(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    out = tmp_path / "sub" / "x.json"
    write_json(out, {"a": 1})
    assert json.loads(out.read_text()) == {"a": 1}
    with pytest.raises(ValueError):
        write_json(out, {"a": float("nan")})
    assert json.loads(out.read_text()) == {"a": 1}  # the earlier good file survives

    def broken(tmp: Path) -> None:
        tmp.write_text("half")
        raise RuntimeError("writer died")

    with pytest.raises(RuntimeError):
        write_atomic(out, broken)
    assert json.loads(out.read_text()) == {"a": 1}
    assert sorted(p.name for p in out.parent.iterdir()) == ["x.json"]  # no temp left


def test_new_file_gets_the_umask_mode(tmp_path: Path, umask_027: None) -> None:
    out = tmp_path / "x.json"
    write_json(out, [])
    assert stat.S_IMODE(out.stat().st_mode) == 0o640  # 0o666 & ~0o027, not mkstemp's 0o600


def test_replaced_file_keeps_its_mode(tmp_path: Path, umask_027: None) -> None:
    out = tmp_path / "x.json"
    out.write_text("old")
    out.chmod(0o604)
    write_json(out, [1])
    assert stat.S_IMODE(out.stat().st_mode) == 0o604
    assert json.loads(out.read_text()) == [1]


def test_symlink_target_is_replaced_not_the_link(tmp_path: Path) -> None:
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_json(link, {"new": True})
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert json.loads(real.read_text()) == {"new": True}

    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "later.json")
    write_json(dangling, [2])
    assert dangling.is_symlink()
    assert json.loads((tmp_path / "later.json").read_text()) == [2]


def test_fifo_is_written_into_not_replaced(tmp_path: Path) -> None:
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # lets the writer open without blocking
    try:
        write_json(fifo, {"via": "fifo"})
        data = os.read(reader, 65536)
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # still a FIFO
    assert json.loads(data) == {"via": "fifo"}


def test_descriptor_alias_is_written_into(tmp_path: Path) -> None:
    """As ``--json /dev/stdout`` with stdout a pipe: a link to ``/proc/self/fd/N``."""
    r, w = os.pipe()
    link = tmp_path / "stdout"
    link.symlink_to(f"/proc/self/fd/{w}")
    try:
        write_json(link, [3])
        os.close(w)
        w = -1
        data = os.read(r, 65536)
    finally:
        os.close(r)
        if w >= 0:
            os.close(w)
    assert link.is_symlink()
    assert json.loads(data) == [3]


def test_output_path_problem(tmp_path: Path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("")
    assert "/a' does not exist" in str(output_path_problem(tmp_path / "a" / "c.json"))
    assert "/b' does not exist" in str(output_path_problem(tmp_path / "a" / "b" / "c.json"))
    assert output_path_problem(afile) is None
    assert output_path_problem("/dev/null") is None
    assert "directory" in str(output_path_problem(tmp_path))
    assert "not a directory" in str(output_path_problem(afile / "x.json"))
    assert "not a directory" in str(output_path_problem(afile / "deeper" / "x.json"))


def test_a_figure_path_needs_a_known_file_ending(tmp_path):
    from morphomove.io import FIGURE_SUFFIXES

    assert output_path_problem(tmp_path / "fig.png", FIGURE_SUFFIXES) is None
    assert output_path_problem(tmp_path / "fig.PDF", FIGURE_SUFFIXES) is None
    for bad in ("fig", "fig.xyz"):
        problem = output_path_problem(tmp_path / bad, FIGURE_SUFFIXES)
        assert problem is not None and ".png" in problem
    assert output_path_problem(tmp_path / "noext") is None  # no suffixes asked for: any name


def test_a_name_too_long_for_its_temporary_file_is_refused_up_front(tmp_path):
    ok, long = "a" * 240 + ".json", "a" * 246 + ".json"  # 245 and 251 bytes
    assert output_path_problem(tmp_path / ok) is None
    problem = output_path_problem(tmp_path / long)
    assert problem is not None and "245 bytes" in problem
    write_json(tmp_path / ok, {"a": 1})  # the longest accepted name really can be written
    assert json.loads((tmp_path / ok).read_text()) == {"a": 1}


def test_a_symbolic_link_loop_is_named(tmp_path):
    loop = tmp_path / "loop.json"
    loop.symlink_to(loop)
    assert output_path_problem(loop) == "it is a symbolic link loop"


def test_a_write_the_disk_refuses_is_an_output_error_naming_the_file(tmp_path):
    from morphomove.errors import OutputError

    def full(tmp):
        raise OSError(errno.ENOSPC, "No space left on device")

    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(OutputError, match=r"cannot write .*out\.json.*No space left"):
        write_atomic(target, full)
    assert target.read_text() == "old" and list(tmp_path.iterdir()) == [target]


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full on this system")
def test_dev_full_is_an_output_error():
    from morphomove.errors import OutputError

    with pytest.raises(OutputError, match="/dev/full"):
        write_json("/dev/full", {"a": 1})


def test_a_missing_folder_is_not_created(tmp_path):
    out = tmp_path / "missing" / "x.json"
    with pytest.raises(OutputError, match=r"missing/x\.json.*No such file"):
        write_json(out, [1])
    assert list(tmp_path.iterdir()) == []


def _fig(tmp: Path) -> None:
    tmp.write_bytes(b"new figure")


def test_outputs_are_renamed_together_when_every_one_is_complete(tmp_path):
    plot, doc = tmp_path / "p.png", tmp_path / "d.json"
    with Outputs():
        assert write_atomic(plot, _fig) == plot
        write_json(doc, {"a": 1})
        assert not plot.exists() and not doc.exists()  # rendered, not yet renamed
        assert len([p for p in tmp_path.iterdir() if p.name.startswith(".")]) == 2
    assert plot.read_bytes() == b"new figure" and json.loads(doc.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.json", "p.png"]


@pytest.mark.parametrize("failure", [ValueError, KeyboardInterrupt])
def test_a_later_failure_replaces_none_of_the_earlier_outputs(tmp_path, failure):
    plot, doc = tmp_path / "p.png", tmp_path / "d.json"
    plot.write_bytes(b"old figure")
    doc.write_text("old json")

    def broken(tmp: Path) -> None:
        tmp.write_text("half")
        raise failure("writer died")

    with pytest.raises(failure), Outputs():
        write_atomic(plot, _fig)
        write_atomic(doc, broken)
    assert plot.read_bytes() == b"old figure" and doc.read_text() == "old json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.json", "p.png"]  # no temp left


def test_an_os_error_in_a_later_output_is_an_output_error_and_keeps_the_earlier(tmp_path):
    plot = tmp_path / "p.png"
    plot.write_bytes(b"old figure")
    with pytest.raises(OutputError, match="missing"), Outputs() as outputs:
        outputs.write(plot, _fig)
        outputs.write(tmp_path / "missing" / "d.json", _fig)
    assert plot.read_bytes() == b"old figure" and list(tmp_path.iterdir()) == [plot]


def test_a_fifo_in_a_transaction_is_written_at_once(tmp_path):
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        with Outputs():
            write_json(fifo, [5])
            assert json.loads(os.read(reader, 65536)) == [5]
    finally:
        os.close(reader)


def test_held_signals_are_delivered_after_the_block():
    import signal

    with pytest.raises(KeyboardInterrupt), hold_signals():
        signal.raise_signal(signal.SIGINT)
        reached = True  # the block ran to its end before the interrupt
    assert reached
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
