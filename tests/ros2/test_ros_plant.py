"""The live-robot plant: its gait cycles, its flight setpoints and state parsing (pure), and
one reset and gait cycle against a scripted robot on a live graph."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from morphomove.control.commands import WalkCommand
from morphomove.robot import DEFAULT_PARAMS
from morphomove.ros2.flight_link import fence_json, parse_state_info, setpoint_track
from morphomove.ros2.gait_cycles import GaitCycles
from morphomove.ros2.joints import unpack_theta
from morphomove.ros2.ros_plant import robot_topics

FAKE_ROBOT = Path(__file__).with_name("fake_robot.py")


# ------------------------------------------------------------------ gait cycles
def test_a_walk_of_cycles_is_continuous_and_ends_standing() -> None:
    cycles = GaitCycles(DEFAULT_PARAMS)
    first = cycles.cycle(WalkCommand(np.array([0.1, 0.1]), 0, final=False))
    assert first is not None and cycles.walking
    second = cycles.cycle(WalkCommand(np.array([0.1, 0.1]), 0, final=False))
    assert second is not None
    # the second cycle starts where the first left the legs (no jump between cycles)
    jump = np.abs(second.samples_deg[0].astype(int) - first.samples_deg[-1].astype(int))
    assert jump.max() <= 2
    last = cycles.cycle(WalkCommand(np.zeros(0), final=True))
    assert last is not None and not cycles.walking
    standing = GaitCycles(DEFAULT_PARAMS).cycle(WalkCommand(np.array([0.0]), 0, final=True))
    assert standing is not None
    assert np.array_equal(last.samples_deg[-1], standing.samples_deg[-1])


def test_a_cycle_packs_as_the_executor_reads_it() -> None:
    cycle = GaitCycles(DEFAULT_PARAMS).cycle(WalkCommand(np.array([0.12, 0.12]), 0))
    assert cycle is not None
    assert cycle.theta.size == 8 * cycle.size
    back = unpack_theta(cycle.theta)
    assert np.array_equal(back[..., 1:], cycle.samples_deg[..., 1:])
    assert np.all(cycle.samples_deg[..., 0] == 0)  # the executor holds the hip yaw at 0
    assert cycle.duration_s == pytest.approx(cycle.size * 0.01)


def test_nothing_to_play_from_standing_and_a_turn_is_refused() -> None:
    cycles = GaitCycles(DEFAULT_PARAMS)
    assert cycles.cycle(WalkCommand(np.zeros(0), final=True)) is None
    with pytest.raises(ValueError, match="turn in place"):
        cycles.cycle(WalkCommand(np.zeros(0), turn_rad=0.1))


def test_a_command_on_the_other_pair_stands_up_first_in_the_same_cycle() -> None:
    a = GaitCycles(DEFAULT_PARAMS)
    a.cycle(WalkCommand(np.array([0.1]), 0, final=False))
    assert a.state is not None
    due = a.state.next_pair
    other = a.cycle(WalkCommand(np.array([0.1]), 1 - due, final=True))
    b = GaitCycles(DEFAULT_PARAMS)
    b.cycle(WalkCommand(np.array([0.1]), 0, final=False))
    same = b.cycle(WalkCommand(np.array([0.1]), due, final=True))
    assert other is not None and same is not None
    assert other.size > same.size


# ------------------------------------------------------------------ flight link
def test_setpoints_respect_the_speed_and_end_at_the_path_end() -> None:
    path = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.5], [2.0, 0.0, 0.5], [2.0, 0.0, 0.0]])
    track = setpoint_track(path, [0.05, 0.0, 0.3], speed_m_s=0.4, rate_hz=20.0)
    steps = np.linalg.norm(np.diff(np.vstack([[0.05, 0.0, 0.3], track]), axis=0), axis=1)
    assert steps.max() <= 0.4 / 20.0 + 1e-9
    assert np.allclose(track[-1], path[-1])
    with pytest.raises(ValueError, match="positive"):
        setpoint_track(path, path[0], speed_m_s=0.0)


def test_state_info_json_bare_words_and_garbage() -> None:
    s = parse_state_info(json.dumps({"state": "Hover", "armed": True, "mode": "guided"}))
    assert s.state == "hover" and s.is_armed and s.airborne and s.mode == "GUIDED"
    refused = parse_state_info(json.dumps({"armed": False, "refusal": "pose older than 0.5 s"}))
    assert refused.refusal == "pose older than 0.5 s" and not refused.is_armed
    assert parse_state_info("land done").landed
    assert parse_state_info("arm done").is_armed and not parse_state_info("arm done").airborne
    junk = parse_state_info("{not json")
    assert junk.state == "{not json" and junk.armed is None


def test_the_fence_is_the_world_box_as_the_flight_node_reads_it() -> None:
    """The mission sent keys the flight node does not read (it dropped the message)."""
    from morphomove.ros2.fence import Fence

    fence = Fence.from_json(fence_json((8.0, 4.0, 3.0)))
    assert tuple(fence.high) == (8.0, 4.0, 3.0) and tuple(fence.low)[:2] == (0.0, 0.0)
    assert json.loads(fence_json((8.0, 4.0, 3.0)))["margin"] == 0.2


def test_the_topics_a_mission_waits_for() -> None:
    walk_in, walk_out = robot_topics(flight=False, external=False)
    assert "/vicon/morphogear" in walk_in and "/theta_angles" in walk_out
    assert "/state_info" not in walk_in
    fly_in, fly_out = robot_topics(flight=True, external=True)
    assert "/state_info" in fly_in and "/arm_unity" in fly_out and "/corner_points" in fly_out


# ------------------------------------------------------------------ live
@pytest.fixture
def fake_robot(ros_domain: int) -> Iterator[subprocess.Popen[str]]:
    proc = subprocess.Popen(
        [sys.executable, str(FAKE_ROBOT), "--time-scale", "0.2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    yield proc
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def test_reset_and_one_cycle_on_a_live_graph(fake_robot: subprocess.Popen[str]) -> None:
    from morphomove.ros2.graph import ros_session
    from morphomove.ros2.mission_node import MissionNode
    from morphomove.ros2.ros_plant import RosPlant

    with ros_session() as context:
        node = MissionNode(context)
        try:
            plant = RosPlant(node, DEFAULT_PARAMS, (8.0, 4.0, 3.0))
            caps = plant.capabilities
            assert caps.name == "ros2" and caps.realtime and not caps.flight
            start = plant.reset(np.array([1.0, 2.0, 0.0]))
            assert start.t_s == 0.0 and abs(start.z_m) < 1e-9
            assert abs(start.x_m - 1.0) < 1e-9
            poses = plant.walk(WalkCommand(np.array([0.1, 0.1]), 0, final=True))
            assert len(node.requests) == 1
            assert len(poses) > 2 and poses[-1].t_s > 0
            assert poses[-1].x_m > start.x_m + 0.05  # the scripted robot moved along +x
            assert plant.truth() == plant.observe()
            assert "no ground truth" in plant.configuration()["truth"]
        finally:
            node.close()


def test_a_flight_through_the_flight_node_topics(fake_robot: subprocess.Popen[str]) -> None:
    from morphomove.control.commands import FlyCommand
    from morphomove.ros2.graph import ros_session
    from morphomove.ros2.mission_node import MissionNode
    from morphomove.ros2.ros_plant import RosPlant

    with ros_session() as context:
        node = MissionNode(context)
        try:
            plant = RosPlant(node, DEFAULT_PARAMS, (8.0, 4.0, 3.0))
            plant.reset(np.array([1.0, 2.0, 0.0]))
            path = np.array([[1.0, 2.0, 0.0], [1.0, 2.0, 0.3], [1.4, 2.0, 0.3], [1.4, 2.0, 0.0]])
            poses = plant.fly(FlyCommand(path, land=True))
            assert max(p.z_m for p in poses) > 0.25  # it flew
            end = poses[-1]
            assert abs(end.x_m - 1.4) < 0.12 and end.z_m < 0.05  # and landed at the end
            assert node.flight.landed and not plant.flying
        finally:
            node.close()


def test_the_flight_nodes_status_is_read_from_its_own_keys() -> None:
    """The mission read keys the twin's flight node does not send (it confirmed a take-off
    before the node's pending operation was over, and armed before its fence was applied)."""
    from morphomove.ros2.flight_link import parse_state_info

    climbing = parse_state_info(
        json.dumps(
            {
                "armed": True,
                "mode": "GUIDED",
                "grounded": False,
                "operation": "takeoff",
                "flight": "flying",
                "last_event": {"command": "bounds", "result": "rejected", "detail": "busy"},
            }
        )
    )
    assert climbing.flying and not climbing.took_off and climbing.operation == "takeoff"
    assert climbing.has_events and climbing.event == "bounds"
    assert climbing.refusal == "bounds: busy"
    word = parse_state_info("takeoff done")  # the authors' older node: a bare state word
    assert word.airborne and not word.has_events
