"""Plant factory: the one place that maps ``--sim NAME`` onto a :class:`~.plant.Plant`.

``make_plant("kinematic", params, seed=0, disturbance="default", sensor="mocap")`` builds the
kinematic plant sensing with motion capture (:mod:`morphomove.sim.sensors`);
other plants register with :func:`register_plant`. The built-ins, the kinematic plant
(:mod:`morphomove.sim.kinematic_plant`) and the MuJoCo twin (``"twin"``), are registered by
``"module:attribute"`` and imported the first time they are asked for, so that asking a kind's
declared capabilities (:func:`plant_declares`) loads neither CasADi nor MuJoCo. Every factory
builds its plant from the ``params`` it is given, so a plant walks with the robot's nominal
sub-step duration ``params.walk_substep_time_s``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from morphomove import roles
from morphomove.control.base import check_flight_controller
from morphomove.errors import ScenarioError
from morphomove.registry import Registry, unknown_name_message
from morphomove.robot import MorphoGearParams
from morphomove.sim.hardware import LEVELS
from morphomove.sim.plant import Plant, PlantCapabilities
from morphomove.sim.sensors import DEFAULT_SENSOR, PoseSensor, make_sensor
from morphomove.sim.servo import ServoModel
from morphomove.sim.wind import WindParams

PlantFactory = Callable[..., Plant]
"""``factory(params, *, seed: int, disturbance: str, sensor: str | PoseSensor, scenario=None,
cause: str | None = None, flight_controller: str = "cascaded") -> Plant``; ``cause`` is one of
the kind's :func:`plant_causes` and ``flight_controller`` a registered flight controller
(:func:`~morphomove.control.base.flight_controller_names`), both checked by :func:`make_plant`
before the factory is called; a plant whose flights need no controller ignores it. ``wind``
and ``servo`` (a name of ``roles.SERVOS`` or a :class:`~morphomove.sim.servo.ServoModel`)
are passed only when given."""

DISTURBANCES = LEVELS
"""The ``disturbance`` levels every plant accepts, ``("none", "default", "rough")``: the levels
of :mod:`morphomove.sim.hardware` (``none`` the ideal plant, ``default`` the nominal hardware,
``rough`` its documented worst case). The
kinematic plant maps them onto :meth:`~morphomove.sim.kinematic.SlipModel.level`, the twin onto
:meth:`~morphomove.sim.twin.imperfections.Imperfections.level`."""

DEFAULT_FLIGHT_CONTROLLER = "cascaded"
"""The flight controller a plant flies with when none is named (``controller.flight``)."""

_REGISTRY: Registry[PlantFactory] = roles.PLANTS
"""Plant kinds, each imported on first use (importing ``kinematic``'s module,
:mod:`morphomove.sim.kinematic_plant`, or ``twin``'s registers its causes)."""
_CAUSES: dict[str, tuple[str, ...]] = {}
_DECLARES: dict[str, PlantCapabilities] = {
    "kinematic": PlantCapabilities("kinematic"),
    "twin": PlantCapabilities(
        "twin", renders=True, physics=True, flight=True, servos=True, realtime=False
    ),
}


def register_plant(
    kind: str,
    factory: PlantFactory | str,
    causes: tuple[str, ...] = (),
    *,
    declares: PlantCapabilities | None = None,
    description: str = "",
    replace: bool = False,
) -> None:
    """Make ``kind`` available to :func:`make_plant` (a later registration replaces one, a
    built-in only with ``replace=True``):
    ``factory``, or its ``"module:attribute"`` (imported on first use; the module may register
    the plant's causes itself, as ``twin`` does).

    ``causes``: the names of the plant's disturbance causes, each of which the factory can turn
    on alone (``cause=``) for an ablation; empty: the plant offers no such selection.
    ``declares``: what the kind is before it is built (physics, flight, servos, real time,
    renders; :func:`plant_declares`); ``None`` keeps an earlier declaration, else none.
    """
    _REGISTRY.register(kind, factory, description, replace=replace)  # "" keeps the line
    _CAUSES[kind] = tuple(causes)
    if declares is not None:
        _DECLARES[kind] = dataclasses.replace(declares, name=kind)
    else:
        _DECLARES.setdefault(kind, PlantCapabilities(kind))


def unregister_plant(kind: str) -> None:
    """Forget plant ``kind`` with its causes and declaration (a test's or a plug-in's own
    kind); an unknown kind is no error."""
    _REGISTRY.unregister(kind)
    _CAUSES.pop(kind, None)
    _DECLARES.pop(kind, None)


@contextmanager
def registered_plant(
    kind: str,
    factory: PlantFactory | str,
    causes: tuple[str, ...] = (),
    *,
    declares: PlantCapabilities | None = None,
    description: str = "",
) -> Iterator[None]:
    """In the block, plant ``kind`` is registered as :func:`register_plant` does; after it,
    the registry, the causes and the declarations are as they were (the earlier plant of that
    name, or none)."""
    had = kind in _REGISTRY
    before = (
        (_REGISTRY.find(kind), _REGISTRY.describe(kind), _CAUSES.get(kind), _DECLARES.get(kind))
        if had
        else None
    )
    register_plant(kind, factory, causes, declares=declares, description=description, replace=True)
    try:
        yield
    finally:
        unregister_plant(kind)
        if before is not None:
            entry, text, old_causes, old_declares = before
            assert entry is not None
            _REGISTRY.register(kind, entry, text, replace=True)
            if old_causes is not None:
                _CAUSES[kind] = old_causes
            if old_declares is not None:
                _DECLARES[kind] = old_declares


def plant_declares(kind: str) -> PlantCapabilities:
    """What plant ``kind`` declares before it is built (physics, flight, servos, real time,
    renders), importing nothing: ask this instead of comparing a plant's name.

    Raises
    ------
    ScenarioError
        Unknown ``kind`` (key ``sim``).
    """
    _REGISTRY.check(kind)
    return _DECLARES.get(kind, PlantCapabilities(kind))


def plant_kinds_with(**flags: bool) -> list[str]:
    """The plant kinds whose declaration has every given flag (``flight=True``)."""
    out = []
    for kind in plant_kinds():
        declared = plant_declares(kind)
        if all(getattr(declared, flag) == want for flag, want in flags.items()):
            out.append(kind)
    return out


def _registered(kind: str) -> PlantFactory:
    """The factory of ``kind``, imported on first use.

    Raises
    ------
    ScenarioError
        Unknown ``kind`` (key ``sim``).
    """
    return _REGISTRY.get(kind)


def plant_causes(kind: str) -> tuple[str, ...]:
    """The disturbance causes plant ``kind`` can turn on alone (``make_plant(..., cause=)``).

    Raises
    ------
    ScenarioError
        Unknown ``kind``.
    """
    _registered(kind)
    return _CAUSES.get(kind, ())


def plant_kinds() -> list[str]:
    """Names accepted by :func:`make_plant`, sorted."""
    return _REGISTRY.names()


def make_plant(
    kind: str,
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
) -> Plant:
    """Build a plant of ``kind`` ("kinematic", "twin", ...) sensing with ``sensor`` (a name of
    :func:`~morphomove.sim.sensors.sensor_names` or a sensor object), flying with the
    registered flight controller ``flight_controller`` (the twin; the kinematic plant flies its
    paths exactly and needs none).

    ``cause`` (one of :func:`plant_causes` of ``kind``) turns on that disturbance cause of the
    ``disturbance`` level alone, every other one off (an ablation); ``None``: all of them.
    ``wind``: the wind to fly in, replacing the level's (passed to the factory only when given;
    a plant without flight physics ignores it). ``servo``: the joint servos (a name of
    ``roles.SERVOS`` or a :class:`~morphomove.sim.servo.ServoModel`), passed to the factory
    only when given; without it a plant takes the scenario's ``simulator.servo``
    (:func:`~morphomove.sim.servo.resolve_servo`).

    Raises
    ------
    ScenarioError
        Unknown ``kind``, ``disturbance``, ``sensor``, ``cause``, ``servo`` or
        ``flight_controller`` (key ``controller.flight``), or a negative ``seed`` (CLI exit 2).
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        # numpy's default_rng would refuse it later with a bare ValueError (CLI exit 1)
        raise ScenarioError(f"must be a non-negative integer, got {seed!r}", "seed")
    roles.DISTURBANCES.check(disturbance, "disturbance")
    make_sensor(sensor)  # an unknown name fails here, on key "sensor", before any building
    check_flight_controller(flight_controller)
    factory = _registered(kind)
    only: dict[str, str] = {}  # a factory is called with ``cause`` only when one is asked for
    if cause is not None:
        causes = _CAUSES.get(kind, ())
        if any(c not in causes for c in cause.split("+")):  # several: joined by "+"
            raise ScenarioError(
                unknown_name_message(f"disturbance cause of the {kind} plant", cause, causes),
                "cause",
            )
        only["cause"] = cause
    extra: dict[str, Any] = {} if wind is None else {"wind": wind}
    if servo is not None:
        if isinstance(servo, str):
            roles.SERVOS.check(servo, "servo")  # before any building, like the sensor
        extra["servo"] = servo
    return factory(
        params,
        seed=seed,
        disturbance=disturbance,
        sensor=sensor,
        scenario=scenario,
        flight_controller=flight_controller,
        **only,
        **extra,
    )
