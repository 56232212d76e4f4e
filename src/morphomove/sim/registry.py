"""Plant factory: the one place that maps ``--sim NAME`` onto a :class:`~.plant.Plant`.

``make_plant("kinematic", params, seed=0, disturbance="default", sensor="mocap")`` builds the
kinematic plant sensing with motion capture (:mod:`morphomove.sim.sensors`);
other plants (the MuJoCo twin, ``"twin"``) register themselves with :func:`register_plant`, or
are imported lazily from :data:`LAZY_MODULES` the first time they are asked for, so that the
cores never import MuJoCo. Every factory builds its plant from the ``params`` it is given, so a
plant walks with the robot's nominal sub-step duration ``params.walk_substep_time_s``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

import numpy as np

from morphomove.control.base import flight_controller_names
from morphomove.errors import ScenarioError
from morphomove.robot import MorphoGearParams
from morphomove.sim.hardware import LEVELS
from morphomove.sim.kinematic import SLIP_CAUSES, KinematicPlant, SlipModel
from morphomove.sim.plant import Plant
from morphomove.sim.sensors import DEFAULT_SENSOR, PoseSensor, make_sensor

PlantFactory = Callable[..., Plant]
"""``factory(params, *, seed: int, disturbance: str, sensor: str | PoseSensor, scenario=None,
cause: str | None = None, flight_controller: str = "cascaded") -> Plant``; ``cause`` is one of
the kind's :func:`plant_causes` and ``flight_controller`` a registered flight controller
(:func:`~morphomove.control.base.flight_controller_names`), both checked by :func:`make_plant`
before the factory is called; a plant whose flights need no controller ignores it."""

DISTURBANCES = LEVELS
"""The ``disturbance`` levels every plant accepts, ``("none", "default", "rough")``: the levels
of :mod:`morphomove.sim.hardware` (``none`` the ideal plant, ``default`` the nominal hardware,
``rough`` its documented worst case). The
kinematic plant maps them onto :meth:`~morphomove.sim.kinematic.SlipModel.level`, the twin onto
:meth:`~morphomove.sim.twin.imperfections.Imperfections.level`."""

DEFAULT_FLIGHT_CONTROLLER = "cascaded"
"""The flight controller a plant flies with when none is named (``controller.flight``)."""

_REGISTRY: dict[str, PlantFactory] = {}
_CAUSES: dict[str, tuple[str, ...]] = {}

LAZY_MODULES: dict[str, str] = {"twin": "morphomove.sim.twin"}
"""Modules imported on first use of a kind; importing them must call :func:`register_plant`."""


def register_plant(kind: str, factory: PlantFactory, causes: tuple[str, ...] = ()) -> None:
    """Make ``kind`` available to :func:`make_plant` (a later registration replaces one).

    ``causes``: the names of the plant's disturbance causes, each of which the factory can turn
    on alone (``cause=``) for an ablation; empty: the plant offers no such selection.
    """
    _REGISTRY[kind] = factory
    _CAUSES[kind] = tuple(causes)


def _registered(kind: str) -> PlantFactory:
    """The factory of ``kind``, importing a lazy module first (:data:`LAZY_MODULES`).

    Raises
    ------
    ScenarioError
        Unknown ``kind`` (key ``sim``).
    """
    if kind not in _REGISTRY and kind in LAZY_MODULES:
        importlib.import_module(LAZY_MODULES[kind])
    if kind not in _REGISTRY:
        raise ScenarioError(
            f"unknown simulator {kind!r}; choose one of {', '.join(plant_kinds())}", "sim"
        )
    return _REGISTRY[kind]


def plant_causes(kind: str) -> tuple[str, ...]:
    """The disturbance causes plant ``kind`` can turn on alone (``make_plant(..., cause=)``).

    Raises
    ------
    ScenarioError
        Unknown ``kind``.
    """
    _registered(kind)
    return _CAUSES[kind]


def plant_kinds() -> list[str]:
    """Names accepted by :func:`make_plant` (registered or lazily importable)."""
    return sorted(set(_REGISTRY) | set(LAZY_MODULES))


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
) -> Plant:
    """Build a plant of ``kind`` ("kinematic", "twin", ...) sensing with ``sensor`` (a name of
    :func:`~morphomove.sim.sensors.sensor_names` or a sensor object), flying with the
    registered flight controller ``flight_controller`` (the twin; the kinematic plant flies its
    paths exactly and needs none).

    ``cause`` (one of :func:`plant_causes` of ``kind``) turns on that disturbance cause of the
    ``disturbance`` level alone, every other one off (an ablation); ``None``: all of them.

    Raises
    ------
    ScenarioError
        Unknown ``kind``, ``disturbance``, ``sensor``, ``cause`` or ``flight_controller`` (key
        ``controller.flight``), or a negative ``seed`` (CLI exit 2).
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        # numpy's default_rng would refuse it later with a bare ValueError (CLI exit 1)
        raise ScenarioError(f"must be a non-negative integer, got {seed!r}", "seed")
    if disturbance not in DISTURBANCES:
        raise ScenarioError(
            f"unknown disturbance {disturbance!r}; choose one of {', '.join(DISTURBANCES)}",
            "disturbance",
        )
    make_sensor(sensor)  # an unknown name fails here, on key "sensor", before any building
    check_flight_controller(flight_controller)
    factory = _registered(kind)
    only: dict[str, str] = {}  # a factory is called with ``cause`` only when one is asked for
    if cause is not None:
        causes = _CAUSES[kind]
        if cause not in causes:
            offered = ", ".join(causes) if causes else "none"
            raise ScenarioError(
                f"the {kind} plant has no disturbance cause {cause!r}; its causes: {offered}",
                "cause",
            )
        only["cause"] = cause
    return factory(
        params,
        seed=seed,
        disturbance=disturbance,
        sensor=sensor,
        scenario=scenario,
        flight_controller=flight_controller,
        **only,
    )


def check_flight_controller(name: str, key: str = "controller.flight") -> None:
    """Check that ``name`` is a registered flight controller.

    Raises
    ------
    ScenarioError
        On ``key`` for an unknown name, listing the registered ones (CLI exit 2).
    """
    importlib.import_module("morphomove.control")  # registers the built-in controllers
    names = flight_controller_names()
    if name not in names:
        raise ScenarioError(
            f"unknown flight controller {name!r}; choose one of {', '.join(names)}", key
        )


def _kinematic_factory(
    params: MorphoGearParams,
    *,
    seed: int,
    disturbance: str = "default",
    sensor: str | PoseSensor = DEFAULT_SENSOR,
    scenario: Any = None,
    cause: str | None = None,
    flight_controller: str = DEFAULT_FLIGHT_CONTROLLER,
) -> Plant:
    # flight_controller: the kinematic plant flies its paths exactly, with no controller
    slip = SlipModel.level(disturbance) if cause is None else SlipModel.only(cause, disturbance)
    if scenario is None:
        return KinematicPlant(params, rng=np.random.default_rng(seed), slip=slip, sensor=sensor)
    return KinematicPlant(  # the body centre must stay out of the scenario's boxes
        params,
        rng=np.random.default_rng(seed),
        slip=slip,
        obstacles=tuple(scenario.boxes),
        walk_check_height_m=0.5 * scenario.spec.world.resolution_m,  # a ground cell's centre
        sensor=sensor,
    )


register_plant("kinematic", _kinematic_factory, tuple(SLIP_CAUSES))
