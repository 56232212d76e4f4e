"""Wind: a mean plus seeded gusts (the Dryden longitudinal form), and the drag it pushes with.

Model (pure NumPy, no simulator import)
---------------------------------------
The wind velocity is ``w(t) = mean + g(t)`` [m/s], world frame. Each axis of the gust ``g`` is a
stationary first-order Gauss-Markov process of std ``sigma_i`` and correlation time ``T``::

    dg = -g / T dt + sigma sqrt(2 / T) dW,     g(0) ~ N(0, sigma^2)

sampled exactly at a fixed tick ``dt``: ``g_{k+1} = a g_k + sigma sqrt(1 - a^2) n_k`` with
``a = exp(-dt / T)`` and ``n_k ~ N(0, 1)`` from the run's :class:`numpy.random.Generator`. Its
spectrum ``S(omega) = 2 sigma^2 T / (1 + (T omega)^2)`` is the Dryden longitudinal gust
spectrum (MIL-F-8785C, MIL-HDBK-1797) with ``T = L / V`` (turbulence scale over airspeed, Taylor's
frozen turbulence): the Dryden form is exactly first-order filtered white noise. For a hovering
robot the airspeed is the mean wind itself, so ``T`` is given directly; the default
:data:`~morphomove.sim.hardware.GUST_TIME_S` (2 s) is a few-second gust, the low-frequency end of
the Dryden model near the ground. Dryden's low-altitude model makes the vertical gust weaker
than the horizontal one (``sigma_w / sigma_u = (0.177 + 0.000823 h)^0.4``, about 0.5 at
h = 1.5 m); :class:`WindParams` takes one ``sigma`` per axis for that.

Drag (:func:`drag_force_n`): ``F = 0.5 rho C_D A |v| v`` with ``v = w - body velocity`` the
air's velocity relative to the body, one isotropic ``C_D A``
(:attr:`~morphomove.robot.MorphoGearParams.drag_area_m2`, 0.15 m^2, and the air density
:attr:`~morphomove.robot.MorphoGearParams.air_density_kg_m3`, 1.225 kg/m^3 at sea level). The
isotropic area is an assumption: a frame with four limbs and six 13-inch propellers presents a
bluff body of roughly 0.15 m^2 (C_D ~ 1) from every side; rotor-disc drag and the
thrust change of a rotor in a cross-wind are not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import ParameterError
from morphomove.sim.hardware import GUST_TIME_S


@dataclass(frozen=True)
class WindParams:
    """A mean wind plus Dryden-type gusts (module docstring).

    Attributes
    ----------
    mean_m_s : (3,) mean wind, world frame [m/s]
    sigma_m_s : (3,) gust std per world axis [m/s] (0: no gust on that axis)
    time_s : correlation time ``T = L / V`` of the gusts [s]

    Raises
    ------
    ParameterError
        A non-finite value, a negative ``sigma`` or a non-positive ``time_s`` (key ``wind``).
    """

    mean_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sigma_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    time_s: float = GUST_TIME_S

    def __post_init__(self) -> None:
        values = (*self.mean_m_s, *self.sigma_m_s, self.time_s)
        if len(self.mean_m_s) != 3 or len(self.sigma_m_s) != 3:
            raise ParameterError("mean and sigma need three components (x, y, z)", "wind")
        if not all(math.isfinite(v) for v in values):
            raise ParameterError(f"must be finite, got {values}", "wind")
        if min(self.sigma_m_s) < 0:
            raise ParameterError(f"gust std must be >= 0, got {self.sigma_m_s}", "wind.sigma_m_s")
        if self.time_s <= 0:
            raise ParameterError(f"must be positive, got {self.time_s}", "wind.time_s")

    @property
    def calm(self) -> bool:
        """Whether there is no wind at all (no mean, no gust)."""
        return not any(self.mean_m_s) and not any(self.sigma_m_s)


class Gusts:
    """The wind of one run, advanced tick by tick (stationary from the start).

    Parameters
    ----------
    params : the mean and the gusts' std and correlation time
    rng : the run's generator (the first draw is the stationary start ``N(0, sigma^2)``)
    """

    def __init__(self, params: WindParams, rng: np.random.Generator) -> None:
        self.params = params
        self.rng = rng
        self._sigma = np.asarray(params.sigma_m_s, dtype=float)
        self._mean = np.asarray(params.mean_m_s, dtype=float)
        self.gust_m_s: NDArray[np.float64] = self._sigma * rng.standard_normal(3)

    @property
    def velocity_m_s(self) -> NDArray[np.float64]:
        """(3,) the wind now, mean plus gust [m/s]."""
        return self._mean + self.gust_m_s

    def step(self, tick_s: float) -> NDArray[np.float64]:
        """Advance by ``tick_s`` [s] (exact discretisation); return the (3,) wind [m/s]."""
        a = math.exp(-tick_s / self.params.time_s)
        noise = self.rng.standard_normal(3)
        self.gust_m_s = a * self.gust_m_s + self._sigma * math.sqrt(1.0 - a * a) * noise
        return self.velocity_m_s


def gust_sequence(
    params: WindParams, rng: np.random.Generator, n_ticks: int, tick_s: float
) -> NDArray[np.float64]:
    """``(n_ticks + 1, 3)`` wind velocities [m/s] at ``t = 0, tick_s, ..., n_ticks tick_s``
    drawn from ``rng`` (the same numbers a :class:`Gusts` on the same generator gives)."""
    gusts = Gusts(params, rng)
    out = np.empty((n_ticks + 1, 3))
    out[0] = gusts.velocity_m_s
    for k in range(n_ticks):
        out[k + 1] = gusts.step(tick_s)
    return out


def drag_force_n(
    wind_m_s: NDArray[np.float64],
    body_velocity_m_s: NDArray[np.float64],
    drag_area_m2: float,
    air_density_kg_m3: float,
) -> NDArray[np.float64]:
    """(3,) aerodynamic drag on the body [N]: ``0.5 rho C_D A |v| v``, ``v`` the wind relative
    to the body (module docstring)."""
    v = np.asarray(wind_m_s, dtype=float) - np.asarray(body_velocity_m_s, dtype=float)
    speed = math.sqrt(float(v @ v))
    return 0.5 * air_density_kg_m3 * drag_area_m2 * speed * v
