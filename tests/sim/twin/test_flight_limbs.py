"""Limbs in flight and wind on the twin: the reach moves the centre of mass while the robot
hovers, the flight controller sees the joint angles, the mean wind pushes through the drag, and
the twin flies with the controller it is told to build (chosen by mission.flight)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from morphomove import roles
from morphomove.control.base import flight_controller_names
from morphomove.control.commands import FlyCommand, ReachCommand
from morphomove.control.flight import CascadedFlightController
from morphomove.errors import ScenarioError
from morphomove.mission.flight import flight_controller_for, fly, hover
from morphomove.mission.options import MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.mission.setup import resolve_plant
from morphomove.robot import DEFAULT_PARAMS
from morphomove.sim.plant import PlantFailure
from morphomove.sim.registry import make_plant
from morphomove.sim.twin.imperfections import Imperfections
from morphomove.sim.twin.plant import TwinPlant
from morphomove.sim.twin.state import composite_com_m
from morphomove.world.scenario import load_scenario

REACH = ReachCommand(0, np.array([0.0, -0.1, -0.1]), duration_s=0.6, hold_s=0.3)


def _joints(plant: TwinPlant) -> np.ndarray:
    """(4, 3) the limbs' joint angles the encoders read [rad]."""
    angles = plant.flight_state().joint_angles_rad
    assert angles is not None
    return angles.reshape(4, 3)


def _airborne(**kw: object) -> TwinPlant:
    plant = TwinPlant(DEFAULT_PARAMS, seed=2, **kw)  # type: ignore[arg-type]
    plant.reset(np.zeros(3))
    fly(plant, FlyCommand(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]]), land=False))
    return plant


@pytest.mark.parametrize("controller", flight_controller_names())
def test_a_reach_in_hover_moves_the_centre_of_mass_and_the_state_carries_the_angles(controller):
    plant = _airborne(flight_controller=controller)
    standing = _joints(plant)
    com_standing = composite_com_m(plant.model, standing)
    seen: list[np.ndarray] = []
    inner = flight_controller_for(plant)

    class Spy:
        def reset(self) -> None:
            inner.reset()

        def step(self, state, ref, yaw_rad, dt_s, **kw):  # type: ignore[no-untyped-def]
            seen.append(state.joint_angles_rad.copy())
            return inner.step(state, ref, yaw_rad, dt_s, **kw)

    out = hover(plant, REACH.duration_s + 0.5 * REACH.hold_s, reach=REACH, controller=Spy())
    # mid-reach: the limb is out (within the servos' lag), the others stand, the CoM moved
    q = _joints(plant)
    np.testing.assert_allclose(q[0], REACH.joint_targets_rad, atol=0.03)
    np.testing.assert_allclose(q[1:], standing[1:], atol=0.01)
    shift = composite_com_m(plant.model, q) - com_standing
    assert np.linalg.norm(shift[:2]) > 3e-3  # 0.72 kg limb stretched out: ~5 mm sideways
    # the controller saw the angles move, tick by tick, as the encoders read them
    assert len(seen) == round((REACH.duration_s + 0.5 * REACH.hold_s) / plant.config.fly_tick_s)
    np.testing.assert_allclose(seen[0], standing.reshape(-1), atol=0.01)
    np.testing.assert_allclose(seen[-1], q.reshape(-1), atol=0.01)
    assert all(abs(p.z_m - 0.5) < 0.05 for p in out)  # still hovering where it was


def test_hover_needs_the_robot_in_the_air_and_a_reach_inside_the_ranges():
    plant = TwinPlant(DEFAULT_PARAMS, seed=0, disturbance="none")
    plant.reset(np.zeros(3))
    with pytest.raises(PlantFailure, match="airborne"):
        hover(plant, 0.1)
    bad = ReachCommand(0, np.array([0.0, 0.5, 0.0]), 1.0)
    with pytest.raises(Exception, match="joint range"):
        hover(plant, 0.1, reach=bad)


def test_a_mean_wind_pushes_the_body_downwind_through_the_drag():
    imp = Imperfections.only("gusts", "none")
    windy = TwinPlant(
        DEFAULT_PARAMS, seed=0, imperfections=Imperfections(wind_mean_m_s=(3.0, 0.0, 0.0))
    )
    assert imp.wind().calm and not windy.imperfections.wind().calm
    windy.reset(np.zeros(3))
    windy.sim.advance(windy.config.walk_tick_s, "test")
    f = windy.data.xfrc_applied[windy.sim.index.base_body, :3]
    cda = DEFAULT_PARAMS.drag_area_m2 * DEFAULT_PARAMS.air_density_kg_m3
    assert f[0] == pytest.approx(0.5 * cda * 9.0, rel=0.01)  # the body at rest: 0.83 N
    assert TwinPlant(DEFAULT_PARAMS, seed=0, disturbance="none").sim.wind is None


def test_the_twin_builds_the_flight_controller_it_is_told():
    built: list[str] = []

    def factory(vehicle, rotors):  # type: ignore[no-untyped-def]
        built.append("spy")
        return CascadedFlightController(vehicle, rotors)

    with roles.FLIGHT_CONTROLLERS.registered("spy", factory):
        plant = make_plant("twin", DEFAULT_PARAMS, seed=0, flight_controller="spy")
        assert built == [] and isinstance(plant, TwinPlant)  # built when it first flies
        assert isinstance(flight_controller_for(plant), CascadedFlightController)
        assert flight_controller_for(plant) is flight_controller_for(plant)  # once per plant
    assert built == ["spy"]
    assert flight_controller_for(plant, "cascaded") is not flight_controller_for(plant)
    with pytest.raises(ScenarioError) as info:
        make_plant("twin", DEFAULT_PARAMS, seed=0, flight_controller="pid")
    assert info.value.key == "controller.flight" and "cascaded" in str(info.value)


@pytest.fixture
def spy_steps() -> Iterator[list[int]]:
    """Flight controller ``spy`` (a cascaded controller counting its steps), registered for
    one test."""
    steps: list[int] = []

    class Spy(CascadedFlightController):
        def step(self, *args, **kw):  # type: ignore[no-untyped-def]
            steps.append(1)
            return super().step(*args, **kw)

    with roles.FLIGHT_CONTROLLERS.registered("spy", lambda vehicle, rotors: Spy(vehicle, rotors)):
        yield steps


def test_the_scenario_or_the_caller_names_the_twin_s_flight_controller(spy_steps):
    sc = load_scenario("paper-barrier")
    chosen = sc.replace(flight_controller="spy")
    plant = resolve_plant("twin", chosen, 0)
    assert type(flight_controller_for(plant)).__name__ == "Spy"  # type: ignore[arg-type]
    assert plant.capabilities.flight_controller == "spy"  # declared, so missions record it
    plant = resolve_plant("twin", chosen, 0, flight_controller="cascaded")
    assert type(flight_controller_for(plant)) is CascadedFlightController  # type: ignore[arg-type]
    assert plant.capabilities.flight_controller == "cascaded"
    assert resolve_plant("kinematic", chosen, 0).capabilities.flight_controller == ""
    with pytest.raises(ScenarioError) as info:
        resolve_plant("twin", sc.replace(flight_controller="pid"), 0)
    assert info.value.key == "controller.flight"
    with pytest.raises(ScenarioError) as info:
        resolve_plant("twin", sc, 0, flight_controller="pid")
    assert info.value.key == "flight_controller"


@pytest.mark.slow
def test_a_twin_mission_flies_with_the_scenario_s_flight_controller(spy_steps):
    steps = spy_steps
    sc = load_scenario("paper-barrier").replace(flight_controller="spy")
    result = run_mission(sc, MissionOptions(plant="twin", seed=0))
    assert "fly" in result.modes_executed and result.status.ok
    assert len(steps) > 500  # every flight tick went through it
    assert result.to_json()["flight_controller"] == "spy"
