import json

import pytest

from morphomove import roles
from morphomove.cli import main
from morphomove.cli.list import SCHEMA_VERSION, catalog, find_role


def test_list_prints_every_role_and_name(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for registry in roles.ROLES:
        assert f"{registry.role} (" in out or f"{registry.role}:" in out
        for entry in registry.entries():
            assert entry.name in out
    assert "rrt-connect" in out
    assert roles.FLIGHT_PLANNERS.describe("astar") in out


@pytest.mark.parametrize(
    "spelling",
    ["flight planner", "flight-planner", "flight_planners", "Flight-Planners", "planner.flight"],
)
def test_a_role_is_named_with_spaces_dashes_or_in_the_plural(spelling):
    assert find_role(spelling) is roles.FLIGHT_PLANNERS


def test_list_one_role(capsys):
    assert main(["list", "walk-controller"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "walk controller (controller):"
    assert "open-loop" in out
    assert "rrt-connect" not in out


def test_an_unknown_role_is_exit_2_with_the_one_message(capsys):
    assert main(["list", "flight-planer"]) == 2
    err = capsys.readouterr().err
    assert "unknown role 'flight-planer': known are planner, flight-planner" in err
    assert "did you mean 'flight-planner'?" in err


def test_list_json_to_stdout(capsys):
    assert main(["list", "sensors", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["schema_version"] == SCHEMA_VERSION
    assert list(payload["roles"]) == ["sensor"]
    names = [e["name"] for e in payload["roles"]["sensor"]]
    assert names == roles.SENSORS.names()
    assert set(payload["roles"]["sensor"][0]) == {"name", "description", "source"}
    assert payload["roles"]["sensor"][0]["source"] == "morphomove.sim.sensors:IdealSensor"


def test_list_json_to_a_file(tmp_path, capsys):
    out = tmp_path / "roles.json"
    assert main(["list", "--json", str(out)]) == 0
    assert capsys.readouterr().out == ""
    payload = json.loads(out.read_text())
    assert list(payload["roles"]) == [r.role for r in roles.ROLES]
    assert payload["roles"] == catalog()


def test_a_name_registered_later_is_listed(monkeypatch, capsys):
    sensors = roles.SENSORS.copy()  # registered into a copy, put in place for this test only
    sensors.register("laser", "tests.nowhere:Laser", "a laser tracker")
    swapped = tuple(sensors if r is roles.SENSORS else r for r in roles.ROLES)
    monkeypatch.setattr(roles, "ROLES", swapped)
    assert main(["list", "sensor"]) == 0
    out = capsys.readouterr().out
    assert "laser" in out
    assert "a laser tracker" in out
    assert "laser" not in roles.SENSORS  # nothing was imported or registered for real
