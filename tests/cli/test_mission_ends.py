"""How `morphomove mission` ends when the mission ends before it begins."""

from __future__ import annotations

import json
from pathlib import Path

from morphomove.cli import main

SETTLE = """\
world:
  size_m: [6.0, 4.0, 3.0]
  resolution_m: 0.05
  obstacles:
    - box: {min: [1.4, 1.5, 0.0], max: [1.8, 2.5, 1.0]}
start: [1.0, 2.0, 0.0]
goal: [5.0, 2.0, 0.0]
"""


def test_twin_touching_an_obstacle_while_settling_exits_4_with_its_outputs(
    tmp_path: Path, capsys
) -> None:
    sc, out, fig = tmp_path / "s.yaml", tmp_path / "m.json", tmp_path / "m.png"
    sc.write_text(SETTLE)
    assert main(["mission", str(sc), "--json", str(out), "--plot", str(fig)]) == 4
    doc = json.loads(out.read_text())
    assert doc["status"] == "collided" and "while settling" in doc["message"]
    assert "world.obstacles.0" in doc["message"]
    assert fig.read_bytes()[:4] == b"\x89PNG"
    assert "collided" in capsys.readouterr().err


def test_start_at_the_goal_exits_0(tmp_path: Path) -> None:
    sc, out = tmp_path / "s.yaml", tmp_path / "m.json"
    sc.write_text(
        "world: {size_m: [4.0, 2.0, 2.0], resolution_m: 0.1}\n"
        "start: [1.0, 1.0, 0.0]\ngoal: [1.0, 1.0, 0.0]\n"
    )
    assert main(["mission", str(sc), "--sim", "kinematic", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["status"] == "reached"
