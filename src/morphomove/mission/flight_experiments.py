"""Flight experiments on a plant that flies on rotors (the MuJoCo twin by default): a 3D line,
the same line in gusts, a limb reach in hover.

* ``flight-line``: take off from the origin to 1 m, fly a straight 3D line to
  (2.0, 1.0, 1.5) m, hover :data:`HOVER_S` there (:data:`FLIGHT_PATHS`).
* ``flight-gusts``: the same flight in wind, a mean plus Dryden-type gusts
  (:data:`GUST_WIND`, :mod:`morphomove.sim.wind`) on top of the level's imperfections.
* ``flight-reach``: take off to 1 m and hover; one limb reaches out to :data:`REACH` and back
  (min-jerk, :class:`~morphomove.control.commands.ReachCommand`) while the flight controller
  holds the body; the centre of mass moves with the limb.

Every run flies on a fresh plant from the registry
(:func:`~morphomove.sim.registry.make_plant`: any kind that declares physics and flight, a
:class:`~morphomove.sim.plant.RotorPlant`; ``"twin"`` by default) seeded ``seed`` at the
``disturbance`` level, sensing with ``sensor``, flown by :mod:`morphomove.mission.flight` with
the controller :func:`~morphomove.mission.flight.flight_controller_for` chooses; the controller
gets the plant's estimate, with the limbs' joint angles. The reference is the plant's own
time-parametrised flight reference along the path
(:func:`~morphomove.control.flight.polyline_reference`, from where the robot believes it
stands), then the path's end held.

Metrics (:class:`~morphomove.mission.flight_results.FlightMetrics`), over every pose sample of
the run (the plant's **true** pose, every
:attr:`~morphomove.sim.plant.FlightTiming.sample_period_s`, take-off included):
position RMSE and maximum of ``|p - p_ref(t)|`` in 3D, the same over the reach alone
(``flight-reach``), the largest tilt, the number of controller steps with a rotor command
outside ``[0, thrust_max]`` (must be 0) and whether the run crashed (fell, diverged,
collided).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from morphomove import roles
from morphomove.control.base import check_flight_controller, flight_controller_names
from morphomove.control.commands import BodyPose, FlyCommand, ReachCommand
from morphomove.control.flight import polyline_reference
from morphomove.errors import ScenarioError
from morphomove.mission.experiment_role import check_flight_plant
from morphomove.mission.experiments import FLIGHT_EXPERIMENTS, FLIGHT_PATHS
from morphomove.mission.flight import body_path, flight_controller_for, fly, hover
from morphomove.mission.flight_results import (
    CRASHES,
    THRUST_TOLERANCE_N,
    FlightExperimentRun,
    FlightMetrics,
    WatchedController,
    flight_metrics,
)
from morphomove.mission.metrics import Stat
from morphomove.registry import unknown_name_message
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.sim.plant import PlantFailure, RotorPlant
from morphomove.sim.registry import (
    DEFAULT_FLIGHT_CONTROLLER,
    make_plant,
)
from morphomove.sim.sensors import DEFAULT_SENSOR
from morphomove.sim.wind import WindParams
from morphomove.status import ExitStatus

__all__ = [
    "CRASHES",
    "DEFAULT_FLIGHT_PLANT",
    "FLIGHT_EXPERIMENTS",
    "GUST_WIND",
    "HOVER_S",
    "REACH",
    "REACH_SETTLE_S",
    "THRUST_TOLERANCE_N",
    "FlightExperimentRun",
    "FlightMetrics",
    "FlightTable",
    "WatchedController",
    "flight_comparison_json",
    "flight_experiment_names",
    "flight_table",
    "run_flight_experiment",
]

DEFAULT_FLIGHT_PLANT = "twin"
"""The plant the flight experiments fly when none is named: the MuJoCo twin (any plant kind
that declares physics and flight will do, :func:`~morphomove.sim.registry.plant_declares`)."""

HOVER_S = 2.0
"""Hover at the path's end after the line [s] (``flight-line``, ``flight-gusts``)."""

GUST_WIND = WindParams(mean_m_s=(3.0, 0.0, 0.0), sigma_m_s=(1.5, 1.5, 0.75), time_s=2.0)
"""The wind of ``flight-gusts``: a 3 m/s mean along +x (a gentle breeze, Beaufort 2-3) with
gusts of 1.5 m/s std horizontally and half that vertically (Dryden low-altitude ratio
``sigma_w / sigma_u`` ~ 0.5 at 1-2 m, :mod:`morphomove.sim.wind`), correlation time 2 s
(:data:`~morphomove.sim.hardware.GUST_TIME_S`). Through the robot's ``C_D A`` of 0.15 m^2 the
mean pushes with 0.8 N, a 2-sigma gust with up to 3 N."""

REACH = ReachCommand(
    limb=0, joint_targets_rad=np.array([0.0, -0.1, -0.1]), duration_s=1.5, hold_s=1.0
)
"""The reach of ``flight-reach``: the front-left limb from its standing pose (femur 46 deg
down, knee 59 deg) nearly straight out (theta1 = theta2 = -0.1 rad, inside Table I's ranges)
in 1.5 s, held 1 s, back in 1.5 s; it moves the robot's centre of mass by about 5 mm
horizontally and 6 mm up (the twin's composite model)."""

REACH_SETTLE_S = 1.0
"""Hover before the reach starts and after it ends [s] (``flight-reach``)."""


def flight_experiment_names() -> list[str]:
    """Names of the flight experiments."""
    return list(FLIGHT_EXPERIMENTS)


def _check(name: str, controller: str, sim: str, disturbance: str) -> None:
    if name not in FLIGHT_PATHS:
        raise ScenarioError(
            unknown_name_message("flight experiment", name, FLIGHT_EXPERIMENTS), "NAME"
        )
    check_flight_plant(sim)
    roles.DISTURBANCES.check(disturbance, "disturbance")
    check_flight_controller(controller, "flight_controller")


def _fly(
    plant: RotorPlant, name: str, path: NDArray[np.float64], watch: WatchedController
) -> tuple[list[BodyPose], tuple[float, float] | None, ExitStatus, str]:
    """Fly experiment ``name`` along ``path`` (plan coordinates): the true pose samples, the
    reach window [s], how it ended and the plant's message."""
    poses: list[BodyPose] = []
    reach_window: tuple[float, float] | None = None
    try:
        poses.extend(fly(plant, FlyCommand(path, land=False), watch))
        end = path[-1]
        if name == "flight-reach":
            poses.extend(hover(plant, REACH_SETTLE_S, end, controller=watch))
            t_reach = plant.clock_s
            reach_window = (t_reach, t_reach + REACH.total_s)
            poses.extend(hover(plant, REACH.total_s, end, reach=REACH, controller=watch))
            poses.extend(hover(plant, REACH_SETTLE_S, end, controller=watch))
        else:
            poses.extend(hover(plant, HOVER_S, end, controller=watch))
    except PlantFailure as exc:
        poses.append(plant.truth())
        return poses, reach_window, exc.status, str(exc)
    return poses, reach_window, ExitStatus.REACHED, ""


def run_flight_experiment(
    name: str,
    controller: str = DEFAULT_FLIGHT_CONTROLLER,
    sim: str = DEFAULT_FLIGHT_PLANT,
    seed: int = 0,
    disturbance: str = "default",
    params: MorphoGearParams = DEFAULT_PARAMS,
    sensor: str | None = None,
) -> FlightExperimentRun:
    """Fly experiment ``name`` once with flight controller ``controller`` on a fresh plant of
    kind ``sim`` (any that declares physics and flight) seeded ``seed`` (module docstring).

    Raises
    ------
    ScenarioError
        An unknown experiment, flight controller (key ``flight_controller``), disturbance or
        sensor, or a plant that does not simulate physics and fly on rotors (key ``sim``).
    """
    _check(name, controller, sim, disturbance)
    wind = GUST_WIND if name == "flight-gusts" else None
    built = make_plant(
        sim,
        params,
        seed=seed,
        disturbance=disturbance,
        sensor=sensor or DEFAULT_SENSOR,
        flight_controller=controller,
        wind=wind,
    )
    plant = cast(RotorPlant, built)  # it declares flight (checked above)
    path = np.array(FLIGHT_PATHS[name], dtype=float)
    watch = WatchedController(
        flight_controller_for(plant, controller), plant.rotors.thrust_max_n, lambda: plant.clock_s
    )
    plant.reset(path[0], 0.0)
    stand_z = plant.stand_height_m
    ref = polyline_reference(body_path(plant, path), plant.flight_limits)  # as fly() starts it
    t0 = plant.clock_s
    poses, reach_window, status, message = _fly(plant, name, path, watch)

    def reference_at(t_s: float) -> NDArray[np.float64]:
        p = ref.at(min(max(t_s - t0, 0.0), ref.duration_s)).position_m
        return np.asarray(p - np.array([0.0, 0.0, stand_z]))

    times = np.array([p.t_s for p in poses])
    ref_at = np.array([reference_at(t) for t in times]).reshape(-1, 3)
    xyz = np.array([p.xyz for p in poses]).reshape(-1, 3)
    errors = np.linalg.norm(xyz - ref_at, axis=1)
    return FlightExperimentRun(
        name=name,
        controller=controller,
        sim=sim,
        seed=seed,
        disturbance=disturbance,
        sensor=plant.capabilities.sensor,
        status=status,
        message=message,
        reference_m=path,
        poses=poses,
        reference_at_m=ref_at,
        errors_m=errors,
        thrusts_n=watch.command_at(times, len(plant.rotors.xy_m)),
        reach_window_s=reach_window,
        wind=wind,
        metrics=flight_metrics(times, errors, poses, reach_window, watch, status),
        thrust_max_n=float(plant.rotors.thrust_max_n),
    )


def flight_comparison_json(runs: Sequence[FlightExperimentRun]) -> dict[str, Any]:
    """The ``experiment --json`` document: the first run's fields, the others under ``runs``."""
    out = runs[0].to_json()
    if len(runs) > 1:
        out["runs"] = {r.controller: r.to_json(with_reference=False) for r in runs[1:]}
    return out


@dataclass(frozen=True, eq=False)
class FlightTable:
    """Every flight experiment with every controller over K seeds (``experiment
    flight-table``)."""

    seeds: list[int]
    disturbance: str
    runs: list[FlightExperimentRun] = field(default_factory=list)
    sim: str = DEFAULT_FLIGHT_PLANT

    def rows(self) -> list[dict[str, Any]]:
        """Per experiment and controller: RMSE and max error (mean, std over the seeds), the
        reach's RMSE (``None`` without a reach), the largest tilt, rotor commands outside
        their limits and crashes (summed over the seeds)."""
        out = []
        keys = sorted({(r.name, r.controller) for r in self.runs}, key=_order)
        for name, ctl in keys:
            rs = [r for r in self.runs if r.name == name and r.controller == ctl]
            reach = [r.metrics.reach_rmse_m for r in rs if r.metrics.reach_rmse_m is not None]
            out.append(
                {
                    "experiment": name,
                    "controller": ctl,
                    "rmse_m": Stat.of([r.metrics.rmse_m for r in rs]).to_json(),
                    "max_error_m": Stat.of([r.metrics.max_error_m for r in rs]).to_json(),
                    "reach_rmse_m": Stat.of(reach).to_json() if reach else None,
                    "max_tilt_rad": max(r.metrics.max_tilt_rad for r in rs),
                    "rotor_out_of_limits": sum(r.metrics.rotor_out_of_limits for r in rs),
                    "crashes": sum(r.metrics.crashed for r in rs),
                }
            )
        return out

    def format(self) -> str:
        """The table as text (centimetres, degrees), one line per experiment and controller."""
        k = len(self.seeds)
        lines = [
            f"Flight experiments, {self.sim}, {k} seeds, disturbance {self.disturbance} "
            "(mean ± std; 3D position error of the true pose at every sample)",
            f"{'':<24}{'RMSE':>18}{'max':>18}{'reach RMSE':>18}{'max tilt':>11}"
            f"{'out of limits':>15}{'crashes':>9}",
        ]
        for row in self.rows():
            r, m, reach = row["rmse_m"], row["max_error_m"], row["reach_rmse_m"]
            reach_text = "-" if reach is None else _cm(reach)
            lines.append(
                f"{row['experiment'] + ' ' + row['controller']:<24}{_cm(r):>18}{_cm(m):>18}"
                f"{reach_text:>18}{math.degrees(row['max_tilt_rad']):>7.2f} deg"
                f"{row['rotor_out_of_limits']:>15}{row['crashes']:>9}"
            )
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """The flight-table document: ``rows``, ``per_seed``, and the contract's fields of the
        first run (``status``: ``ok`` when every run completed)."""
        first = self.runs[0]
        done = all(r.status is ExitStatus.REACHED for r in self.runs)
        return {
            "status": "ok" if done else "failed",
            "experiment": "flight-table",
            "sim": self.sim,
            "disturbance": self.disturbance,
            "seeds": self.seeds,
            "rows": self.rows(),
            "per_seed": [
                {
                    "experiment": r.name,
                    "controller": r.controller,
                    "seed": r.seed,
                    "status": r.status.value,
                    **r.metrics.to_json(),
                }
                for r in self.runs
            ],
            "rmse_m": first.metrics.rmse_m,
            "max_error_m": first.metrics.max_error_m,
            "final_error_m": first.metrics.final_error_m,
            "reference": np.round(first.reference_m, 9).tolist(),
            "trajectory": np.round([p.as_row() for p in first.poses], 9).tolist(),
        }


def _cm(stat: dict[str, float]) -> str:
    return f"{stat['mean'] * 100:.2f} ± {stat['std'] * 100:.2f} cm"


def _order(key: tuple[str, str]) -> tuple[int, str]:
    return FLIGHT_EXPERIMENTS.index(key[0]), key[1]


def flight_table(
    seeds: int = 10,
    first_seed: int = 0,
    disturbance: str = "default",
    controllers: Sequence[str] | None = None,
    experiments: Sequence[str] = FLIGHT_EXPERIMENTS,
    progress: Callable[[str], None] | None = None,
    sensor: str | None = None,
    sim: str = DEFAULT_FLIGHT_PLANT,
) -> FlightTable:
    """Every experiment of ``experiments`` with every controller (``None``: every registered
    one) for seeds ``first_seed .. first_seed + seeds - 1``, sensing with ``sensor``;
    ``progress`` (optional) is called with one line of text per run."""
    ctls = list(controllers) if controllers is not None else flight_controller_names()
    for ctl in ctls:
        check_flight_controller(ctl, "flight_controller")
    seed_list = list(range(first_seed, first_seed + seeds))
    runs = []
    for name in experiments:
        for ctl in ctls:
            for seed in seed_list:
                run = run_flight_experiment(name, ctl, sim, seed, disturbance, sensor=sensor)
                runs.append(run)
                if progress is not None:
                    progress(
                        f"{name} {ctl} seed {seed}: RMSE {run.metrics.rmse_m * 100:.2f} cm "
                        f"({run.status.value})"
                    )
    return FlightTable(seed_list, disturbance, runs, sim)
