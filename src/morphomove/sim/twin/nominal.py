"""The nominal twin: the gait it walks with, the clearance it declares, the mass model a
flight controller designed for the robot knows (no drawn imperfections) and the vehicle
estimate a flight controller of one drawn twin is built with."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from morphomove.control.flight import VehicleParams
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.schedule import standing_pose_rad
from morphomove.robot import MorphoGearParams
from morphomove.sim.twin.imperfections import ImperfectionDraw
from morphomove.sim.twin.model import build_model
from morphomove.sim.twin.state import composite_inertia, flight_mass_model
from morphomove.vehicle import MassModel

TWIN_STANCE_CENTER_M = 0.055
"""Leg-plane ``x`` of the middle of every stance [m] the twin walks with (the gait's default is
the middle of the feasible range, 0.016 m for Table I, i.e. feet nearly under the hips).

The smallest change that keeps the physical gait upright at every stride up to a_max: with the
feet 1.6 cm outward of the hips, a full 0.183 m stride puts the leading foot of the stance
pair 4.4 cm from the body centre and the trailing one 22.7 cm, so the leading knee carries 84 %
of the weight, saturates its servo, and the robot rolls over within two cycles. At 0.055 m
(still inside the feasible range, so every loop stays reachable and inside Table I's limits)
the same strides keep the body level and its heading steady (the tilts are in
docs/models/twin.md, "What the physics asked for")."""


CLEARANCE_MARGIN_M = 0.10
"""Margin added to the robot's own radius for the twin's declared clearance [m]: the canter
gait zig-zags ``a sin 45 deg`` = 8.5 cm off its path between gait-cycle ends (0.12 m
sub-steps), and the flight controller overshoots corners by a few centimetres."""

TWIN_GAIT = replace(DEFAULT_GAIT, stance_center_m=TWIN_STANCE_CENTER_M)
"""The gait the twin walks with the default robot: the default canter gait with the stance at
:data:`TWIN_STANCE_CENTER_M` (for other params see :func:`twin_gait`)."""


@lru_cache(maxsize=4)
def twin_mass_model(params: MorphoGearParams) -> MassModel:
    """The :class:`~morphomove.vehicle.MassModel` of the nominal twin of
    ``params`` (no drawn imperfections: what a controller designed for the robot knows),
    standing in the twin's pose; built once per parameters."""
    stand = standing_pose_rad(params, twin_gait(params))
    return flight_mass_model(build_model(params), params, stand)


def twin_gait(params: MorphoGearParams) -> GaitParams:
    """:data:`TWIN_GAIT` timed by the robot: ``substep_s = params.walk_substep_time_s``.

    The robot's nominal gait has one source, :class:`~morphomove.robot.MorphoGearParams`
    (``walk_substep_time_s``), so a scenario's ``robot: {walk_substep_time_s: ...}`` times the
    twin's sub-steps as it times the energy model and the kinematic plant.
    """
    return TWIN_GAIT.for_robot(params)


def vehicle_estimate(
    model: Any, params: MorphoGearParams, stand_rad: NDArray[np.float64], drawn: ImperfectionDraw
) -> VehicleParams:
    """What a flight controller believes the twin built as ``model`` to be: its total mass and
    composite inertia in the standing pose ``stand_rad`` (4, 3) [rad], times the drawn
    estimate factors, and the nominal :func:`twin_mass_model`."""
    return VehicleParams(
        mass_kg=float(mujoco.mj_getTotalmass(model)) * drawn.mass_factor,
        inertia_kg_m2=composite_inertia(model, stand_rad) * drawn.inertia_factor,
        gravity_m_s2=params.gravity_m_s2,
        mass_model=twin_mass_model(params),
    )
