"""The sampler's link frames: MuJoCo's kinematics, for every sample at once."""

from __future__ import annotations

import numpy as np
import pytest


def test_link_frames_are_mujocos_kinematics_in_the_parent() -> None:
    mujoco = pytest.importorskip("mujoco")
    from morphomove.record.rotations import quat_conj, quat_mul, quat_rotate
    from morphomove.record.sampler import local_frames
    from morphomove.robot import DEFAULT_PARAMS
    from morphomove.sim.twin.model import build_model

    model = build_model(DEFAULT_PARAMS)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(5)
    qpos = np.tile(model.qpos0, (6, 1)) + rng.normal(0.0, 0.4, (6, model.nq))
    qpos[:, :3] += rng.uniform(-2.0, 2.0, (6, 3))
    bodies = np.arange(1, model.nbody)  # everything below the world
    got = local_frames(model, bodies, qpos)
    for i, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for k, b in enumerate(bodies):
            p = int(model.body_parentid[b])
            qp = data.xquat[p]
            want_pos = quat_rotate(quat_conj(qp), data.xpos[b] - data.xpos[p])
            want_quat = quat_mul(quat_conj(qp), data.xquat[b])
            np.testing.assert_allclose(got[i, k, :3], want_pos, atol=1e-9)
            # the same rotation: q and -q
            assert abs(abs(float(np.dot(got[i, k, 3:], want_quat))) - 1.0) < 1e-9
