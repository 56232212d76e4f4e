"""A recording of the MuJoCo twin: every link in /tf at every sampled tick (>= 100 Hz), the tf
tree complete, the link poses the simulator's, joints and rotors, the bag's time range the
mission's simulated time. Slow: a short walk-fly-walk mission on the twin."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from morphomove.record import topics as tp
from morphomove.record.rotations import quat_mul, quat_rotate
from morphomove.robot import LIMB_NAMES

from .conftest import read_mcap, read_rosbags

pytestmark = pytest.mark.slow

HOP = """\
name: hop
description: a short walk, a hop over a low wall, a short walk
world:
  size_m: [4.0, 2.0, 2.0]
  resolution_m: 0.05
  obstacles:
    - box: {min: [1.6, 0.0, 0.0], max: [1.7, 2.0, 0.3]}
start: [0.6, 1.0, 0.0]
goal: [2.8, 1.0, 0.0]
planner:
  inflation_m: 0.0
"""

LINKS = {"base"} | {
    f"{limb}_{part}" for limb in LIMB_NAMES for part in ("shoulder", "femur", "tibia")
}


@pytest.fixture(scope="module")
def hop(tmp_path_factory):
    from morphomove.cli import main

    folder = tmp_path_factory.mktemp("twin")
    (folder / "hop.yaml").write_text(HOP)
    bag, js = folder / "hop", folder / "hop.json"
    code = main(
        [
            "mission",
            str(folder / "hop.yaml"),
            "--sim",
            "twin",
            "--record",
            str(bag),
            "--json",
            str(js),
        ]
    )
    import json

    doc = json.loads(js.read_text())
    return code, bag, doc, read_rosbags(bag)


def test_twin_bag_has_every_topic_at_the_tick_rate(hop):
    code, bag, doc, (msgs, types, _) = hop
    assert code == 0, doc["message"]
    assert set(types) == {t.name for t in tp.TOPICS}
    counts, _, mspan = read_mcap(bag)
    traj = np.array(doc["trajectory"])
    t_tf = np.array([t for t, _ in msgs["/tf"]]) / 1e9
    assert len(t_tf) / (t_tf[-1] - t_tf[0]) >= 100.0  # Hz
    assert counts["/joint_states"] == counts["/rotor_thrust"] == counts["/tf"]
    assert mspan[0] <= round(traj[0, 0] * 1e9) and mspan[1] >= round(traj[-1, 0] * 1e9)
    assert mspan[1] - round(traj[-1, 0] * 1e9) < 10_000_000  # ends with the mission (< 10 ms)
    modes = [m.data for _, m in msgs["/mode"]]
    assert "take-off" in modes and "fly" in modes and "landing" in modes


def test_tf_tree_is_complete_for_every_sample(hop):
    _, _, _, (msgs, _, _) = hop
    static = {(t.header.frame_id, t.child_frame_id) for t in msgs["/tf_static"][0][1].transforms}
    for t, msg in msgs["/tf"]:
        edges = {(tr.header.frame_id, tr.child_frame_id) for tr in msg.transforms}
        assert {c for _, c in edges} == LINKS
        assert all(
            tr.header.stamp.sec * 10**9 + tr.header.stamp.nanosec == t for tr in msg.transforms
        )
        parents = {c: p for p, c in edges | static}
        for frame in [*LINKS, *(f"{limb}_foot" for limb in LIMB_NAMES)]:
            hops = 0
            while frame != tp.WORLD_FRAME:  # every frame reaches the world
                frame = parents[frame]
                hops += 1
                assert hops < 10


def _world_pose(msg, static, frame):
    """(position, quaternion w x y z) of ``frame`` in the world from one /tf and the static."""
    edges = {tr.child_frame_id: tr for tr in [*msg.transforms, *static]}
    chain = []
    while frame != tp.WORLD_FRAME:
        chain.append(edges[frame])
        frame = edges[frame].header.frame_id
    p, q = np.zeros(3), np.array([1.0, 0, 0, 0])
    for tr in reversed(chain):
        v, r = tr.transform.translation, tr.transform.rotation
        p = p + quat_rotate(q, np.array([v.x, v.y, v.z]))
        q = quat_mul(q, np.array([r.w, r.x, r.y, r.z]))
    return p, q


def test_link_poses_are_the_simulators_and_urdf_agrees(hop):
    """The last /tf and /joint_states: the URDF posed by the joint angles puts every link where
    the twin's forward kinematics (from its body poses) do."""
    _, _, _, (msgs, _, _) = hop
    static = msgs["/tf_static"][0][1].transforms
    _, tf = msgs["/tf"][len(msgs["/tf"]) // 2]
    _, js = msgs["/joint_states"][len(msgs["/joint_states"]) // 2]
    urdf = mujoco.MjModel.from_xml_string(msgs["/robot_description"][0][1].data)
    d = mujoco.MjData(urdf)
    for name, angle in zip(js.name, js.position, strict=True):
        d.qpos[urdf.joint(name).qposadr[0]] = angle
    mujoco.mj_kinematics(urdf, d)
    base_p, base_q = _world_pose(tf, static, "base")
    for b in range(1, urdf.nbody):
        name = urdf.body(b).name
        p, q = _world_pose(tf, static, name)
        want = base_p + quat_rotate(base_q, d.xpos[b])
        np.testing.assert_allclose(p, want, atol=1e-9)
        qw = quat_mul(base_q, d.xquat[b])
        assert abs(float(np.dot(q, qw))) == pytest.approx(1.0, abs=1e-9)


def test_rotors_carry_the_weight_in_flight(hop):
    _, _, _, (msgs, _, _) = hop
    total = np.array([m.data.sum() for _, m in msgs["/rotor_thrust"]])
    assert total.max() > 10.4 * 9.81 * 0.9  # near hover or above: flying happened
    assert total.min() == pytest.approx(0.0)  # walking: rotors off


def test_estimate_is_recorded_beside_the_truth(hop):
    """/estimate is the robot's own (motion-capture) estimate at every tf sample: close to the
    true base pose of /tf but not equal to it (the sensor's noise and latency)."""
    _, _, _, (msgs, types, _) = hop
    est, tf = msgs["/estimate"], msgs["/tf"]
    assert types["/estimate"] == "geometry_msgs/msg/PoseStamped"
    assert len(est) == len(tf) and [t for t, _ in est] == [t for t, _ in tf]
    static = {t.child_frame_id: t for _, m in msgs["/tf_static"] for t in m.transforms}
    lift = static["plan"].transform.translation.z  # the plan frame: world + standing height
    gaps = []
    for (_, e), (_, f) in zip(est, tf, strict=True):
        assert e.header.frame_id == "plan"
        base = next(t for t in f.transforms if t.child_frame_id == "base")
        p, q = e.pose.position, base.transform.translation
        gaps.append(np.hypot(p.x - q.x, p.y - q.y))
        assert abs((p.z + lift) - q.z) < 0.05
    gaps_m = np.array(gaps)
    assert gaps_m.max() < 0.05  # motion capture: millimetres, centimetres in fast flight
    assert gaps_m.mean() > 1e-5  # not the truth copied
