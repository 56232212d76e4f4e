"""MuJoCo digital twin of MorphoGear: model builder, actuators, state, safety, the walk loop,
the plant facade (:class:`~morphomove.sim.twin.plant.TwinPlant`), offscreen rendering.

Importing this package registers the plant kind ``"twin"`` with
:func:`morphomove.sim.registry.register_plant` (the registry imports it lazily), so
``--sim twin`` works for ``mission`` and ``experiment`` alike.
"""

from __future__ import annotations

from typing import Any

from morphomove.robot import MorphoGearParams
from morphomove.sim.calibration import resolve_calibration
from morphomove.sim.plant import Plant
from morphomove.sim.registry import register_plant
from morphomove.sim.sensors import DEFAULT_SENSOR, PoseSensor, scenario_sensor
from morphomove.sim.servo import ServoModel, resolve_servo
from morphomove.sim.twin.render import guard_gl
from morphomove.sim.wind import WindParams

guard_gl()  # before anything imports mujoco: a MUJOCO_GL without its libraries breaks the import

from morphomove.sim.twin.command_path import (  # noqa: E402
    DEFAULT_COMMAND_PATH,
    check_command_path,
)
from morphomove.sim.twin.contact import ContactSettings, contact_settings  # noqa: E402
from morphomove.sim.twin.imperfections import CAUSES, Imperfections  # noqa: E402
from morphomove.sim.twin.physics import TwinConfig  # noqa: E402
from morphomove.sim.twin.plant import TwinPlant  # noqa: E402 - imports mujoco, after guard_gl()


def make_twin_plant(
    params: MorphoGearParams,
    *,
    seed: int,
    disturbance: str = "default",
    sensor: str | PoseSensor = DEFAULT_SENSOR,
    scenario: Any = None,
    cause: str | None = None,
    flight_controller: str = "cascaded",
    wind: WindParams | None = None,
    servo: str | ServoModel | None = None,
    command_path: str | None = None,
    contact: ContactSettings | None = None,
) -> Plant:
    """Registry factory: a :class:`~morphomove.sim.twin.plant.TwinPlant` for ``scenario``.

    The scenario's obstacle boxes become static geoms and its world size sizes the ground;
    without a scenario the twin stands on an empty 8 x 4 m floor. ``cause`` (one of
    :data:`~morphomove.sim.twin.imperfections.CAUSES`): that imperfection of the level alone
    (:meth:`~morphomove.sim.twin.imperfections.Imperfections.only`). ``flight_controller``:
    the registered flight controller its flights use. ``wind``: the wind it flies in, in
    place of the level's (:meth:`~morphomove.sim.twin.imperfections.Imperfections.with_wind`).
    ``servo``: the joint servos (a name of ``roles.SERVOS`` or a
    :class:`~morphomove.sim.servo.ServoModel`); ``None``: the scenario's ``simulator.servo``
    (:func:`~morphomove.sim.servo.resolve_servo`), the MX-106 without a scenario.
    ``contact``: the MuJoCo contact and solver options; ``None``: the scenario's
    ``simulator.contact`` (:func:`~morphomove.sim.twin.contact.contact_settings`).
    ``command_path``: ``stack`` or ``ideal`` (:mod:`~morphomove.sim.twin.command_path`);
    ``None``: the scenario's ``simulator.command_path``, ``stack`` without a scenario.

    Raises
    ------
    ValueError
        An unknown ``command_path``.
    """
    the_servo = resolve_servo(servo, scenario)
    simulator = getattr(getattr(scenario, "spec", None), "simulator", None)
    path = command_path or getattr(simulator, "command_path", DEFAULT_COMMAND_PATH)
    config = TwinConfig(command_path=check_command_path(str(path)))
    boxes: tuple[Any, ...] = ()
    size: tuple[float, float, float] = (8.0, 4.0, 3.0)
    if scenario is not None:
        boxes = tuple(scenario.boxes)
        size = tuple(scenario.spec.world.size_m)
    zeros = resolve_calibration(None, scenario)  # simulator.calibration
    only = (
        Imperfections.level(disturbance, the_servo, zeros)
        if cause is None
        else Imperfections.only_causes(tuple(cause.split("+")), disturbance, the_servo, zeros)
    )
    if wind is not None:
        only = only.with_wind(wind)
    plant = TwinPlant(
        params,
        boxes,
        size,
        seed=seed,
        disturbance=disturbance,
        sensor=scenario_sensor(sensor, scenario),
        imperfections=only,
        flight_controller=flight_controller,
        servo=the_servo,
        config=config,
    )
    plant.set_contact(contact or contact_settings(scenario))
    return plant


register_plant("twin", make_twin_plant, CAUSES, replace=True)  # the built-in, now loaded
