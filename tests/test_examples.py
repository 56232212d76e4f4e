"""Every script in examples/ runs to completion and says what it should."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

EXPECTED = {
    "plan_and_plot.py": ["paper: walk", "wrote"],
    "custom_scenario.py": ["first plan: walk", "repair", "reached: executed walk -> fly"],
    "parameter_study.py": ["horizon", "      6"],
    "twin_mission.py": ["reached: walk -> fly -> walk", "wrote"],
}


def test_every_example_is_checked() -> None:
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs(name: str, tmp_path: Path) -> None:
    args = [sys.executable, str(EXAMPLES / name)]
    if name == "plan_and_plot.py":
        args += ["two-walls", str(tmp_path)]
    elif name == "twin_mission.py":
        args += [str(tmp_path)]
    elif name == "parameter_study.py":
        args += ["1"]
    out = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    for text in EXPECTED[name]:
        assert text in out.stdout, out.stdout[-2000:]
    if name == "plan_and_plot.py":
        assert (tmp_path / "two-walls-plan.png").read_bytes()[:4] == b"\x89PNG"
    if name == "twin_mission.py":
        assert (tmp_path / "twin-mission.json").stat().st_size > 0
