"""What the twin's downward sensors see: a ray from the body centre down the body's -z axis to
the first surface of the world (the floor or an obstacle's top), the robot's own parts excluded.

:func:`ground_probe` builds the :data:`~morphomove.sim.downward.GroundProbe` the ``onboard``
sensor's rangefinder and optical-flow models read (inside the simulator, as every sensor model
reads the truth). The ray is cast with MuJoCo's ``mju_rayGeom`` against each geom of the world
body (the ground plane and the scenario's obstacle boxes): ``mj_ray`` would also hit the
robot's legs and arms, which share the world's geom group.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from morphomove.sim.downward import GroundProbe
from morphomove.sim.truth import TrueState
from morphomove.sim.twin.physics import TwinSim


def world_geoms(model: Any) -> list[int]:
    """The ids of the geoms fixed to the world body (ground and obstacles) that a ray can hit
    (primitive shapes: ``mju_rayGeom`` does not take meshes or height fields)."""
    primitive = {
        int(mujoco.mjtGeom.mjGEOM_PLANE),
        int(mujoco.mjtGeom.mjGEOM_BOX),
        int(mujoco.mjtGeom.mjGEOM_SPHERE),
        int(mujoco.mjtGeom.mjGEOM_CAPSULE),
        int(mujoco.mjtGeom.mjGEOM_CYLINDER),
        int(mujoco.mjtGeom.mjGEOM_ELLIPSOID),
    }
    return [
        g
        for g in range(model.ngeom)
        if int(model.geom_bodyid[g]) == 0 and int(model.geom_type[g]) in primitive
    ]


def ground_probe(sim: TwinSim) -> GroundProbe:
    """The distance from the body centre down its -z axis to the nearest world surface [m]
    (``inf``: none), for the state the sensor is handed (its position and attitude), in the
    scene ``sim`` simulates now (its model and data are read at every call: a reset may
    rebuild them)."""
    cache: dict[int, list[int]] = {}

    def probe(truth: TrueState) -> float:
        model, data = sim.model, sim.data
        geoms = cache.get(id(model))
        if geoms is None:
            cache.clear()
            geoms = cache[id(model)] = world_geoms(model)
        pnt = np.asarray(truth.position_m, dtype=float)
        vec = -np.asarray(truth.rotation, dtype=float)[:, 2]
        best = math.inf
        for g in geoms:
            d = mujoco.mju_rayGeom(
                data.geom_xpos[g], data.geom_xmat[g], model.geom_size[g], pnt, vec,
                int(model.geom_type[g]),
            )  # fmt: skip
            if 0.0 <= d < best:
                best = float(d)
        return best

    return probe
