"""The controller roles: a new walk controller is one class and one registration."""

import math

import numpy as np
import pytest

from morphomove.control.base import (
    WalkController,
    make_walk_controller,
    register_walk_controller,
    walk_controller_names,
    walk_settings,
)
from morphomove.control.commands import WalkCommand
from morphomove.errors import ParameterError, ScenarioError
from morphomove.mission.follower import follow_path
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.registry import make_plant
from morphomove.status import ExitStatus
from morphomove.world.schema import ControllerSpec


class Creep:
    """Equal sub-steps straight along +x until the path's end (yaw 0, a straight path)."""

    closed_loop = True

    def __init__(self, theta_rad):
        self.theta = theta_rad
        self.solve_times_s = []
        self.started = 0

    def start(self, path, pose, settings):
        self.path, self.settings = path, settings
        self.started += 1

    def command(self, pose, progress_m):
        left = self.path.length_m - progress_m
        if left <= self.settings.stop_tolerance_m:
            return None
        a = min(self.settings.step_length_m, left / (2 * math.cos(self.theta)))
        last = a < self.settings.step_length_m
        return WalkCommand(np.array([a, a]), first_pair=0, final=last)


def test_a_registered_walk_controller_drives_the_follower_to_the_end():
    register_walk_controller("creep", lambda params, mpc_config: Creep(params.diagonal_angle_rad))
    assert "creep" in walk_controller_names()
    settings = walk_settings(ControllerSpec(), DEFAULT_PARAMS)
    walker = make_walk_controller("creep", DEFAULT_PARAMS, settings.mpc)
    assert isinstance(walker, Creep) and isinstance(walker, WalkController)
    plant = make_plant("kinematic", DEFAULT_PARAMS, seed=0, disturbance="none", sensor="ideal")
    plant.reset(np.zeros(3))
    log = follow_path(plant, [[0.0, 0.0], [1.2, 0.0]], walker, settings)
    assert walker.started == 1
    assert log.status is ExitStatus.REACHED and log.goal_distance_m < 1e-9
    assert log.solve_times_s == ()
    np.testing.assert_allclose(log.xy[-1], [1.2, 0.0], atol=1e-9)


def test_the_built_in_controllers_are_registered():
    assert {"mpc", "open-loop"} <= set(walk_controller_names())


def test_an_unknown_walk_controller_is_a_scenario_error_naming_the_key():
    with pytest.raises(ScenarioError, match="unknown walk controller 'nope'") as exc:
        make_walk_controller(
            "nope", DEFAULT_PARAMS, walk_settings(ControllerSpec(), DEFAULT_PARAMS).mpc
        )
    assert exc.value.key == "controller"


def test_the_mpc_settings_live_apart_from_casadi_and_are_re_exported():
    from morphomove.control import mpc, mpc_config

    assert mpc.MPCConfig is mpc_config.MPCConfig
    assert mpc.penalised_stages is mpc_config.penalised_stages
    assert mpc.SUPPORTED_SOLVERS == mpc_config.SUPPORTED_SOLVERS
    with pytest.raises(ParameterError) as info:
        mpc_config.MPCConfig(solver="daq")
    assert info.value.key == "controller.solver"
    assert "unknown QP solver 'daq': known are daqp, qpoases" in str(info.value)
    assert "did you mean 'daqp'?" in str(info.value)
