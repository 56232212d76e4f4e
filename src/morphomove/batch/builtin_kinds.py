"""The built-in trial kinds (:class:`~morphomove.batch.kinds.TrialKind` objects).

* ``walk`` (:mod:`morphomove.batch.walk`): one of the paper's experiment paths walked once with
  one walk controller on a plant; headline ``rmse_m``.
* ``plan`` (:mod:`morphomove.batch.plan`): a scenario with the overrides applied, planned once;
  headline ``energy_j``; deterministic (one seed).
* ``flight`` (:mod:`morphomove.batch.flight`): one flight experiment flown once with one flight
  controller on a plant that declares flight; headline ``rmse_m``.
* ``compare`` (:mod:`morphomove.batch.compare`): one scenario of ``morphomove compare``
  planned with every objective (or its flight comparison); deterministic.

Each is described here, apart from its body, so that validating a sweep imports neither the
plants nor the planners.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from morphomove import roles
from morphomove.batch.bases import PLAN_SECTIONS, WALK_SCENARIO, WALK_SECTIONS, plan_scenario_data
from morphomove.batch.kinds import KindSetup, spec_label
from morphomove.batch.trial import TrialSpec
from morphomove.errors import ScenarioError
from morphomove.mission.experiment_role import check_flight_plant, default_flight_plant
from morphomove.mission.experiments import FLIGHT_EXPERIMENTS, PATHS
from morphomove.registry import unknown_name_message
from morphomove.sim.registry import DEFAULT_FLIGHT_CONTROLLER


def _check_controllers(controllers: tuple[str, ...], registry: Any) -> None:
    if not controllers:
        raise ScenarioError(f"give at least one {registry.role}", "controllers")
    for ctl in controllers:
        registry.check(ctl, "controllers")


def _check_experiment(name: str, known: Any, role: str) -> None:
    if name not in known:
        raise ScenarioError(unknown_name_message(role, name, list(known)), "experiment")


def _no_scenario(setup: KindSetup, kind: str) -> None:
    if setup.scenario is not None:
        raise ScenarioError(
            f"a {kind} sweep follows its experiment path, not a scenario", "scenario"
        )


@dataclass(frozen=True)
class WalkKind:
    """``walk`` trials (module docstring)."""

    name: str = "walk"
    runner: str = "morphomove.batch.walk:run_walk_trial"
    sections: tuple[str, ...] = WALK_SECTIONS
    metric: str = "rmse_m"
    seeded: bool = True

    def check(self, setup: KindSetup) -> KindSetup:
        """An experiment path (default ``straight-line``), registered walk controllers
        (default ``mpc``), a registered plant (default ``kinematic``), no scenario."""
        out = replace(
            setup,
            experiment=setup.experiment or "straight-line",
            controllers=setup.controllers if setup.controllers is not None else ("mpc",),
            sim=setup.sim or "kinematic",
        )
        assert out.experiment is not None and out.controllers is not None and out.sim
        _check_experiment(out.experiment, PATHS, "experiment")
        _check_controllers(out.controllers, roles.WALK_CONTROLLERS)
        roles.PLANTS.check(out.sim, "sim")
        _no_scenario(out, self.name)
        return out

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """:data:`~morphomove.batch.bases.WALK_SCENARIO`."""
        return WALK_SCENARIO

    def label(self, spec: TrialSpec) -> str:
        """``straight-line mpc seed 3 controller.r=0.2``."""
        return spec_label(spec, f"{spec.experiment} {spec.controller}")


@dataclass(frozen=True)
class PlanKind:
    """``plan`` trials (module docstring)."""

    name: str = "plan"
    runner: str = "morphomove.batch.plan:run_plan_trial"
    sections: tuple[str, ...] = PLAN_SECTIONS
    metric: str = "energy_j"
    seeded: bool = False

    def check(self, setup: KindSetup) -> KindSetup:
        """A scenario, one seed; no experiment, controller or plant."""
        if setup.scenario is None:
            raise ScenarioError(
                "a plan sweep needs a scenario (a built-in name or a file)", "scenario"
            )
        if setup.seeds != 1:
            raise ScenarioError(
                "plans are deterministic; sweep planner.flight_seed for the sampling planners",
                "seeds",
            )
        return replace(setup, experiment=None, controllers=("",), sim=None)

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """The scenario file's mapping."""
        assert setup.scenario is not None
        return plan_scenario_data(setup.scenario)

    def label(self, spec: TrialSpec) -> str:
        """``paper-barrier seed 0 planner.objective=energy``."""
        return spec_label(spec, str(spec.scenario))


@dataclass(frozen=True)
class FlightKind:
    """``flight`` trials (module docstring)."""

    name: str = "flight"
    runner: str = "morphomove.batch.flight:run_flight_trial"
    sections: tuple[str, ...] = ("simulator",)
    metric: str = "rmse_m"
    seeded: bool = True

    def check(self, setup: KindSetup) -> KindSetup:
        """A flight experiment (default ``flight-line``), registered flight controllers
        (default the plants' default), a plant that declares flight, no scenario."""
        out = replace(
            setup,
            experiment=setup.experiment or FLIGHT_EXPERIMENTS[0],
            controllers=setup.controllers
            if setup.controllers is not None
            else (DEFAULT_FLIGHT_CONTROLLER,),
            sim=setup.sim or default_flight_plant(),
        )
        assert out.experiment is not None and out.controllers is not None and out.sim
        _check_experiment(out.experiment, FLIGHT_EXPERIMENTS, "flight experiment")
        _check_controllers(out.controllers, roles.FLIGHT_CONTROLLERS)
        check_flight_plant(out.sim)
        _no_scenario(out, self.name)
        return out

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """:data:`~morphomove.batch.bases.WALK_SCENARIO` (only its ``simulator:`` is read)."""
        return WALK_SCENARIO

    def label(self, spec: TrialSpec) -> str:
        """``flight-line cascaded seed 0``."""
        return spec_label(spec, f"{spec.experiment} {spec.controller}")


@dataclass(frozen=True)
class CompareKind:
    """``compare`` trials (module docstring); not for sweep files (no scenario keys)."""

    name: str = "compare"
    runner: str = "morphomove.batch.compare:run_compare_trial"
    sections: tuple[str, ...] = ()
    metric: str = ""
    seeded: bool = False

    def check(self, setup: KindSetup) -> KindSetup:
        """A scenario source; one seed."""
        if setup.scenario is None:
            raise ScenarioError("a compare trial needs a scenario", "scenario")
        return replace(setup, experiment=None, controllers=("",), sim=None, seeds=1)

    def base_data(self, setup: KindSetup) -> dict[str, Any]:
        """No base scenario (its source is planned as it is)."""
        return {}

    def label(self, spec: TrialSpec) -> str:
        """The scenario's source."""
        return str(spec.scenario)


WALK = WalkKind()
PLAN = PlanKind()
FLIGHT = FlightKind()
COMPARE = CompareKind()
