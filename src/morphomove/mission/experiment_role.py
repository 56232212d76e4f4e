"""The experiment role: what ``morphomove experiment NAME`` runs (:class:`Experiment`) and the
registry of them (:data:`morphomove.roles.EXPERIMENTS`).

An experiment is a small object: its ``name``, whether it needs a plant that declares flight
(``needs_flight``: :func:`morphomove.sim.registry.plant_declares`), whether ``--record`` can
record its runs (``records``), the options it refuses (:meth:`~Experiment.check`), the trial
specs it submits to the one batch runner (:meth:`~Experiment.trials`: ``TrialSpec`` objects of
:mod:`morphomove.batch.trial`, one layer up), a progress line per finished trial
(:meth:`~Experiment.progress`) and how it summarises the results into its text and JSON
(:meth:`~Experiment.summarise`, an :class:`ExperimentOutput`). Adding one is one object and one
:func:`register_experiment` call; the command line dispatches through the registry.

The built-ins (:mod:`morphomove.batch.experiments`) are registered here by
``"module:attribute"``, each with one line, so that listing them imports none of them.

Mission layer: imports only the base layer and the plant registry (light).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from morphomove import roles
from morphomove.errors import ScenarioError
from morphomove.registry import Registry
from morphomove.sim.registry import plant_declares, plant_kinds_with

_EXPERIMENTS: Registry[Any] = roles.EXPERIMENTS

FLIGHT_EXPERIMENT_NAMES = ("flight-line", "flight-gusts", "flight-reach")
"""The flight experiments registered here (the paths of
:data:`morphomove.mission.experiments.FLIGHT_PATHS`; a test keeps the two equal)."""


@dataclass(frozen=True)
class ExperimentOptions:
    """What ``morphomove experiment NAME`` was asked for (``None``: not given).

    Attributes
    ----------
    name : the experiment
    sim : the plant kind (the command's default filled in)
    seed : the seed of a single run; the first seed of a table
    seeds : how many seeds a table runs
    disturbance, sensor : the plant's level and sensor (``None``: ``default``, ``mocap``)
    controller : the one walk controller to run (``None``: the experiment's own)
    flight_controller : the one flight controller to fly (``None``: every registered one)
    causes : disturbance causes (``--cause``, repeatable)
    overrides : ``(dotted key, value)`` of the walk's ``controller:`` section
    plot : whether a figure is asked for (``--plot``)
    """

    name: str
    sim: str
    seed: int = 0
    seeds: int = 10
    disturbance: str | None = None
    sensor: str | None = None
    controller: str | None = None
    flight_controller: str | None = None
    causes: tuple[str, ...] | None = None
    overrides: tuple[tuple[str, Any], ...] = ()
    plot: bool = False


@dataclass(frozen=True, eq=False)
class ExperimentOutput:
    """What an experiment gives from its results.

    Attributes
    ----------
    text : the summary printed to stdout
    document : the ``--json`` document (the command adds ``schema_version``)
    runs : the runs a figure shows and ``--record`` records
    plot : writes the figure to a path (``None``: the walks' figure of ``runs``)
    """

    text: str
    document: dict[str, Any]
    runs: Sequence[Any] = ()
    plot: Callable[[str], None] | None = None


class Experiment(Protocol):
    """One experiment of ``morphomove experiment`` (module docstring). The attributes are
    read-only, so a frozen dataclass (as the built-ins are) satisfies the protocol."""

    @property
    def name(self) -> str:
        """The experiment's registered name (``morphomove experiment NAME``)."""
        ...

    @property
    def needs_flight(self) -> bool:
        """Whether it needs a plant that declares ``flight``."""
        ...

    @property
    def records(self) -> bool:
        """Whether ``--record`` can record its runs."""
        ...

    def check(self, options: ExperimentOptions) -> None:
        """Refuse the options the experiment does not take, before any work.

        Raises
        ------
        ScenarioError
            On the option (``--controller``, ``--cause``, ...), exit 2.
        """
        ...

    def trials(self, options: ExperimentOptions) -> list[Any]:
        """The trial specs (``morphomove.batch.trial.TrialSpec``) the experiment runs."""
        ...

    def progress(self, index: int, result: Any) -> str:
        """The progress line of trial ``index``'s result (a ``TrialResult``)."""
        ...

    def summarise(self, options: ExperimentOptions, results: Sequence[Any]) -> ExperimentOutput:
        """The text, the JSON document and the runs of every trial's result, in order."""
        ...


def default_flight_plant() -> str:
    """The first registered plant kind that declares physics and flight (the flight
    experiments' default ``--sim``).

    Raises
    ------
    ScenarioError
        On ``--sim`` when no registered plant declares them.
    """
    kinds = plant_kinds_with(physics=True, flight=True)
    if not kinds:
        raise ScenarioError("no registered plant declares physics and flight", "--sim")
    return kinds[0]


def check_flight_plant(sim: str, key: str = "sim") -> None:
    """Check that plant ``sim`` is registered and can fly the flight experiments: it declares
    physics and flight (the one rule, for the Python API, the batch kind and the CLI).

    Raises
    ------
    ScenarioError
        On ``key``, naming the plants that can.
    """
    roles.PLANTS.check(sim, key)
    declared = plant_declares(sim)
    if not (declared.physics and declared.flight):
        able = ", ".join(plant_kinds_with(physics=True, flight=True)) or "none"
        raise ScenarioError(
            f"the {sim} plant does not fly the flight experiments: they need a plant that "
            f"simulates physics and flies on rotors (plants that do: {able})",
            key,
        )


def register_experiment(
    name: str, experiment: Experiment | str, description: str = "", *, replace: bool = False
) -> None:
    """Make ``experiment`` (or its ``"module:attribute"``, imported on first use) available as
    ``morphomove experiment NAME``."""
    _EXPERIMENTS.register(name, experiment, description, replace=replace)


def experiment_names() -> list[str]:
    """The registered experiments, in registration order (the built-ins first)."""
    return _EXPERIMENTS.names()


def get_experiment(name: str) -> Experiment:
    """Experiment ``name`` (imported on first use).

    Raises
    ------
    ScenarioError
        On ``NAME`` for an unknown name (the registry's message).
    """
    found: Experiment = _EXPERIMENTS.get(name)
    return found


_BUILTINS = {
    "straight-line": (
        "STRAIGHT_LINE",
        "Table III's straight line, 0 -> 3.6 m along +x, with and without MPC (Fig. 7)",
    ),
    "complex-xy": ("COMPLEX_XY", "a 6.3 m xy path with five corners (our stand-in for Fig. 8)"),
    "paper-table": ("PAPER_TABLE", "Table III over --seeds seeds, the paper's figures beside ours"),
    "ablation": ("ABLATION", "the straight line with each disturbance cause alone, over seeds"),
    "decomposition": ("DECOMPOSITION", "open-loop variance by imperfection group, full factorial"),
    "flight-line": ("FLIGHT_LINE", "take off, fly a 3D line, hover at its end"),
    "flight-gusts": ("FLIGHT_GUSTS", "the 3D line in a mean wind with Dryden-type gusts"),
    "flight-reach": ("FLIGHT_REACH", "hover while one limb reaches out and back"),
    "flight-table": ("FLIGHT_TABLE", "every flight experiment over --seeds seeds"),
}
for _name, (_attribute, _description) in _BUILTINS.items():
    if _name not in _EXPERIMENTS:
        _EXPERIMENTS.register(_name, f"morphomove.batch.experiments:{_attribute}", _description)
