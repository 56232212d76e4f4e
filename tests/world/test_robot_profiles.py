"""Robot profiles (``roles.ROBOTS``, ``simulator.robot``): ``paper`` is Table I, ``lab`` the
authors' hardware with H and a_max from its standing pose; a scenario's ``robot:`` section
overrides on top of the profile."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from morphomove import roles
from morphomove.errors import ScenarioError
from morphomove.robot import DEFAULT_PARAMS
from morphomove.world.robots import LAB_ROBOT, PAPER_ROBOT, RobotProfile, leg_plane_fk
from morphomove.world.scenario import load_scenario, robot_profile

TINY = (Path(__file__).parent / "data" / "tiny.yaml").read_text(encoding="utf-8")


def _load(tmp_path: Path, extra: str):
    path = tmp_path / "s.yaml"
    path.write_text(TINY + extra, encoding="utf-8")
    return load_scenario(str(path))


def test_the_registry_holds_paper_first_and_lab():
    assert roles.ROBOTS in roles.ROLES
    assert roles.ROBOTS.names() == ["paper", "lab"]
    assert roles.ROBOTS.get("paper") is PAPER_ROBOT and roles.ROBOTS.get("lab") is LAB_ROBOT
    assert all(roles.ROBOTS.describe(n) for n in roles.ROBOTS.names())
    assert isinstance(LAB_ROBOT, RobotProfile)


def test_paper_is_table_one_and_the_default(tmp_path):
    assert PAPER_ROBOT.params() is DEFAULT_PARAMS
    scenario = _load(tmp_path, "")
    assert scenario.spec.simulator.robot == "paper"
    assert robot_profile(scenario.spec) is PAPER_ROBOT
    assert scenario.params == DEFAULT_PARAMS
    assert scenario.params.a_max_m == pytest.approx(0.1830, abs=1e-4)  # eq. (amax), Table I


def test_lab_derives_h_and_a_max_from_the_standing_pose(tmp_path):
    p = _load(tmp_path, "simulator:\n  robot: lab\n").params
    assert (p.femur_m, p.tibia_m) == (0.155, 0.275)
    # femur -25 deg, tibia -65 deg relative to it: the tibia stands vertical
    height = 0.155 * math.sin(math.radians(25.0)) + 0.275
    assert p.body_height_m == pytest.approx(height)
    assert p.a_max_m == pytest.approx(math.sqrt(0.43**2 - height**2))  # eq. (amax)
    assert p.a_max_m == pytest.approx(0.2626, abs=1e-4)
    assert [round(math.degrees(v)) for v in p.theta1_range_rad] == [-90, 30]
    assert [round(math.degrees(v)) for v in p.theta2_range_rad] == [-90, 90]
    assert [round(math.degrees(v)) for v in p.theta0_range_rad] == [-30, 30]
    x, z = leg_plane_fk(p.femur_m, p.tibia_m, *LAB_ROBOT.standing_pose_rad or (0.0, 0.0))
    assert (x, -z) == (pytest.approx(0.155 * math.cos(math.radians(25.0))), height)
    assert p.mass_kg == DEFAULT_PARAMS.mass_kg  # what the code does not give stays the paper's


def test_the_robot_section_overrides_on_top_of_the_profile(tmp_path):
    p = _load(tmp_path, "simulator:\n  robot: lab\nrobot:\n  mass_kg: 11.0\n").params
    assert (p.femur_m, p.tibia_m, p.mass_kg) == (0.155, 0.275, 11.0)
    q = _load(tmp_path, "simulator:\n  robot: lab\nrobot:\n  body_height_m: 0.33\n").params
    assert q.body_height_m == 0.33 and q.a_max_m == pytest.approx(math.sqrt(0.43**2 - 0.33**2))


def test_an_unknown_robot_names_its_key(tmp_path):
    with pytest.raises(ScenarioError) as info:
        _load(tmp_path, "simulator:\n  robot: labs\n")
    assert info.value.key == "simulator.robot"
    assert "did you mean 'lab'" in str(info.value)


@pytest.mark.parametrize(
    ("line", "key"), [("robot: labs", "simulator.robot"), ("servo: mx28", "simulator.servo")]
)
def test_the_command_line_exits_2_naming_the_key(tmp_path, line, key):
    path = tmp_path / "s.yaml"
    path.write_text(TINY + f"simulator:\n  {line}\n", encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "morphomove", "plan", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 2
    assert f"{key}: unknown" in run.stderr
