"""The command line's shared options: argparse types that check a value against its registry
(exit 2 naming the option, with the one unknown-name message), the option groups that several
sub-commands add, and the check of every output path before any work.

A type reads the role's registry in :mod:`morphomove.roles` (built-ins by ``"module:attribute"``),
so building a parser or checking a name imports no implementation.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

from morphomove import roles
from morphomove.cli.counts import LIVE_PORT_DEFAULT as LIVE_PORT_DEFAULT
from morphomove.cli.counts import MAX_JOBS as MAX_JOBS
from morphomove.cli.counts import MAX_PORT as MAX_PORT
from morphomove.cli.counts import MAX_RANDOM_WORLDS as MAX_RANDOM_WORLDS
from morphomove.cli.counts import MAX_SEEDS as MAX_SEEDS
from morphomove.cli.counts import add_live_options as add_live_options
from morphomove.cli.counts import int_between as int_between
from morphomove.cli.counts import jobs_count as jobs_count
from morphomove.cli.counts import live_port as live_port
from morphomove.cli.counts import port_number as port_number
from morphomove.cli.counts import random_worlds_count as random_worlds_count
from morphomove.cli.counts import seeds_count as seeds_count
from morphomove.cli.output_paths import IN_PLACE_OPTIONS as IN_PLACE_OPTIONS
from morphomove.cli.output_paths import OUTPUT_SUFFIXES as OUTPUT_SUFFIXES
from morphomove.cli.output_paths import check_output_paths as check_output_paths
from morphomove.errors import ScenarioError
from morphomove.registry import Registry


def non_negative_int(text: str) -> int:
    """argparse ``type``: an integer >= 0 (``--seed``, ``--random``); else exit 2 naming the option.

    Seeds feed :func:`numpy.random.default_rng`, which refuses negative integers; catching them
    here turns a late ``ValueError`` (exit 1) into a usage error (exit 2).
    """
    return int_at_least(0)(text)


def positive_int(text: str) -> int:
    """argparse ``type``: an integer >= 1 (``--seeds``)."""
    return int_at_least(1)(text)


def int_at_least(minimum: int, why: str = "") -> Callable[[str], int]:
    """An argparse ``type`` accepting integers ``>= minimum``; ``why`` is added to the message.

    argparse reports an :class:`argparse.ArgumentTypeError` as
    ``argument --NAME: <message>`` with exit code 2, so the option is always named.
    """

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(
                f"must be an integer >= {minimum}{reason}, got {value}"
            )
        return value

    parse.__name__ = f"int_at_least_{minimum}"
    return parse


def non_negative_float(text: str) -> float:
    """argparse ``type``: a finite number >= 0 (``plan --clearance-m``); else exit 2 naming the
    option."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


def positive_float(text: str) -> float:
    """argparse ``type``: a finite number > 0; else exit 2 naming the option."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def finite_float(text: str) -> float:
    """argparse ``type``: a finite number (an angle, an offset); else exit 2 naming the
    option."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


HORIZON_MIN = 2
"""Smallest usable MPC horizon: the paper applies two sub-steps (one per diagonal pair) per gait
cycle, and the follower applies the first two of the N predicted ones, so N = 1 would only ever
step pair 0 and could not walk."""

_horizon_at_least_two = int_at_least(
    HORIZON_MIN, "the paper applies two sub-steps, one per diagonal pair, per gait cycle"
)


def horizon_int(text: str) -> int:
    """argparse ``type`` of ``--horizon``: an integer >= :data:`HORIZON_MIN` within the
    scenario file's ``controller.horizon`` range
    (:data:`morphomove.world.schema.HORIZON_RANGE`; a horizon of 500 would run for hours)."""
    from morphomove.world.schema import HORIZON_RANGE  # loads pydantic: only when given

    value = _horizon_at_least_two(text)
    problem = HORIZON_RANGE.problem(value)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return value


def registered_in(registry: Registry[Any], text: str) -> str:
    """``text`` if ``registry`` has that name, else argparse's usage error (exit 2 naming the
    option) with the registry's unknown-name message; imports no implementation."""
    if text not in registry:
        raise argparse.ArgumentTypeError(registry.unknown(text))
    return text


def plant_kind(text: str) -> str:
    """argparse ``type`` of ``--sim``: a plant kind (``roles.PLANTS``)."""
    return registered_in(roles.PLANTS, text)


def sensor_name(text: str) -> str:
    """argparse ``type`` of ``--sensor``: a sensor (``roles.SENSORS``)."""
    return registered_in(roles.SENSORS, text)


def disturbance_name(text: str) -> str:
    """argparse ``type`` of ``--disturbance``: a disturbance profile (``roles.DISTURBANCES``)."""
    return registered_in(roles.DISTURBANCES, text)


def planner_name(text: str) -> str:
    """argparse ``type`` of ``--objective`` (``plan``, ``mission``): a planner
    (``roles.PLANNERS``)."""
    return registered_in(roles.PLANNERS, text)


def walk_controller(text: str) -> str:
    """argparse ``type`` of ``--controller``: a walk controller (``roles.WALK_CONTROLLERS``)."""
    return registered_in(roles.WALK_CONTROLLERS, text)


def flight_controller(text: str) -> str:
    """argparse ``type`` of ``--flight-controller``: a flight controller
    (``roles.FLIGHT_CONTROLLERS``)."""
    return registered_in(roles.FLIGHT_CONTROLLERS, text)


def add_flight_controller_option(parser: argparse.ArgumentParser, help_default: str) -> None:
    """``--flight-controller NAME`` (``mission``, ``experiment``): the flight controller of the
    twin's flights (:func:`flight_controller`); ``help_default`` says what ``None`` means."""
    parser.add_argument(
        "--flight-controller",
        type=flight_controller,
        default=None,
        metavar="NAME",
        help=f"flight controller: cascaded, mpc or another registered one ({help_default})",
    )


def add_scenario_argument(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    """The ``SCENARIO`` argument: a YAML file or a built-in name; optional when ``default``."""
    if default is None:
        parser.add_argument(
            "scenario", metavar="SCENARIO", help="scenario YAML file or built-in name"
        )
    else:
        parser.add_argument(
            "scenario",
            metavar="SCENARIO",
            nargs="?",
            default=default,
            help=f"scenario YAML file or built-in name (default {default})",
        )


def add_objective_option(parser: argparse.ArgumentParser) -> None:
    """``--objective NAME`` (``plan``, ``mission``): the planner (:func:`planner_name`)."""
    parser.add_argument(
        "--objective",
        type=planner_name,
        default=None,
        help="planner: paper, energy, time, distance or another registered one (default: the "
        "scenario's planner.objective)",
    )


def add_plant_options(
    parser: argparse.ArgumentParser, default_sim: str, sim_help: str | None = None
) -> None:
    """The options ``mission`` and ``experiment`` share: ``--sim``, ``--seed``,
    ``--disturbance``, ``--sensor`` and ``--horizon``, each checked by its argparse type (exit 2
    naming the option before any work). ``sim_help`` replaces the help of ``--sim``.

    ``--disturbance`` and ``--sensor`` default to ``None``: the scenario's ``simulator:``
    section (``mission``), or its defaults (``experiment``: ``default``, ``mocap``)."""
    parser.add_argument(
        "--sim",
        type=plant_kind,
        default=default_sim,
        help=sim_help or f"plant: kinematic or twin ({default_sim})",
    )
    parser.add_argument(
        "--seed", type=non_negative_int, default=0, help="seed of the plant's disturbance (0)"
    )
    parser.add_argument(
        "--disturbance",
        type=disturbance_name,
        default="default",
        metavar="{" + ",".join(roles.DISTURBANCES.names()) + "}",
        help="hardware imperfections of the plant (default: default): none, the ideal plant; "
        "default, the nominal robot (servo gain, zero offsets, backlash, latency, tolerances, "
        "foot friction, rotor lag); rough, their worst case, with wind",
    )
    parser.set_defaults(disturbance=None)  # None: the scenario's simulator.disturbance
    parser.add_argument(
        "--sensor",
        type=sensor_name,
        default=None,
        help="what the robot measures of itself: ideal (the simulator's truth), mocap (motion "
        "capture and IMU) or onboard (IMU and leg odometry) (default: the scenario's "
        "simulator.sensor, mocap)",
    )
    parser.add_argument(
        "--horizon",
        type=horizon_int,
        default=None,
        help="MPC horizon N, 2 to 50 (default: the scenario's controller.horizon, 3)",
    )


SET_HELP = (
    "set scenario key KEY to VALUE, as a scenario file or a sweep spec would (the dotted keys "
    "of a sweep: controller.horizon=5, planner.inflation_m=0.1, simulator.sensor=onboard, "
    "'world.obstacles=[]'); VALUE is YAML (5, 0.1, true, null, [1, 2], {a: 1}, text; it may "
    "hold '='); repeatable, each key once; checked by the scenario's schema before any work"
)
"""The help of ``--set`` (``mission``, ``experiment``, ``sweep``; each command adds what it
applies to)."""


OPTION_KEYS = {
    "horizon": "controller.horizon",
    "sensor": "simulator.sensor",
    "disturbance": "simulator.disturbance",
    "objective": "planner.objective",
    "flight_controller": "controller.flight",
    "penalise": "controller.penalise",
}
"""The options that set a scenario key themselves (``dest``: key): a command refuses ``--set``
of that key while the option is given too (:func:`set_overrides`)."""


def set_assignment(text: str) -> tuple[str, Any]:
    """argparse ``type`` of ``--set``: ``KEY=VALUE`` as a ``(dotted key, value)`` override,
    the value read as YAML (:func:`morphomove.world.overrides.parse_assignment`); a text with
    no ``=``, an empty key part or a value that is not YAML is exit 2 naming ``--set``."""
    from morphomove.world.overrides import parse_assignment  # loads YAML: only when given

    try:
        return parse_assignment(text)
    except ScenarioError as exc:
        message = str(exc).removeprefix("--set: ")
        raise argparse.ArgumentTypeError(message) from None


def add_set_option(parser: argparse.ArgumentParser, applies_to: str) -> None:
    """``--set KEY=VALUE`` (repeatable; :data:`SET_HELP`); ``applies_to`` says what to."""
    parser.add_argument(
        "--set",
        dest="sets",
        type=set_assignment,
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help=f"{SET_HELP}; {applies_to}",
    )


def set_overrides(
    args: argparse.Namespace, shadowed: dict[str, str] | None = None
) -> tuple[tuple[str, Any], ...]:
    """The ``--set`` overrides of ``args``, each key once
    (:func:`~morphomove.world.overrides.checked_assignments`).

    ``shadowed`` maps an option's ``dest`` to the scenario key it sets (``{"horizon":
    "controller.horizon"}``): a ``--set`` of that key (or of a section holding it) while the
    option is given too is refused, so no run depends on which of the two wins.

    Raises
    ------
    ScenarioError
        (exit 2) On ``--set KEY``, for a key given twice or also given by its option.
    """
    if not getattr(args, "sets", None):
        return ()
    from morphomove.world.overrides import checked_assignments, overlapping

    sets = checked_assignments(args.sets)
    for dest, key in (shadowed or {}).items():
        if getattr(args, dest, None) is None:
            continue
        for set_key, _ in sets:
            if overlapping(set_key, key):
                flag = "--" + dest.replace("_", "-")
                raise ScenarioError(f"{key} is also set by {flag}; give one", f"--set {set_key}")
    return sets


def backend_name(text: str) -> str:
    """argparse ``type`` of ``--backend``: a batch backend (``roles.BACKENDS``)."""
    return registered_in(roles.BACKENDS, text)


def add_batch_options(parser: argparse.ArgumentParser) -> None:
    """The options of the commands that run batches (``experiment paper-table`` and
    ``ablation``, ``compare``, ``sweep``): ``--jobs``, ``--backend`` and ``--address``
    (:mod:`morphomove.batch.backends`)."""
    parser.add_argument(
        "--jobs",
        type=jobs_count,
        default=None,
        metavar="N",
        help=f"trials at once, 1 to {MAX_JOBS} (default: all cores; 1: in this process, no "
        "pool); the local cluster's size with --backend ray or dask and no --address",
    )
    parser.add_argument(
        "--backend",
        type=backend_name,
        default="local",
        help="where the trials run: local (processes on this machine, the default), ray or dask "
        "(the 'ray' / 'dask' extras; a local cluster unless --address)",
    )
    parser.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="a running cluster: Ray (auto, host:6379, ray://host:10001) or Dask scheduler "
        "(tcp://host:8786)",
    )
