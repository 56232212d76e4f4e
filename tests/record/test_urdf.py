"""The URDF is the twin's compiled model written out: it compiles back in MuJoCo to the same
masses, joint ranges and link poses, and parses as URDF (yourdfpy)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from morphomove.cli import main
from morphomove.record.urdf import (
    export_model,
    matrix_to_rpy,
    quat_to_matrix,
    urdf_from_model,
)
from morphomove.robot import DEFAULT_PARAMS, LIMB_NAMES


@pytest.fixture(scope="module")
def models():
    urdf, mjcf = export_model(DEFAULT_PARAMS)
    return urdf, mujoco.MjModel.from_xml_string(mjcf), mujoco.MjModel.from_xml_string(urdf)


def test_urdf_has_the_twins_mass_and_joint_ranges(models):
    _, twin, back = models
    assert mujoco.mj_getTotalmass(back) == pytest.approx(mujoco.mj_getTotalmass(twin), rel=1e-12)
    hinges = [twin.joint(j).name for j in range(twin.njnt) if twin.jnt_type[j] == 3]
    assert len(hinges) == 12
    for name in hinges:
        np.testing.assert_allclose(back.joint(name).range, twin.joint(name).range, atol=1e-15)
        np.testing.assert_allclose(back.joint(name).axis, twin.joint(name).axis, atol=1e-15)
    for b in range(1, back.nbody):  # each link's mass and principal inertia
        name = back.body(b).name
        if name.endswith("_foot"):
            assert back.body_mass[b] == 0.0  # a frame: the foot's mass is in its tibia
            continue
        t = twin.body(name).id
        assert back.body_mass[b] == pytest.approx(twin.body_mass[t], rel=1e-12)
        np.testing.assert_allclose(
            np.sort(back.body_inertia[b]), np.sort(twin.body_inertia[t]), rtol=1e-9, atol=1e-15
        )


def test_urdf_links_sit_where_the_twins_bodies_do_at_zero_configuration(models):
    _, twin, back = models
    dt, db = mujoco.MjData(twin), mujoco.MjData(back)
    mujoco.mj_forward(twin, dt)
    mujoco.mj_forward(back, db)
    base = twin.body("base").id
    rb, pb = dt.xmat[base].reshape(3, 3), dt.xpos[base]
    compared = 0
    for b in range(1, back.nbody):
        name = back.body(b).name
        if name.endswith("_foot"):  # at the foot geom's centre, in the tibia's orientation
            limb = name[: -len("_foot")]
            g = twin.geom(f"robot_{limb}_foot").id
            want_p = rb.T @ (dt.geom_xpos[g] - pb)
            want_r = rb.T @ dt.xmat[twin.body(f"{limb}_tibia").id].reshape(3, 3)
        else:
            t = twin.body(name).id
            want_p = rb.T @ (dt.xpos[t] - pb)
            want_r = rb.T @ dt.xmat[t].reshape(3, 3)
        np.testing.assert_allclose(db.xpos[b], want_p, atol=1e-12)
        np.testing.assert_allclose(db.xmat[b].reshape(3, 3), want_r, atol=1e-12)
        compared += 1
    assert compared == 1 + 4 * 4  # base, and shoulder, femur, tibia, foot of every limb


def test_urdf_parses_with_yourdfpy(models, tmp_path):
    yourdfpy = pytest.importorskip("yourdfpy")
    path = tmp_path / "robot.urdf"
    path.write_text(models[0])
    robot = yourdfpy.URDF.load(str(path))
    assert robot.base_link == "base"
    assert set(robot.actuated_joint_names) == {
        f"{limb}_theta{k}" for limb in LIMB_NAMES for k in range(3)
    }
    assert {f"{limb}_foot" for limb in LIMB_NAMES} <= set(robot.link_map)
    limit = robot.joint_map["front_left_theta1"].limit
    assert limit.effort == pytest.approx(12.9)  # the servo's stall torque (model.py)
    assert limit.velocity > 0


@pytest.mark.parametrize("rpy", [(0.3, -0.4, 1.2), (0.0, np.pi / 2, 0.7), (0.2, -np.pi / 2, 0.0)])
def test_rpy_round_trip_including_gimbal_lock(rpy):
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    want = rz @ ry @ rx
    r2, p2, y2 = matrix_to_rpy(want)
    cx, sx, cy, sy, cz, sz = np.cos(r2), np.sin(r2), np.cos(p2), np.sin(p2), np.cos(y2), np.sin(y2)
    got = (
        np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    )
    np.testing.assert_allclose(got, want, atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix([1.0, 0.0, 0.0, 0.0]), np.eye(3))


def test_a_body_with_two_joints_is_refused():
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body name="base"><freejoint/><geom size="0.1"/>'
        '<body name="a"><joint type="hinge"/><joint type="hinge" axis="1 0 0"/>'
        '<geom size="0.1"/></body></body></worldbody></mujoco>'
    )
    with pytest.raises(ValueError, match="2 joints"):
        urdf_from_model(model)


def test_export_model_writes_both_files(tmp_path, capsys):
    urdf, mjcf = tmp_path / "robot.urdf", tmp_path / "twin.xml"
    assert main(["export-model", "paper-barrier", "--urdf", str(urdf), "--mjcf", str(mjcf)]) == 0
    twin = mujoco.MjModel.from_xml_string(mjcf.read_text())
    assert twin.geom("obstacle_0").size[0] == pytest.approx(0.15)  # the scenario's wall
    assert mujoco.MjModel.from_xml_string(urdf.read_text()).nbody == 1 + 1 + 4 * 4
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["export-model", "--urdf", "robot.txt"],  # not a .urdf
        ["export-model", "--mjcf", "no/such/folder/twin.xml"],
        ["export-model"],  # nothing to write
        ["export-model", "no-such-scenario", "--urdf", "robot.urdf"],
    ],
)
def test_export_model_bad_input_exits_2(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_the_mujoco_enum_values_kept_as_constants_are_mujocos():
    from morphomove.record import sampler, urdf

    # private on purpose: the modules keep MuJoCo's enum values as their own constants (so as
    # not to import mujoco), and the point of this test is that they still equal MuJoCo's
    assert tuple(
        int(v)
        for v in (
            mujoco.mjtJoint.mjJNT_FREE,
            mujoco.mjtJoint.mjJNT_BALL,
            mujoco.mjtJoint.mjJNT_SLIDE,
            mujoco.mjtJoint.mjJNT_HINGE,
        )
    ) == (urdf._MJ_FREE, urdf._MJ_BALL, urdf._MJ_SLIDE, urdf._MJ_HINGE)
    geoms = (urdf._MJ_PLANE, urdf._MJ_SPHERE, urdf._MJ_CAPSULE, urdf._MJ_CYLINDER, urdf._MJ_BOX)
    assert geoms == tuple(
        int(v)
        for v in (
            mujoco.mjtGeom.mjGEOM_PLANE,
            mujoco.mjtGeom.mjGEOM_SPHERE,
            mujoco.mjtGeom.mjGEOM_CAPSULE,
            mujoco.mjtGeom.mjGEOM_CYLINDER,
            mujoco.mjtGeom.mjGEOM_BOX,
        )
    )
    assert urdf._MJ_TRN_JOINT == sampler._MJ_TRN_JOINT == int(mujoco.mjtTrn.mjTRN_JOINT)
    assert int(mujoco.mjtTrn.mjTRN_SITE) == sampler._MJ_TRN_SITE
    assert (sampler._MJ_FREE, sampler._MJ_HINGE, sampler._MJ_SLIDE) == (
        urdf._MJ_FREE,
        urdf._MJ_HINGE,
        urdf._MJ_SLIDE,
    )
