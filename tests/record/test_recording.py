"""A recorded mission reads back with both the rosbags and the mcap readers: the topics, their
types and counts, the simulated time range, the executed path equal to the JSON trajectory,
the tf tree, the URDF, the mode and the obstacles (kinematic plant: quick)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from morphomove.mission.metrics import cross_track_errors
from morphomove.record import topics as tp
from morphomove.record.paths import EXECUTED_PATH_PERIOD_S
from morphomove.record.timeline import pose_modes

from .conftest import read_mcap, read_rosbags, record_run


@pytest.fixture(scope="module")
def barrier(tmp_path_factory):
    out = tmp_path_factory.mktemp("bags") / "barrier"
    result, rec = record_run("paper-barrier", "kinematic", out)
    return out, result, rec, read_rosbags(out)


def _stamp(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def test_the_bag_is_a_rosbag2_with_mcap_storage_and_zstd(barrier):
    out, *_ = barrier
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    assert meta["relative_file_paths"] == [f"{out.name}.mcap"]
    from mcap.reader import make_reader

    with open(out / f"{out.name}.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.chunk_indexes and {c.compression for c in summary.chunk_indexes} == {"zstd"}
    qos = {
        t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
        for t in meta["topics_with_message_count"]
    }
    assert "durability: 1" in qos["/robot_description"]  # transient local: latched
    assert "durability: 2" in qos["/tf"]  # volatile


def test_both_readers_agree_on_topics_types_counts_and_time(barrier):
    out, result, _, (msgs, types, span) = barrier
    counts, schemas, mspan = read_mcap(out)
    assert {t: len(v) for t, v in msgs.items()} == counts
    assert types == schemas
    want = {t.name: t.msgtype for t in tp.TOPICS if not t.twin_only}
    assert types == want  # kinematic plant: no joints, no rotors
    t0, t1 = result.poses[0].t_s, result.poses[-1].t_s
    assert (span[0], span[1] - 1) == mspan  # the rosbags reader's end time is exclusive
    assert mspan == (round(t0 * 1e9), round(t1 * 1e9))  # simulated time
    n = len(result.poses)
    assert counts["/tf"] == n  # world -> base at every pose
    assert counts["/robot_description"] == counts["/tf_static"] == 1
    assert counts["/planned_path"] == len(result.plans) == 1
    walk_poses = sum(s.last_pose - s.first_pose for s in result.segments if s.mode == "walk")
    assert counts["/tracking_error"] == walk_poses
    assert counts["/mission/events"] == len(result.events)
    duration = t1 - t0
    assert counts["/executed_path"] >= duration / EXECUTED_PATH_PERIOD_S


def test_executed_path_is_the_json_trajectory(barrier):
    _, result, _, (msgs, _, _) = barrier
    traj = np.array(result.to_json()["trajectory"])
    _, last = msgs["/executed_path"][-1]
    assert last.header.frame_id == tp.PLAN_FRAME
    got = np.array(
        [
            [
                _stamp(p) / 1e9,
                p.pose.position.x,
                p.pose.position.y,
                p.pose.position.z,
                2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w),
            ]
            for p in last.poses
        ]
    )
    assert got.shape == traj.shape
    np.testing.assert_allclose(got[:, :4], traj[:, :4], atol=1e-9)
    np.testing.assert_allclose(np.angle(np.exp(1j * (got[:, 4] - traj[:, 4]))), 0, atol=1e-9)
    first_t, first = msgs["/executed_path"][0]
    assert len(first.poses) == 1 and _stamp(first) == first_t
    sizes = [len(m.poses) for _, m in msgs["/executed_path"]]
    assert sizes == sorted(sizes)  # the path so far, growing


def test_tf_places_the_base_on_every_pose_above_the_plan_frame(barrier):
    _, result, _, (msgs, _, _) = barrier
    static = msgs["/tf_static"][0][1].transforms
    frames = {(t.header.frame_id, t.child_frame_id): t.transform for t in static}
    lift = frames[(tp.WORLD_FRAME, tp.PLAN_FRAME)].translation.z
    assert lift == pytest.approx(result.scenario.params.body_height_m + 0.02)
    for limb in ("front_left", "rear_left", "rear_right", "front_right"):
        assert (f"{limb}_tibia", f"{limb}_foot") in frames
    for (t, msg), pose in zip(msgs["/tf"], result.poses, strict=True):
        (tr,) = msg.transforms
        assert (tr.header.frame_id, tr.child_frame_id) == (tp.WORLD_FRAME, "base")
        assert _stamp(tr) == t == round(pose.t_s * 1e9)
        v, q = tr.transform.translation, tr.transform.rotation
        np.testing.assert_allclose([v.x, v.y, v.z - lift], pose.xyz, atol=1e-12)
        assert 2 * math.atan2(q.z, q.w) == pytest.approx(pose.yaw_rad, abs=1e-9)


def test_robot_description_is_the_urdf(barrier):
    _, _, _, (msgs, _, _) = barrier
    import mujoco

    urdf = msgs["/robot_description"][0][1].data
    model = mujoco.MjModel.from_xml_string(urdf)
    assert mujoco.mj_getTotalmass(model) == pytest.approx(10.4)


def test_mode_tracking_error_substeps_and_events(barrier):
    _, result, rec, (msgs, _, _) = barrier
    modes = [m.data for _, m in msgs["/mode"]]
    assert modes[0] == "stand"
    assert [m for m in modes if m != "stand"] == ["walk", "take-off", "fly", "landing", "walk"]
    assert modes == [m for k, m in enumerate(modes) if k == 0 or m != modes[k - 1]]
    every = pose_modes(result)
    assert len(every) == len(result.poses)
    seg = result.segments[0]
    xy = np.array([[p.x_m, p.y_m] for p in result.poses[seg.first_pose + 1 : seg.last_pose + 1]])
    want = cross_track_errors(xy, seg.reference_m)
    got = [m.data for _, m in msgs["/tracking_error"][: len(want)]]
    np.testing.assert_allclose(got, want, atol=1e-15)
    steps = msgs["/mpc/substeps"]
    assert len(steps) == len(rec.substeps.commands) > 0
    np.testing.assert_array_equal(steps[0][1].data, rec.substeps.commands[0][1])
    kinds = [json.loads(m.data)["kind"] for _, m in msgs["/mission/events"]]
    assert kinds == [e.kind.value for e in result.events]


def test_hidden_obstacles_are_marked_apart_and_turn_revealed(tmp_path):
    result, _ = record_run("hidden-wall", "kinematic", tmp_path / "hidden")
    msgs, _, _ = read_rosbags(tmp_path / "hidden")
    arrays = [m for _, m in msgs["/obstacles"]]
    assert len(arrays) == 1 + len(result.replans)
    first = {(m.ns, m.id) for m in arrays[0].markers}
    assert first == {("known", 0), ("hidden", 1), ("hidden", 2)}
    last = {m.ns for m in arrays[-1].markers}
    assert "revealed" in last
    colours = {m.ns: (m.color.r, m.color.g, m.color.b, m.color.a) for m in arrays[-1].markers}
    assert len(set(colours.values())) == len(colours)  # each kind its own colour
    assert len(msgs["/planned_path"]) == len(result.plans) > 1  # every repair's plan
    sightings = [json.loads(m.data) for _, m in msgs["/mission/events"]]
    assert sum(s["kind"] == "sighting" for s in sightings) == len(result.replans)
