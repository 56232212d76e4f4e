"""The checks that end a twin run: each a small function of the state, combined in :func:`check`.

After every control tick the plant asks :func:`check`, which raises the first failure of the
chain (as RotorPy's ``safety_exit``): a non-finite state or a body faster than the limit
(``diverged``), any contact between a robot geom and an obstacle geom (``collided``), a tilt
beyond the limit (``fell``). Each check returns the :class:`~morphomove.sim.plant.PlantFailure`
it found, or ``None``; the order matters, since a non-finite state makes the later ones
meaningless. Time budgets (``timed_out``) belong to the loops that set them
(:mod:`morphomove.mission.flight`, :mod:`morphomove.sim.twin.walk`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.sim.plant import PlantFailure
from morphomove.sim.twin.state import TwinIndex, tilt_rad
from morphomove.status import ExitStatus


def non_finite(data: Any, what: str) -> PlantFailure | None:
    """``diverged`` when a position or velocity is NaN or infinite."""
    if np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all():
        return None
    return PlantFailure(
        ExitStatus.DIVERGED, f"non-finite state while {what} at t = {data.time:.2f} s"
    )


def too_fast(data: Any, max_speed_m_s: float, what: str) -> PlantFailure | None:
    """``diverged`` when the body moves faster than ``max_speed_m_s`` [m/s]."""
    vx, vy, vz = data.qvel[0:3].tolist()
    if math.sqrt(vx * vx + vy * vy + vz * vz) <= max_speed_m_s:
        return None
    return PlantFailure(
        ExitStatus.DIVERGED,
        f"body speed {np.linalg.norm(data.qvel[0:3]):.1f} m/s while {what} "
        f"at t = {data.time:.2f} s",
    )


def contact_table(index: TwinIndex) -> NDArray[np.bool_]:
    """(ngeom, ngeom) bool: ``table[a, b]`` when geoms ``a`` and ``b`` are a robot geom and an
    obstacle geom (either way round), so a contact is tested by one lookup."""
    rob, obs = index.robot_geoms, index.obstacle_geoms
    pair = np.outer(rob, obs)
    return np.asarray(pair | pair.T, dtype=bool)


def obstacle_contact(
    model: Any,
    data: Any,
    index: TwinIndex,
    what: str,
    table: NDArray[np.bool_] | None = None,
) -> PlantFailure | None:
    """``collided`` when any robot geom touches any obstacle geom (the first such contact).

    ``table``: :func:`contact_table` of ``index``, when the caller keeps it (built here
    otherwise)."""
    n = data.ncon
    if not n:
        return None
    if table is None:
        table = contact_table(index)
    g = data.contact.geom[:n]
    hit = table[g[:, 0], g[:, 1]]
    if not hit.any():
        return None
    k = int(hit.argmax())
    a, b = (model.geom(int(i)).name for i in g[k])
    return PlantFailure(
        ExitStatus.COLLIDED,
        f"{a} touched {b} while {what} at t = {data.time:.2f} s, "
        f"body at ({data.qpos[0]:.2f}, {data.qpos[1]:.2f}, {data.qpos[2]:.2f}) m",
    )


def fallen(data: Any, index: TwinIndex, fall_tilt_rad: float, what: str) -> PlantFailure | None:
    """``fell`` when the body tilts more than ``fall_tilt_rad`` [rad] from level."""
    tilt = tilt_rad(data, index)
    if tilt <= fall_tilt_rad:
        return None
    return PlantFailure(
        ExitStatus.FELL,
        f"body tilted {math.degrees(tilt):.0f} deg (limit "
        f"{math.degrees(fall_tilt_rad):.0f}) while {what} "
        f"at t = {data.time:.2f} s",
    )


def check(
    model: Any,
    data: Any,
    index: TwinIndex,
    *,
    max_speed_m_s: float,
    fall_tilt_rad: float,
    what: str,
    table: NDArray[np.bool_] | None = None,
) -> None:
    """Raise the first failure of the chain (``what``: the activity, for the message;
    ``table``: :func:`contact_table` of ``index``, kept by the caller).

    Raises
    ------
    PlantFailure
        ``diverged``, ``collided`` or ``fell`` (module docstring).
    """
    failure = (
        non_finite(data, what)
        or too_fast(data, max_speed_m_s, what)
        or obstacle_contact(model, data, index, what, table)
        or fallen(data, index, fall_tilt_rad, what)
    )
    if failure is not None:
        raise failure
