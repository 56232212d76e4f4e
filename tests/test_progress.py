"""The progress reporter: a bar on a terminal, plain lines (no control characters) elsewhere;
the first-compile notice."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from rich.console import Console

from morphomove.progress import (
    PLANNING_KERNEL_MODULES,
    ProgressReporter,
    notice_first_compile,
    planning_kernels_cached,
)


def test_quiet_when_stderr_is_not_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    with ProgressReporter("work", total=3) as bar:
        assert not bar.shown
        for k in range(3):
            bar.say(f"step {k}")
            bar.advance()
    captured = capsys.readouterr()
    assert captured.err == "step 0\nstep 1\nstep 2\n"  # the plain lines, nothing else
    assert captured.out == ""
    assert bar.done == 3


def test_a_step_is_its_line_and_one_count(capsys: pytest.CaptureFixture[str]) -> None:
    with ProgressReporter("work", total=2) as bar:
        bar.step("first")
        bar.step("second")
    assert capsys.readouterr().err == "first\nsecond\n"
    assert bar.done == 2


def test_a_bar_with_eta_on_a_terminal() -> None:
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=100)
    with ProgressReporter("paper-table", total=4, console=console) as bar:
        assert bar.shown
        bar.say("seed 0 mpc: fine")
        bar.advance(2)
        console.file.flush()
    text = out.getvalue()
    assert "seed 0 mpc: fine" in text
    assert "paper-table" in text and "\x1b[" in text  # drawn with terminal control codes
    assert "/4" in text  # done / total


def test_unknown_total_can_be_given_later() -> None:
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=100)
    with ProgressReporter("video", None, console=console) as bar:
        bar.set_total(10)
        bar.advance()
    assert bar.done == 1


def _package(tmp_path: Path, cached: tuple[str, ...]) -> Path:
    planning = tmp_path / "planning"
    (planning / "__pycache__").mkdir(parents=True)
    for stem in PLANNING_KERNEL_MODULES:
        (planning / f"{stem}.py").write_text("")
    for stem in cached:
        (planning / "__pycache__" / f"{stem}.kernel-10.py311.nbi").write_bytes(b"")
    return tmp_path


def test_first_compile_notice_only_without_a_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    lines: list[str] = []
    cold = _package(tmp_path / "cold", ("astar",))
    assert not planning_kernels_cached(cold)
    assert notice_first_compile(lines.append, cold)
    assert len(lines) == 1 and lines[0].startswith("compiling the planning kernels (first run")
    warm = _package(tmp_path / "warm", PLANNING_KERNEL_MODULES)
    assert planning_kernels_cached(warm)
    assert not notice_first_compile(lines.append, warm)
    assert len(lines) == 1


def test_first_compile_notice_reads_numba_cache_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pkg = _package(tmp_path / "pkg", ())
    cache = tmp_path / "cache" / "some" / "where"
    cache.mkdir(parents=True)
    for stem in PLANNING_KERNEL_MODULES:
        (cache / f"{stem}.kernel-10.py311.nbi").write_bytes(b"")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    assert planning_kernels_cached(pkg)
