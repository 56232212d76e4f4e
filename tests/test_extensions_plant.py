"""How to add a plant that simulates physics and flies on rotors, executable.

The docs page ``docs/guide/extending.md`` ("How to extend", section *A plant*) includes the
code between the ``--8<--`` markers below, so the page shows exactly what these tests run.

``copter`` is a small but real physics plant: it walks by wrapping the kinematic plant (built
with :func:`~morphomove.sim.registry.make_plant`, put down again where it lands) and flies as
a 6-DOF rigid body. It declares ``physics`` and ``flight``, so it is a
:class:`~morphomove.sim.plant.RotorPlant`: the mission loop and the flight experiments fly it
with the registered ``cascaded`` flight controller, through the same code as the MuJoCo twin.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from morphomove import roles
from morphomove.cli import main
from morphomove.control.base import FlightState
from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.flight import ReferenceLimits, RotorLayout, VehicleParams, mixer_matrix
from morphomove.errors import ScenarioError
from morphomove.mission.flight_experiments import run_flight_experiment
from morphomove.mission.options import MissionHooks, MissionOptions
from morphomove.mission.runner import run_mission
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.rotations import euler_zyx, rot_z, so3_exp
from morphomove.sim.plant import FlightTiming, PlantCapabilities, PlantFailure, RotorPlant
from morphomove.sim.registry import make_plant, plant_declares, register_plant
from morphomove.sim.sensors import DEFAULT_SENSOR, PoseSensor, Sensing, TrueState
from morphomove.status import ExitStatus
from morphomove.world.scenario import load_scenario


# --8<-- [start:plant]
class Copter:
    """A RotorPlant: kinematic walking, 6-DOF rigid-body flight at the control tick.

    Flight (semi-implicit Euler): the rotor thrusts ``T`` push along body z at the rotor
    positions and twist the body by their reaction torques (the mixer ``B``: wrench ``(F_z,
    tau) = B T``); ``m dv/dt = R (0, 0, F_z) - m g e_z``, ``J dw/dt = tau - w x J w``,
    ``dR/dt = R [w]x``. The feet stand on ``z = 0``: the body centre never sinks below the
    standing height, and while it rests there the ground holds it level and still. The limbs
    are not simulated and a flight checks no obstacle (the kinematic plant checks the walks).
    Each method is the one of :class:`~morphomove.sim.plant.RotorPlant` of the same name.
    """

    TIMING = FlightTiming(
        control_tick_s=0.01,
        sample_period_s=0.1,
        margin_s=10.0,
        touchdown_speed_m_s=0.3,
        thrust_ramp_s=0.3,
        settle_s=0.2,
    )

    def __init__(
        self,
        params: MorphoGearParams,
        seed: int,
        disturbance: str,
        sensor: str | PoseSensor,
        scenario: Any,
        flight_controller: str,
    ) -> None:
        self.params = params
        self.walker = make_plant(  # walking: the kinematic plant, its truth kept as ours
            "kinematic",
            params,
            seed=seed,
            disturbance=disturbance,
            sensor="ideal",
            scenario=scenario,
        )
        n, arm, mass = params.rotor_count, params.rotor_arm_m, params.mass_kg
        az = 2 * np.pi * np.arange(n) / n
        self.rotors = RotorLayout(
            xy_m=arm * np.column_stack([np.cos(az), np.sin(az)]),
            spin=np.array([(-1.0) ** k for k in range(n)]),
            torque_per_thrust_m=0.02,
            thrust_max_n=2.0 * mass * params.gravity_m_s2 / n,  # thrust-to-weight 2
        )
        h = params.body_height_m  # inertia of a solid cylinder of radius arm, height h
        inertia = mass * np.array([(3 * arm**2 + h**2) / 12] * 2 + [arm**2 / 2])
        self.vehicle = VehicleParams(mass, inertia, params.gravity_m_s2)
        self.mixer = mixer_matrix(self.rotors)
        self.sensing = Sensing(sensor, np.random.default_rng(seed), params.gravity_m_s2)
        self.flight_limits = ReferenceLimits()
        self.flight_timing = self.TIMING
        self.stand_height_m = params.body_height_m
        self.heading_hold_rad = 0.0
        self.capabilities = PlantCapabilities(
            "copter",
            clearance_m=self.walker.capabilities.clearance_m,
            sensor=self.sensing.name,
            disturbance=disturbance,
            flight_controller=flight_controller,
            physics=True,
            flight=True,
        )
        self.clock_s, self._offset_s, self._flew = 0.0, 0.0, False
        self.history: list[BodyPose] = []
        self._p, self._v, self._rot, self._w = np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3)

    def _state(self) -> TrueState:
        yaw, roll, pitch = euler_zyx(self._rot)
        return TrueState(
            self.clock_s,
            self._p.copy(),
            self._rot.copy(),
            self._v.copy(),
            self._w.copy(),
            attitude_rad=(yaw, roll, pitch),
        )

    def _stand(self, pose: BodyPose, velocity: NDArray[np.float64]) -> None:
        """Stand at the walked ``pose`` (plan coordinates)."""
        self.clock_s = pose.t_s
        self._p = np.array([pose.x_m, pose.y_m, self.stand_height_m])
        self._v, self._rot, self._w = velocity, rot_z(pose.yaw_rad), np.zeros(3)

    def reset(self, position_m: NDArray[np.float64], yaw_rad: float = 0.0) -> BodyPose:
        start = self.walker.reset(np.array([position_m[0], position_m[1], 0.0]), yaw_rad)
        self.heading_hold_rad, self._offset_s, self._flew = float(yaw_rad), 0.0, False
        self._stand(start, np.zeros(3))
        self.sensing.start(self._state())
        self.history = [self.truth()]
        return self.history[0]

    def walk(self, command: WalkCommand) -> list[BodyPose]:
        if self.feet_in_contact() == 0:
            raise PlantFailure(ExitStatus.CONTROL_FAILED, "cannot walk while airborne")
        if self._flew:  # put the walking plant down where the flight landed
            self.walker.reset(np.array([self._p[0], self._p[1], 0.0]), self.truth().yaw_rad)
            self._offset_s, self._flew = self.clock_s, False
        poses = [replace(p, t_s=p.t_s + self._offset_s) for p in self.walker.walk(command)]
        before = self.truth()
        for a, b in zip([before, *poses], poses, strict=False):  # (previous, next)
            self._stand(b, (b.xyz - a.xyz) / max(b.t_s - a.t_s, 1e-9))
            self.sensing.tick(self._state())
        self._v = np.zeros(3)
        self.history.extend(poses)
        return poses

    def observe(self) -> BodyPose:
        pose = self.sensing.pose()
        return replace(pose, z_m=pose.z_m - self.stand_height_m)

    def truth(self) -> BodyPose:
        yaw, roll, pitch = euler_zyx(self._rot)
        x, y, z = self._p
        return BodyPose(self.clock_s, x, y, z - self.stand_height_m, yaw, roll, pitch)

    def flight_state(self) -> FlightState:
        return self.sensing.flight_state()

    def feet_in_contact(self) -> int:
        return 4 if self._p[2] <= self.stand_height_m + 1e-9 else 0

    def joint_targets_rad(self) -> NDArray[np.float64]:
        return np.zeros((4, 3))  # the limbs are not simulated: a reach moves nothing

    def prepare_flight(self) -> list[BodyPose]:
        return []  # every walk of the kinematic plant ends standing

    def actuate(
        self,
        thrusts_n: NDArray[np.float64],
        dt_s: float,
        *,
        joints_rad: NDArray[np.float64] | None = None,
        what: str = "flying",
    ) -> None:
        thrust = np.clip(thrusts_n, 0.0, self.rotors.thrust_max_n)
        wrench = self.mixer @ thrust
        m, j, g = self.vehicle.mass_kg, self.vehicle.inertia_kg_m2, self.vehicle.gravity_m_s2
        self._v = self._v + dt_s * (self._rot[:, 2] * wrench[0] / m - np.array([0, 0, g]))
        self._w = self._w + dt_s * (wrench[1:] - np.cross(self._w, j * self._w)) / j
        self._p = self._p + dt_s * self._v
        self._rot = self._rot @ so3_exp(self._w * dt_s)
        if self._p[2] <= self.stand_height_m:  # on its feet: the ground holds it
            self._p[2], self._v, self._w = self.stand_height_m, np.zeros(3), np.zeros(3)
            self._rot = rot_z(euler_zyx(self._rot)[0])
        self.clock_s += dt_s
        self._flew = True
        tilt = math.degrees(math.acos(min(1.0, float(self._rot[2, 2]))))
        if not np.all(np.isfinite(self._p)) or np.linalg.norm(self._v) > 20.0:
            raise PlantFailure(ExitStatus.DIVERGED, f"the body diverged while {what}")
        if tilt > 60.0:
            raise PlantFailure(ExitStatus.FELL, f"tilted {tilt:.0f} deg while {what}")
        self.sensing.tick(self._state())

    def rest(self, duration_s: float, what: str) -> None:
        for _ in range(round(duration_s / self.TIMING.control_tick_s)):
            self.actuate(np.zeros(self.rotors.count), self.TIMING.control_tick_s, what=what)

    def sample(self) -> BodyPose:
        self.history.append(self.truth())
        return self.history[-1]


def make_copter(
    params: MorphoGearParams,
    *,
    seed: int,
    disturbance: str = "default",
    sensor: str | PoseSensor = DEFAULT_SENSOR,
    scenario: Any = None,
    flight_controller: str = "cascaded",
    **ignored: Any,
) -> Copter:
    """The plant factory ``make_plant`` calls (``wind`` is ignored: it flies in still air)."""
    return Copter(params, seed, disturbance, sensor, scenario, flight_controller)


# --8<-- [end:plant]


def with_copter() -> Iterator[str]:
    """Plant ``copter`` for one test (the registry as before afterwards)."""
    # --8<-- [start:register-plant]
    register_plant(
        "copter",
        make_copter,
        declares=PlantCapabilities("copter", physics=True, flight=True),
        description="a 6-DOF rigid body on six rotors, walking as the kinematic plant",
    )
    # --8<-- [end:register-plant]
    yield "copter"
    roles.PLANTS.unregister("copter")


copter = pytest.fixture(with_copter, name="copter")


def _json(path: Path) -> dict[str, Any]:
    document: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return document


def test_the_copter_declares_physics_and_flight_before_it_is_built(copter):
    declared = plant_declares(copter)
    assert declared.physics and declared.flight and not declared.servos
    plant = make_plant(copter, DEFAULT_PARAMS, seed=0, disturbance="none", sensor="ideal")
    assert isinstance(plant, RotorPlant)
    assert plant.capabilities.flight and plant.capabilities.sensor == "ideal"


def test_a_mission_walks_flies_and_walks_on_it_from_the_cli(copter, tmp_path):
    out = tmp_path / "mission.json"
    assert main(["mission", "paper-barrier", "--sim", copter, "--json", str(out)]) == 0
    document = _json(out)
    assert document["status"] == "reached" and document["sim"] == copter
    assert document["modes_executed"] == ["walk", "fly", "walk"]
    assert document["flight_controller"] == "cascaded"


def test_a_mission_flies_it_on_rotors_from_the_api(copter):
    built: list[Any] = []
    options = MissionOptions(plant=copter, seed=1)
    result = run_mission(
        load_scenario("paper-barrier"), options, MissionHooks(on_plant=built.append)
    )
    assert result.status is ExitStatus.REACHED
    assert result.modes_executed == ["walk", "fly", "walk"]
    (plant,) = built
    assert max(p.z_m for p in plant.history) > 1.2  # over the 1.2 m wall
    tilts = [abs(p.pitch_rad) + abs(p.roll_rad) for p in plant.history]
    assert max(tilts) > 0.01  # a rigid body tilts to accelerate: no path played exactly


def test_the_flight_experiments_fly_it_from_the_cli(copter, tmp_path):
    out, table = tmp_path / "line.json", tmp_path / "table.json"
    argv = ["experiment", "flight-line", "--sim", copter, "--flight-controller", "cascaded"]
    assert main([*argv, "--jobs", "1", "--json", str(out)]) == 0
    document = _json(out)
    assert document["status"] == "reached" and document["sim"] == copter
    assert document["rmse_m"] < 0.05
    argv = ["experiment", "flight-table", "--sim", copter, "--flight-controller", "cascaded"]
    assert main([*argv, "--seeds", "1", "--jobs", "1", "--json", str(table)]) == 0
    rows = _json(table)["rows"]
    assert [row["experiment"] for row in rows] == ["flight-line", "flight-gusts", "flight-reach"]
    assert sum(row["crashes"] for row in rows) == 0


def test_the_flight_experiments_fly_it_from_the_api(copter):
    run = run_flight_experiment("flight-line", "cascaded", copter, 0)
    assert run.status is ExitStatus.REACHED and run.sim == copter
    assert run.metrics.rmse_m < 0.05 and run.metrics.rotor_out_of_limits == 0
    assert run.thrust_max_n == pytest.approx(2 * DEFAULT_PARAMS.weight_n / 6)
    with pytest.raises(ScenarioError, match="physics"):  # the kinematic plant does not fly
        run_flight_experiment("flight-line", "cascaded", "kinematic", 0)


def test_list_shows_the_plant_while_it_is_registered_and_not_after(capsys):
    built_ins = roles.PLANTS.names()
    with contextmanager(with_copter)() as name:
        assert main(["list", "simulator", "--json"]) == 0
        listing = json.loads(capsys.readouterr().out)["roles"]["simulator"]
        assert name in [entry["name"] for entry in listing]
    assert roles.PLANTS.names() == built_ins
