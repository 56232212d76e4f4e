"""The public API: every exported name resolves, and importing the package stays cheap."""

from __future__ import annotations

import subprocess
import sys

import pytest

import morphomove
from morphomove.mission.options import MissionOptions


@pytest.mark.parametrize("name", morphomove.__all__)
def test_every_exported_name_resolves(name: str) -> None:
    assert getattr(morphomove, name) is not None


def test_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        _ = morphomove.nonsense  # type: ignore[attr-defined]


def test_import_loads_no_heavy_dependency() -> None:
    code = (
        "import sys, morphomove; "
        "print(sorted(m for m in ('numba', 'casadi', 'mujoco', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_a_mission_through_the_facade() -> None:
    scenario = morphomove.load_scenario("detour")
    result = morphomove.run_mission(scenario, MissionOptions(plant="kinematic"))
    assert result.status is morphomove.ExitStatus.REACHED
    assert result.modes_executed == ["walk"]


def test_all_lists_exactly_the_lazy_names() -> None:
    # private on purpose: the lazy-name table is what __all__ must list, and nothing public has it
    assert sorted(morphomove.__all__) == sorted(["__version__", *morphomove._EXPORTS])


def test_the_registry_helpers_are_public_and_light():
    import morphomove
    from morphomove import roles

    assert morphomove.Registry is type(roles.SENSORS)
    assert morphomove.unknown_name_message("sensor", "x", ["ideal"]) == (
        "unknown sensor 'x': known are ideal"
    )
    declared = morphomove.plant_declares("twin")
    assert isinstance(declared, morphomove.PlantCapabilities)
    assert declared.physics and declared.flight
    assert not morphomove.plant_declares("kinematic").physics


def test_the_api_names_a_bad_argument():
    """``load_scenario(None)`` and ``plan(None)`` raised a bare TypeError / AttributeError."""
    from morphomove.errors import ArgumentError

    with pytest.raises(ArgumentError, match="source: load_scenario needs a file path"):
        morphomove.load_scenario(None)  # type: ignore[arg-type]
    with pytest.raises(ArgumentError, match="scenario: plan needs a Scenario"):
        morphomove.plan(None)  # type: ignore[arg-type]


def test_registering_over_a_built_in_needs_replace():
    """``register_walk_controller("mpc", ...)`` silently replaced the paper's MPC."""
    from morphomove import roles
    from morphomove.control.base import register_walk_controller
    from morphomove.errors import ArgumentError
    from morphomove.planning.base import register_planner

    before = roles.WALK_CONTROLLERS.copy()
    with pytest.raises(ArgumentError, match="'mpc' is a built-in walk controller"):
        register_walk_controller("mpc", lambda *a, **k: None)
    with pytest.raises(ArgumentError, match="name: a planner needs a non-empty name"):
        register_planner("", None)  # type: ignore[arg-type]
    with pytest.raises(ArgumentError, match="entry is None"):
        register_planner("mine", None)  # type: ignore[arg-type]
    assert roles.WALK_CONTROLLERS.names() == before.names()
    with roles.WALK_CONTROLLERS.registered("mpc", "morphomove.control.open_loop:x"):
        assert roles.WALK_CONTROLLERS.describe("mpc")  # a test may stand in for a built-in
    assert roles.WALK_CONTROLLERS.entries() == before.entries()


def test_batch_entry_points_refuse_counts_out_of_bounds():
    """``paper_table(seeds=0)`` raised ``StatisticsError`` after it ran nothing;
    ``open_backend("local", jobs=0)`` was accepted."""
    from morphomove.batch.backends import open_backend
    from morphomove.errors import ScenarioError

    with pytest.raises(ScenarioError, match="seeds: must be an integer from 1 to 10,000"):
        morphomove.paper_table(seeds=0)
    with pytest.raises(ScenarioError, match="jobs: must be an integer from 1 to 1,024"):
        open_backend("local", jobs=0)
