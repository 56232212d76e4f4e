"""The wind model: a mean plus seeded first-order (Dryden longitudinal) gusts, and the drag."""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphomove.errors import ParameterError
from morphomove.sim.wind import Gusts, WindParams, drag_force_n, gust_sequence

WIND = WindParams(mean_m_s=(3.0, -1.0, 0.0), sigma_m_s=(1.5, 1.0, 0.5), time_s=2.0)


def test_same_seed_same_gusts_other_seed_other_gusts():
    a = gust_sequence(WIND, np.random.default_rng(4), 200, 0.05)
    b = gust_sequence(WIND, np.random.default_rng(4), 200, 0.05)
    c = gust_sequence(WIND, np.random.default_rng(5), 200, 0.05)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    # the sequence is what a Gusts on the same generator steps through
    g = Gusts(WIND, np.random.default_rng(4))
    np.testing.assert_array_equal(g.velocity_m_s, a[0])
    np.testing.assert_array_equal(g.step(0.05), a[1])


def test_gusts_have_the_stated_mean_std_and_correlation_time():
    dt = 0.5
    seq = gust_sequence(WIND, np.random.default_rng(0), 80_000, dt)
    # 40 000 s of wind: ~10 000 correlation times, so the std is within ~2 % of sigma
    np.testing.assert_allclose(seq.mean(0), WIND.mean_m_s, atol=0.06)
    np.testing.assert_allclose(seq.std(0), WIND.sigma_m_s, rtol=0.04)
    g = seq[:, 0] - seq[:, 0].mean()
    lag = round(WIND.time_s / dt)  # autocorrelation exp(-1) one correlation time apart
    rho = float(np.mean(g[:-lag] * g[lag:]) / np.var(g))
    assert rho == pytest.approx(math.exp(-1.0), abs=0.04)


def test_an_axis_without_gusts_keeps_its_mean():
    flat = WindParams(mean_m_s=(3.0, 0.0, 0.2), sigma_m_s=(1.5, 1.5, 0.0))
    seq = gust_sequence(flat, np.random.default_rng(1), 100, 0.05)
    np.testing.assert_array_equal(seq[:, 2], 0.2)
    calm = WindParams()
    assert calm.calm and not WIND.calm
    assert not WindParams(mean_m_s=(1.0, 0.0, 0.0)).calm


def test_drag_is_quadratic_in_the_air_relative_to_the_body():
    f = drag_force_n(np.array([3.0, 0.0, 0.0]), np.zeros(3), 0.15, 1.225)
    np.testing.assert_allclose(f, [0.5 * 1.225 * 0.15 * 9.0, 0.0, 0.0])
    # a body moving with the air feels nothing; one flying into still air is held back
    np.testing.assert_array_equal(drag_force_n(np.ones(3), np.ones(3), 0.15, 1.225), 0.0)
    back = drag_force_n(np.zeros(3), np.array([0.0, 2.0, 0.0]), 0.15, 1.225)
    assert back[1] < 0 and back[0] == 0.0


@pytest.mark.parametrize(
    ("kw", "key"),
    [
        ({"sigma_m_s": (-1.0, 0.0, 0.0)}, "wind.sigma_m_s"),
        ({"time_s": 0.0}, "wind.time_s"),
        ({"mean_m_s": (math.nan, 0.0, 0.0)}, "wind"),
    ],
)
def test_bad_wind_names_its_key(kw, key):
    with pytest.raises(ParameterError) as info:
        WindParams(**kw)
    assert info.value.key == key
