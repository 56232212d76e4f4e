"""The follower's decisions built for a scenario's robot (pure, no ROS): the walk settings of
its ``controller:`` section, the command line's overrides, the twin's gait.

The robot's parameters come from the scenario (``simulator.robot`` and ``robot:``), as
``morphomove mission`` takes them, so that the follower plans for the robot that
``morphomove ros2 robot`` runs with the same scenario.
"""

from __future__ import annotations

import math
from dataclasses import replace

from morphomove.errors import KinematicsError, ParameterError
from morphomove.gait.params import DEFAULT_GAIT, GaitParams
from morphomove.gait.schedule import build_schedule
from morphomove.mission.walk_setup import scenario_walk_settings
from morphomove.robot import MorphoGearParams
from morphomove.ros2.cycle import CORNER_SWITCH_M, FollowerCycle, FollowerSettings
from morphomove.sim.twin.nominal import twin_gait
from morphomove.world.scenario import Scenario

__all__ = ["AUTHORS_BOUND_FRACTION", "follower_gait", "follower_settings", "make_follower_cycle"]

AUTHORS_BOUND_FRACTION = 0.85
"""The authors' node bounds its sub-steps by 0.85 a_max (facts file)."""


def follower_settings(
    scenario: Scenario,
    *,
    horizon: int | None = None,
    corner_switch_m: float = CORNER_SWITCH_M,
    bound_fraction: float | None = None,
    controller: str = "mpc",
) -> FollowerSettings:
    """The follower's settings for ``scenario``.

    ``horizon`` overrides ``controller.horizon`` (the paper's 3 by default; the authors' node
    uses 5). ``bound_fraction``: the sub-steps bounded by that fraction of a_max (eq. amax;
    the authors' 0.85); ``None``: the package's own bound (``controller.bound_m``, else what
    the servos carry, else a_max: :func:`~morphomove.mission.walk_setup.scenario_walk_settings`).

    Raises
    ------
    ParameterError
        On ``--bound-fraction`` for a fraction outside (0, 1] or a bound below the nominal
        sub-step, on ``--corner-switch-m`` for a non-positive distance.
    """
    walk = scenario_walk_settings(scenario, horizon)
    if bound_fraction is not None:
        f = bound_fraction
        if not (math.isfinite(f) and 0 < f <= 1):
            raise ParameterError(f"must be within (0, 1], got {f!r}", "--bound-fraction")
        bound_m = f * scenario.params.a_max_m
        if walk.step_length_m > bound_m:
            raise ParameterError(
                f"{f} a_max = {bound_m:.4f} m is below the nominal sub-step {walk.step_length_m} m",
                "--bound-fraction",
            )
        walk = replace(walk, mpc=replace(walk.mpc, bound_m=bound_m))
    return FollowerSettings(walk=walk, controller=controller, corner_switch_m=corner_switch_m)


def follower_gait(params: MorphoGearParams, settings: FollowerSettings) -> GaitParams:
    """The canter gait the follower sends for ``params``: the twin's
    (:func:`~morphomove.sim.twin.nominal.twin_gait`, the gait the in-process twin walks) when
    its lead-in and a walking cycle of sub-steps at the MPC's bound (``settings``; a_max when
    unset) stay inside the joint ranges,
    else the default gait timed by the robot (its stance in the middle of the feasible range:
    the twin's stance, tuned for Table I's legs, makes the ``lab`` robot's lifted knee bend
    beyond its clamp)."""
    bound = settings.walk.mpc.bound_m
    bound_m = bound if bound is not None else params.a_max_m
    gait = twin_gait(params)
    try:
        start = build_schedule([bound_m], 0, params, gait, next_step_m=bound_m).end_state
        build_schedule([bound_m, bound_m], 1, params, gait, start=start, next_step_m=bound_m)
    except (KinematicsError, ParameterError):
        return DEFAULT_GAIT.for_robot(params)
    return gait


def make_follower_cycle(scenario: Scenario, settings: FollowerSettings) -> FollowerCycle:
    """The follower's decisions for ``scenario``'s robot walking :func:`follower_gait`, its
    walk controller built once."""
    return FollowerCycle(scenario.params, follower_gait(scenario.params, settings), settings)
