"""The shared registry: lazy ``"module:attribute"`` entries, names, the error naming the key."""

from __future__ import annotations

import subprocess
import sys

import pytest

from morphomove.errors import ScenarioError
from morphomove.registry import Registry


def test_a_lazy_entry_is_imported_on_first_use_and_then_kept():
    reg: Registry[object] = Registry("thing", "thing", {"join": "os.path:join"})
    assert reg.names() == ["join"] and "join" in reg
    import os.path

    assert reg.find("join") is os.path.join
    assert reg.find("join") is os.path.join  # resolved once, then kept


def test_an_unknown_name_is_an_error_on_the_key_listing_the_names():
    reg: Registry[int] = Registry("weight", "controller.weight", {"b": 2, "a": 1})
    assert reg.find("c") is None
    with pytest.raises(ScenarioError) as info:
        reg.get("c")
    assert info.value.key == "controller.weight"
    assert str(info.value) == "controller.weight: unknown weight 'c': known are a, b"
    with pytest.raises(ScenarioError) as other:
        reg.get("c", "--weight")
    assert other.value.key == "--weight"


def test_names_are_sorted_unless_ordered_and_a_copy_is_independent():
    reg: Registry[int] = Registry("n", None, {"z": 1, "a": 2}, ordered=True)
    assert reg.names() == ["z", "a"]
    assert Registry("n", None, {"z": 1, "a": 2}).names() == ["a", "z"]
    copy = reg.copy()
    copy.register("m", 3)
    assert "m" in copy and "m" not in reg and copy.names() == ["z", "a", "m"]


def test_a_lazy_entry_must_name_its_attribute():
    with pytest.raises(ValueError, match="module:attribute"):
        Registry("n", None).register("x", "os.path")


def test_listing_and_building_a_walk_controller_imports_no_flight_controller():
    """The walk controllers and the flight controllers' names come without the flight package:
    a walk batch's processes never load it."""
    code = (
        "import sys\n"
        "from morphomove.control.base import flight_controller_names, make_walk_controller\n"
        "from morphomove.control.mpc import MPCConfig\n"
        "from morphomove.robot import DEFAULT_PARAMS\n"
        "assert flight_controller_names() == ['cascaded', 'mpc']\n"
        "make_walk_controller('mpc', DEFAULT_PARAMS, MPCConfig())\n"
        "make_walk_controller('open-loop', DEFAULT_PARAMS, MPCConfig())\n"
        "print(sorted(m for m in sys.modules if m.startswith('morphomove.control.flight')))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_check_names_an_unknown_entry_without_importing_a_known_one():
    reg: Registry[object] = Registry("thing", "thing", {"lazy": "no_such_module_here:attr"})
    reg.check("lazy")  # known: nothing imported (the module does not even exist)
    with pytest.raises(ScenarioError, match="unknown thing 'other': known are lazy"):
        reg.check("other")


def test_a_near_miss_is_suggested_and_a_far_one_is_not():
    reg: Registry[int] = Registry(
        "flight planner",
        "planner.flight",
        {"astar": 1, "rrt-connect": 2, "bitstar": 3},
        index=False,
    )
    with pytest.raises(ScenarioError) as near:
        reg.get("rrt")
    assert str(near.value) == (
        "planner.flight: unknown flight planner 'rrt': known are astar, bitstar, rrt-connect; "
        "did you mean 'rrt-connect'?"
    )
    with pytest.raises(ScenarioError) as typo:
        reg.get("bitstr")
    assert str(typo.value).endswith("did you mean 'bitstar'?")
    with pytest.raises(ScenarioError) as far:
        reg.get("zzz")
    assert "did you mean" not in str(far.value)


def test_descriptions_and_sources_are_listed_without_importing():
    reg: Registry[object] = Registry(
        "gadget",
        None,
        {"lazy": "no_such_module_here:attr"},
        descriptions={"lazy": "a lazy one,\n  on two lines"},
        index=False,
    )
    reg.register("eager", len, "the builtin len")
    (eager, lazy) = reg.entries()
    assert (eager.name, eager.description, eager.source) == (
        "eager",
        "the builtin len",
        "builtins:len",
    )
    assert (lazy.description, lazy.source) == (
        "a lazy one, on two lines",
        "no_such_module_here:attr",
    )
    assert reg.describe("lazy") == "a lazy one, on two lines" and reg.describe("x") == ""


def test_every_registry_is_in_the_index_but_a_copy_is_not():
    from morphomove.registry import registries

    reg: Registry[int] = Registry("indexed thing for a test", None, {"a": 1})
    assert registries()["indexed thing for a test"] is reg
    reg.copy()
    assert registries()["indexed thing for a test"] is reg


def test_an_empty_name_is_refused():
    with pytest.raises(ValueError, match="non-empty name"):
        Registry("n", None, index=False).register("", 1)
