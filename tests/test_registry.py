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


def test_an_empty_name_is_refused():
    with pytest.raises(ValueError, match="non-empty name"):
        Registry("n", None).register("", 1)


def test_the_disturbance_profiles_are_the_hardware_levels():
    from morphomove import roles
    from morphomove.sim import hardware as hw

    assert hw.LEVELS == ("none", "default", "rough") == tuple(roles.DISTURBANCES.names())
    profiles = [roles.DISTURBANCES.get(name) for name in hw.LEVELS]
    assert [p.name for p in profiles] == list(hw.LEVELS)
    none, default, rough = profiles
    assert none.tibia_tip_tol_m == 0.0 and none.command_delay_ticks == 0 and not none.wind
    assert default.tibia_tip_tol_m == hw.TIBIA_TIP_TOL_M
    assert default.zero_offset_tol_rad == hw.ZERO_OFFSET_TOL_RAD
    assert default.command_delay_ticks == hw.COMMAND_DELAY_TICKS and not default.wind
    assert rough.tibia_tip_tol_m == hw.TIBIA_TIP_TOL_ROUGH_M
    assert rough.backlash_rad == 2.0 * hw.SERVO_BACKLASH_RAD
    assert rough.foot_friction_range == hw.FOOT_FRICTION_RANGE_ROUGH
    assert rough.command_delay_ticks == hw.COMMAND_DELAY_TICKS_ROUGH and rough.wind


def test_the_servo_model_is_the_datasheet_constants():
    from morphomove import roles
    from morphomove.sim import hardware as hw

    servo = roles.SERVOS.get("xm540-w270")
    assert servo is hw.XM540_W270
    assert servo.stall_torque_nm == hw.SERVO_STALL_TORQUE_NM
    assert servo.encoder_pulse_rad == hw.ENCODER_PULSE_RAD
    assert servo.position_gain_nm_rad(servo.position_p_gain_tuned) == hw.SERVO_TUNED_KP_NM_RAD
    for speed in (0.0, 1.0, 5.0):
        assert servo.torque_limit_nm(speed) == hw.servo_torque_limit_nm(speed)


def test_an_unknown_disturbance_is_the_one_message():
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.registry import make_plant

    with pytest.raises(ScenarioError) as info:
        make_plant("kinematic", DEFAULT_PARAMS, seed=0, disturbance="rugh")
    assert info.value.key == "disturbance"
    assert "unknown disturbance profile 'rugh': known are none, default, rough" in str(info.value)
    assert "did you mean 'rough'?" in str(info.value)


def test_an_exporter_registered_from_outside_is_an_export_model_option(tmp_path, capsys):
    from morphomove import roles
    from morphomove.cli import main

    def export_names(params, boxes, world_size_m):
        return f"boxes {len(boxes)} world {list(world_size_m)}\n"

    out = tmp_path / "model.txt"
    with roles.EXPORTERS.registered("names", export_names, "the box count and world size"):
        assert main(["export-model", "paper-barrier", "--names", str(out)]) == 0
    assert out.read_text().startswith("boxes 1 world [8.0, 4.0, 3.0]")
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    assert main(["export-model", "paper-barrier"]) == 2
    assert "give at least one output: --urdf, --mjcf" in capsys.readouterr().err


def test_the_built_in_exporters_and_recorder_resolve():
    from morphomove import roles
    from morphomove.record.exporters import export_mjcf, export_urdf
    from morphomove.record.recorder import MissionRecorder

    assert roles.EXPORTERS.get("urdf") is export_urdf
    assert roles.EXPORTERS.get("mjcf") is export_mjcf
    recorder = roles.RECORDERS.get("rosbag2-mcap")
    assert recorder.name == "rosbag2-mcap" and recorder.storage == "mcap"
    assert isinstance(recorder.open(), MissionRecorder)


def test_every_lazy_built_in_of_the_catalog_layer_resolves():
    from morphomove import roles

    for registry in (roles.QP_SOLVERS, roles.DISTURBANCES, roles.SERVOS, roles.PLANTS):
        for name in registry.names():
            assert registry.get(name) is not None, (registry.role, name)
    assert roles.QP_SOLVERS.get("daqp").plugin == "daqp"


def test_registered_adds_a_name_for_a_block_and_restores_the_registry():
    reg: Registry[int] = Registry("gizmo", "gizmo", {"a": 1}, descriptions={"a": "one"})
    with reg.registered("b", 2, "two"):
        assert reg.names() == ["a", "b"] and reg.get("b") == 2
        assert reg.describe("b") == "two"
    assert reg.names() == ["a"]
    with reg.registered("a", 10, "ten"):  # replaces, then puts the earlier entry back
        assert reg.get("a") == 10
    assert reg.get("a") == 1 and reg.describe("a") == "one"
    with pytest.raises(RuntimeError), reg.registered("c", 3):
        raise RuntimeError("the block fails")
    assert "c" not in reg


def test_unregister_forgets_a_name():
    reg: Registry[int] = Registry("gizmo", "gizmo", {"a": 1, "b": 2})
    reg.unregister("b")
    reg.unregister("never-there")  # no error
    assert reg.names() == ["a"]
    assert [e.name for e in reg.entries()] == ["a"]
