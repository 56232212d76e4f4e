"""The vehicle mass model of :mod:`morphomove.vehicle`: the chain's geometry, the composite
mass properties (parallel-axis sum) and the matched estimate."""

from __future__ import annotations

import numpy as np
import pytest

from morphomove.robot import DEFAULT_PARAMS
from morphomove.vehicle import MassModel, hip_positions_m, limb_geometry


def _model(link_com_m: float = 0.05) -> MassModel:
    """Point-like links with small isotropic inertia, the limbs stretched out."""
    return MassModel(
        base_mass_kg=2.0,
        base_com_m=np.zeros(3),
        base_inertia_kg_m2=np.diag([0.02, 0.02, 0.04]),
        link_mass_kg=np.full((4, 3), 0.1),
        link_com_m=np.tile([link_com_m, 0.0, 0.0], (4, 3, 1)),
        link_inertia_kg_m2=np.tile(np.eye(3) * 1e-4, (4, 3, 1, 1)),
        standing_rad=np.zeros((4, 3)),
        gravity_m_s2=9.81,
        **limb_geometry(DEFAULT_PARAMS),
    )


def test_hips_sit_on_the_hip_circle_at_the_limb_azimuths() -> None:
    hips = hip_positions_m(DEFAULT_PARAMS)
    assert hips.shape == (4, 3)
    np.testing.assert_allclose(np.hypot(hips[:, 0], hips[:, 1]), DEFAULT_PARAMS.hip_radius_m)
    np.testing.assert_allclose(
        np.arctan2(hips[:, 1], hips[:, 0]),
        np.arctan2(
            np.sin(DEFAULT_PARAMS.limb_azimuth_rad), np.cos(DEFAULT_PARAMS.limb_azimuth_rad)
        ),
    )


def test_composite_of_a_symmetric_robot_is_centred() -> None:
    m = _model()
    assert m.mass_kg == pytest.approx(2.0 + 12 * 0.1)
    com, inertia = m.composite()
    np.testing.assert_allclose(com[:2], 0.0, atol=1e-12)
    np.testing.assert_allclose(inertia, inertia.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(inertia) > 0.0)


def test_link_frames_follow_the_chain() -> None:
    m = _model()
    pos, rot = m.link_frames(np.zeros(12))
    np.testing.assert_allclose(pos[:, 0], m.hip_m)
    az = m.azimuth_rad
    want_knee = m.hip_m + np.stack([np.cos(az), np.sin(az), np.zeros(4)], -1) * m.femur_m[:, None]
    np.testing.assert_allclose(pos[:, 2], want_knee, atol=1e-12)
    for r in rot.reshape(-1, 3, 3):
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)


def test_composite_is_the_parallel_axis_sum() -> None:
    m = _model()
    q = np.random.default_rng(0).uniform(-0.5, 0.5, 12)
    pos, rot = m.link_frames(q)
    masses = [m.base_mass_kg]
    points = [m.base_com_m]
    for i in range(4):
        for j in range(3):
            masses.append(m.link_mass_kg[i, j])
            points.append(pos[i, j] + rot[i, j] @ m.link_com_m[i, j])
    w = np.array(masses)
    c = (w[:, None] * np.array(points)).sum(0) / w.sum()
    com, inertia = m.composite(q)
    np.testing.assert_allclose(com, c, atol=1e-12)
    # about the z axis through the centre: base + links' own + m d_xy^2
    d = np.array(points) - c
    jzz = 0.04 + 12 * 1e-4 + float((w * (d[:, 0] ** 2 + d[:, 1] ** 2)).sum())
    assert inertia[2, 2] == pytest.approx(jzz)


def test_matched_takes_the_estimated_mass_and_standing_inertia() -> None:
    m = _model()
    target = np.diag(m.composite()[1]) * 1.1
    matched = m.matched(m.mass_kg * 0.9, target)
    assert matched.mass_kg == pytest.approx(m.mass_kg * 0.9)
    np.testing.assert_allclose(np.diag(matched.composite()[1]), target, rtol=1e-12)
    with pytest.raises(ValueError, match="negative"):
        m.matched(m.mass_kg, np.zeros(3))
