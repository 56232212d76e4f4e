"""The ``kinematic`` plant's factory: :class:`~morphomove.sim.kinematic.KinematicPlant` built
for :func:`~morphomove.sim.registry.make_plant`.

Registered in ``roles.PLANTS`` by ``"module:attribute"``, so the plant registry
(:mod:`morphomove.sim.registry`) imports neither the kinematic plant nor the stepping model
behind it (CasADi) until a kinematic plant is built or its causes are asked for; importing this
module registers the factory with its slip causes (:data:`~morphomove.sim.kinematic.SLIP_CAUSES`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from morphomove.robot import MorphoGearParams
from morphomove.sim.calibration import resolve_calibration
from morphomove.sim.kinematic import SLIP_CAUSES, KinematicPlant, SlipModel
from morphomove.sim.plant import Plant, PlantCapabilities
from morphomove.sim.registry import DEFAULT_FLIGHT_CONTROLLER, register_plant
from morphomove.sim.sensors import DEFAULT_SENSOR, PoseSensor, scenario_sensor
from morphomove.sim.servo import ServoModel, resolve_servo
from morphomove.sim.wind import WindParams


def make_kinematic_plant(
    params: MorphoGearParams,
    *,
    seed: int,
    disturbance: str = "default",
    sensor: str | PoseSensor = DEFAULT_SENSOR,
    scenario: Any = None,
    cause: str | None = None,
    flight_controller: str = DEFAULT_FLIGHT_CONTROLLER,
    wind: WindParams | None = None,
    servo: str | ServoModel | None = None,
    calibration: str | None = None,
) -> Plant:
    """The kinematic plant of ``params`` with the slip of level ``disturbance`` (or of its
    ``cause`` alone) on the joint servo ``servo`` (its backlash; ``None``: the scenario's
    ``simulator.servo``, :func:`~morphomove.sim.servo.resolve_servo`) with the servo zeros of
    ``calibration`` (``None``: the scenario's ``simulator.calibration``,
    :func:`~morphomove.sim.calibration.resolve_calibration`), seeded with ``seed``; with a
    ``scenario``, its boxes keep the body centre out. ``flight_controller`` and ``wind`` are
    ignored: the kinematic plant flies its paths exactly."""
    model = resolve_servo(servo, scenario)
    zeros = resolve_calibration(calibration, scenario)
    slip = (
        SlipModel.level(disturbance, model, zeros)
        if cause is None
        else SlipModel.only(cause, disturbance, model, zeros)
    )
    if scenario is None:
        return KinematicPlant(params, rng=np.random.default_rng(seed), slip=slip, sensor=sensor)
    return KinematicPlant(  # the body centre must stay out of the scenario's boxes
        params,
        rng=np.random.default_rng(seed),
        slip=slip,
        obstacles=tuple(scenario.boxes),
        walk_check_height_m=0.5 * scenario.spec.world.resolution_m,  # a ground cell's centre
        sensor=scenario_sensor(sensor, scenario),
    )


register_plant(
    "kinematic",
    make_kinematic_plant,
    tuple(SLIP_CAUSES),
    declares=PlantCapabilities("kinematic"),
    replace=True,  # the built-in's lazy entry, now the factory itself
)
