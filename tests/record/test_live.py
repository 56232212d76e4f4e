"""The live view on loopback: a WebSocket client connects, sees the recording's topics
advertised with their ROS 2 schemas, subscribes and receives CDR messages that decode to the
twin's state (a twin plant standing up drives the frame hook)."""

from __future__ import annotations

import json
import struct
import time

import numpy as np
import pytest

pytest.importorskip("foxglove", reason="the 'live' extra (foxglove-sdk) is not installed")
ws_client = pytest.importorskip("websockets.sync.client", reason="websockets is not installed")

from morphomove.record import topics as tp  # noqa: E402
from morphomove.record.cdr_messages import typestore  # noqa: E402
from morphomove.record.live import LIVE_HOST, LIVE_TOPICS, LiveView  # noqa: E402

RECEIVE_TIMEOUT_S = 20.0
"""Longest wait for the expected messages (loopback; bounded)."""


def _advertised(conn, wanted: set[str]) -> dict[str, dict]:
    channels: dict[str, dict] = {}
    deadline = time.monotonic() + RECEIVE_TIMEOUT_S
    while not wanted <= set(channels) and time.monotonic() < deadline:
        msg = conn.recv(timeout=RECEIVE_TIMEOUT_S)
        if isinstance(msg, str):
            doc = json.loads(msg)
            if doc.get("op") == "advertise":
                channels.update({c["topic"]: c for c in doc["channels"]})
    return channels


def test_a_client_on_loopback_receives_the_twins_topics():
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.twin.plant import TwinPlant

    plant = TwinPlant(DEFAULT_PARAMS, [((2.0, 0.0, 0.0), (2.2, 4.0, 1.0))], seed=0)
    live = LiveView(port=0, boxes=(((2.0, 0.0, 0.0), (2.2, 4.0, 1.0)),))
    try:
        assert live.port > 0
        url = f"ws://{LIVE_HOST}:{live.port}"
        with ws_client.connect(url, subprotocols=["foxglove.sdk.v1"], open_timeout=10) as conn:
            channels = _advertised(conn, {t.name for t in LIVE_TOPICS})
            assert {t.name for t in LIVE_TOPICS} <= set(channels)
            for topic in LIVE_TOPICS:
                ch = channels[topic.name]
                assert ch["schemaName"] == topic.msgtype and ch["encoding"] == "cdr"
                assert ch["schemaEncoding"] == "ros2msg"
            by_id = {}
            subs = []
            for k, topic in enumerate(LIVE_TOPICS):
                by_id[k + 1] = topic
                subs.append({"id": k + 1, "channelId": channels[topic.name]["id"]})
            conn.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            time.sleep(0.5)  # the subscription reaches the server before anything is logged
            live.attach(plant)  # the scene now (latched), the links from the frame hook on
            plant.reset(np.array([1.0, 2.0, 0.0]))  # 0.6 s of settling: 150 ticks
            got: dict[str, list] = {}
            deadline = time.monotonic() + RECEIVE_TIMEOUT_S
            want = {
                tp.TF.name,
                tp.JOINT_STATES.name,
                tp.ROBOT_DESCRIPTION.name,
                tp.ROTOR_THRUST.name,
                tp.OBSTACLES.name,
            }
            while not want <= set(got) and time.monotonic() < deadline:
                msg = conn.recv(timeout=RECEIVE_TIMEOUT_S)
                if isinstance(msg, bytes) and msg[0] == 1:
                    sub_id, log_time = struct.unpack_from("<IQ", msg, 1)
                    topic = by_id[sub_id]
                    decoded = typestore().deserialize_cdr(msg[13:], topic.msgtype)
                    got.setdefault(topic.name, []).append((log_time, decoded))
    finally:
        live.close()
    assert want <= set(got), sorted(got)
    t_last, tf = got[tp.TF.name][-1]
    assert {t.child_frame_id for t in tf.transforms} >= {"base", "front_left_tibia"}
    base = next(t for t in tf.transforms if t.child_frame_id == "base")
    assert base.transform.translation.x == pytest.approx(1.0, abs=0.01)  # where it stands
    assert 0 < t_last <= round(0.6 * 1e9) + 4_000_000  # simulated time of the settle
    _, js = got[tp.JOINT_STATES.name][-1]
    assert len(js.name) == 12 and np.all(np.isfinite(js.position))
    assert "<robot" in got[tp.ROBOT_DESCRIPTION.name][0][1].data
    assert got[tp.OBSTACLES.name][0][1].markers[0].ns == "known"


def test_live_flags_on_the_kinematic_plant_exit_2(capsys):
    from morphomove.cli import main

    assert main(["mission", "--sim", "kinematic", "--live"]) == 2
    assert "--live" in capsys.readouterr().err


def test_a_taken_port_exits_2_before_the_run(capsys):
    import socket

    from morphomove.cli import main

    with socket.socket() as taken:
        taken.bind((LIVE_HOST, 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["mission", "--sim", "twin", "--live", "--live-port", str(port)]) == 2
    err = capsys.readouterr().err
    assert "--live-port" in err and str(port) in err
