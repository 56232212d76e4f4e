"""The README's commands work as it says: the Python examples run, the CLI examples exit 0,
and (slow) the quick start's first line installs and runs the main job in a fresh venv."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, re.S)


def _quick_start() -> list[str]:
    section = README.split("## Quick start", 1)[1]
    block = re.search(r"```[a-z]*\n(.*?)```", section, re.S)
    assert block is not None
    return [ln for ln in block.group(1).splitlines() if ln.strip()]


def test_quick_start_has_exactly_two_command_lines() -> None:
    lines = _quick_start()
    assert len(lines) == 2
    assert "pytest" in lines[1] and "mission" in lines[0]


PYTHON_BLOCKS = _blocks("python")


def test_readme_has_python_examples() -> None:
    assert len(PYTHON_BLOCKS) >= 2


@pytest.mark.parametrize("index", range(len(PYTHON_BLOCKS)))
def test_python_example_runs(index: int, tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-c", PYTHON_BLOCKS[index]],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "reached" in out.stdout


def _cli_examples() -> list[str]:
    section = README.split("## Three things to try", 1)[1]
    block = re.search(r"```\n(.*?)```", section, re.S)
    assert block is not None
    return [ln.split("#")[0].strip() for ln in block.group(1).splitlines() if ln.strip()]


@pytest.mark.slow
@pytest.mark.parametrize("line", _cli_examples())
def test_cli_example_exits_0(line: str, tmp_path: Path) -> None:
    args = shlex.split(line)
    assert args[0] == "morphomove"
    cmd = [sys.executable, "-c", "import sys; from morphomove.cli import main; sys.exit(main())"]
    out = subprocess.run(cmd + args[1:], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]


@pytest.mark.slow
def test_quick_start_first_line_on_a_fresh_copy(tmp_path: Path) -> None:
    """The first quick-start line, verbatim, in a copy of the source tree (a new venv, pip
    install, the default mission on the twin, its figure written)."""
    copy = tmp_path / "morphomove"
    shutil.copytree(
        ROOT,
        copy,
        ignore=shutil.ignore_patterns(".venv", ".git", "__pycache__", "*.egg-info", "build"),
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "PYTHON"))}
    out = subprocess.run(
        ["bash", "-c", _quick_start()[0]],
        cwd=copy,
        capture_output=True,
        text=True,
        timeout=1200,
        env=env,
    )
    assert out.returncode == 0, (out.stdout[-1500:], out.stderr[-1500:])
    assert "status: reached" in out.stdout
    assert (copy / "mission.png").read_bytes()[:4] == b"\x89PNG"
