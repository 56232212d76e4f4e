"""Flight experiments on the MuJoCo twin: a 3D line, the same line in gusts, a limb reach in
hover.

* ``flight-line``: take off from the origin to 1 m, fly a straight 3D line to
  (2.0, 1.0, 1.5) m, hover :data:`HOVER_S` there (:data:`FLIGHT_PATHS`).
* ``flight-gusts``: the same flight in wind, a mean plus Dryden-type gusts
  (:data:`GUST_WIND`, :mod:`morphomove.sim.wind`) on top of the level's imperfections.
* ``flight-reach``: take off to 1 m and hover; one limb reaches out to :data:`REACH` and back
  (min-jerk, :class:`~morphomove.control.commands.ReachCommand`) while the flight controller
  holds the body; the centre of mass moves with the limb.

Every run flies on a fresh :class:`~morphomove.sim.twin.plant.TwinPlant` seeded ``seed`` at
the ``disturbance`` level (motor lag and thrust spread of the rotors come with it,
:mod:`morphomove.sim.twin.imperfections`), sensing with ``sensor``; the controller gets the
plant's estimate, with the limbs' joint angles. The reference is the twin's own
time-parametrised flight reference along the path
(:func:`~morphomove.control.flight.polyline_reference`, from where the robot believes it
stands), then the path's end held.

Metrics (:class:`FlightMetrics`), over every pose sample of the run (the twin's **true** pose,
every :attr:`~morphomove.sim.twin.physics.TwinConfig.sample_period_s`, take-off included):
position RMSE and maximum of ``|p - p_ref(t)|`` in 3D, the same over the reach alone
(``flight-reach``), the largest tilt, the number of controller steps with a rotor command
outside ``[0, thrust_max]`` (must be 0) and whether the run crashed (fell, diverged,
collided).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import (
    FlightController,
    FlightState,
    check_flight_controller,
    flight_controller_names,
)
from morphomove.control.commands import BodyPose, FlyCommand, ReachCommand
from morphomove.control.flight import RefPoint, polyline_reference
from morphomove.errors import ScenarioError
from morphomove.mission.experiments import FLIGHT_EXPERIMENTS, FLIGHT_PATHS
from morphomove.mission.metrics import Stat
from morphomove.robot import DEFAULT_PARAMS, MorphoGearParams
from morphomove.sim.hardware import LEVELS
from morphomove.sim.plant import PlantFailure
from morphomove.sim.registry import DEFAULT_FLIGHT_CONTROLLER
from morphomove.sim.sensors import DEFAULT_SENSOR, make_sensor
from morphomove.sim.wind import WindParams
from morphomove.status import ExitStatus

if TYPE_CHECKING:
    from morphomove.sim.twin.plant import TwinPlant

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

THRUST_TOLERANCE_N = 1e-9
"""Rounding allowed on the rotor-limit check [N]."""

CRASHES = (ExitStatus.FELL, ExitStatus.DIVERGED, ExitStatus.COLLIDED)
"""The ends of a run that count as a crash."""


def flight_experiment_names() -> list[str]:
    """Names of the flight experiments."""
    return list(FLIGHT_EXPERIMENTS)


class WatchedController:
    """A flight controller that records what it commands: delegates to ``inner``, counts the
    steps with a rotor thrust outside ``[0, thrust_max_n]`` and logs every command with the
    simulated time ``clock()`` [s] of its step (:meth:`command_at`, for the figure)."""

    def __init__(
        self, inner: FlightController, thrust_max_n: float, clock: Callable[[], float]
    ) -> None:
        self.inner = inner
        self.thrust_max_n = thrust_max_n
        self.clock = clock
        self.out_of_limits = 0
        self.steps = 0
        self.times_s: list[float] = []
        self.commands_n: list[NDArray[np.float64]] = []

    def command_at(self, t_s: NDArray[np.float64], n_rotors: int) -> NDArray[np.float64]:
        """(S, R) the last command at or before each time of ``t_s`` [N] (zeros before the
        first)."""
        if not self.commands_n:
            return np.zeros((len(t_s), n_rotors))
        log = np.vstack([np.zeros(n_rotors), *self.commands_n])
        k = np.searchsorted(np.asarray(self.times_s), np.asarray(t_s), side="right")
        return np.asarray(log[k])

    def reset(self) -> None:
        """Reset the controller (the counts run on)."""
        self.inner.reset()

    def step(
        self,
        state: FlightState,
        ref: RefPoint,
        yaw_rad: float,
        dt_s: float,
        *,
        thrust_scale: float = 1.0,
        integrate: bool = True,
    ) -> NDArray[np.float64]:
        """The inner controller's thrusts, checked against the rotors' limits."""
        t = self.inner.step(
            state, ref, yaw_rad, dt_s, thrust_scale=thrust_scale, integrate=integrate
        )
        self.steps += 1
        lo, hi = -THRUST_TOLERANCE_N, self.thrust_max_n + THRUST_TOLERANCE_N
        if not bool(np.all(np.isfinite(t))) or float(t.min()) < lo or float(t.max()) > hi:
            self.out_of_limits += 1
        self.times_s.append(self.clock())
        self.commands_n.append(np.asarray(t, dtype=float).copy())
        return t


@dataclass(frozen=True)
class FlightMetrics:
    """What a flight experiment measures (module docstring).

    Attributes
    ----------
    rmse_m, max_error_m : RMSE and maximum of the 3D position error over every true sample [m]
    final_error_m : the error at the last sample [m]
    reach_rmse_m, reach_max_error_m : the same over the samples of the reach (``flight-reach``;
        ``None`` without a reach)
    max_tilt_rad : largest tilt of the body over the samples [rad]
    rotor_out_of_limits : controller steps with a rotor command outside its limits
    controller_steps : controller steps in all
    crashed : the run fell, diverged or collided
    """

    rmse_m: float
    max_error_m: float
    final_error_m: float
    reach_rmse_m: float | None
    reach_max_error_m: float | None
    max_tilt_rad: float
    rotor_out_of_limits: int
    controller_steps: int
    crashed: bool

    def to_json(self) -> dict[str, Any]:
        """The metrics as JSON fields."""
        return {
            "rmse_m": self.rmse_m,
            "max_error_m": self.max_error_m,
            "final_error_m": self.final_error_m,
            "reach_rmse_m": self.reach_rmse_m,
            "reach_max_error_m": self.reach_max_error_m,
            "max_tilt_rad": self.max_tilt_rad,
            "rotor_out_of_limits": self.rotor_out_of_limits,
            "controller_steps": self.controller_steps,
            "crashed": self.crashed,
        }


def _rms(values: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(values**2))) if values.size else 0.0


def _tilt_rad(pose: BodyPose) -> float:
    """Angle of the body z axis from the vertical [rad] (roll then pitch)."""
    c = math.cos(pose.roll_rad) * math.cos(pose.pitch_rad)
    return math.acos(max(-1.0, min(1.0, c)))


@dataclass(frozen=True, eq=False)
class FlightExperimentRun:
    """One flight experiment with one controller, one seed.

    Attributes
    ----------
    name, controller, sim, seed, disturbance, sensor : what ran
    status : how it ended (``reached``: the run completed)
    message : the plant's message when it ended early
    reference_m : (K, 3) the flight path [m] (plan coordinates)
    poses : the true pose samples
    reference_at_m : (S, 3) the reference position at each sample [m]
    errors_m : (S,) 3D position error at each sample [m]
    thrusts_n : (S, R) the last rotor command before each sample [N]
    reach_window_s : ``(start, end)`` of the reach [s] (``None``: no reach)
    wind : the wind of the run (``None``: the level's)
    metrics : :class:`FlightMetrics`
    """

    name: str
    controller: str
    sim: str
    seed: int
    disturbance: str
    sensor: str
    status: ExitStatus
    message: str
    reference_m: NDArray[np.float64]
    poses: list[BodyPose]
    reference_at_m: NDArray[np.float64]
    errors_m: NDArray[np.float64]
    thrusts_n: NDArray[np.float64]
    reach_window_s: tuple[float, float] | None
    wind: WindParams | None
    metrics: FlightMetrics
    thrust_max_n: float = 0.0

    def to_json(self, with_reference: bool = True) -> dict[str, Any]:
        """The ``experiment --json`` fields of this run (the experiment contract: ``status``,
        ``rmse_m``, ``max_error_m``, ``final_error_m``, ``reference``, ``trajectory``)."""
        out: dict[str, Any] = {"status": self.status.value}
        out.update(self.metrics.to_json())
        out.update(
            {
                "experiment": self.name,
                "controller": self.controller,
                "sim": self.sim,
                "seed": self.seed,
                "disturbance": self.disturbance,
                "sensor": self.sensor,
                "message": self.message,
                "wind": None
                if self.wind is None
                else {
                    "mean_m_s": list(self.wind.mean_m_s),
                    "sigma_m_s": list(self.wind.sigma_m_s),
                    "time_s": self.wind.time_s,
                },
                "reach_window_s": None
                if self.reach_window_s is None
                else list(self.reach_window_s),
                "thrust_max_n": self.thrust_max_n,
                "errors_m": np.round(self.errors_m, 9).tolist(),
                "thrusts_n": np.round(self.thrusts_n, 6).tolist(),
            }
        )
        if with_reference:
            out["reference"] = np.round(self.reference_m, 9).tolist()
        out["trajectory"] = np.round([p.as_row() for p in self.poses], 9).tolist()
        return out


def _check(name: str, controller: str, sim: str, disturbance: str) -> None:
    if name not in FLIGHT_PATHS:
        raise ScenarioError(
            f"unknown flight experiment {name!r}; choose one of {', '.join(FLIGHT_EXPERIMENTS)}",
            "NAME",
        )
    if sim != "twin":
        raise ScenarioError(
            f"the flight experiments fly the MuJoCo twin; got --sim {sim} (use --sim twin)",
            "sim",
        )
    if disturbance not in LEVELS:
        raise ScenarioError(
            f"unknown disturbance {disturbance!r}; choose one of {', '.join(LEVELS)}",
            "disturbance",
        )
    check_flight_controller(controller, "flight_controller")


def _build_plant(
    name: str,
    controller: str,
    seed: int,
    disturbance: str,
    params: MorphoGearParams,
    sensor: str,
) -> tuple[TwinPlant, WindParams | None]:
    from morphomove.sim.twin.imperfections import Imperfections  # imports mujoco
    from morphomove.sim.twin.plant import TwinPlant

    imp = Imperfections.level(disturbance)
    wind = None
    if name == "flight-gusts":
        wind = GUST_WIND
        imp = replace(
            imp,
            wind_mean_m_s=GUST_WIND.mean_m_s,
            gust_sigma_m_s=GUST_WIND.sigma_m_s[0],
            gust_vertical_sigma_m_s=GUST_WIND.sigma_m_s[2],
            gust_time_s=GUST_WIND.time_s,
        )
    plant = TwinPlant(
        params,
        seed=seed,
        disturbance=disturbance,
        imperfections=imp,
        sensor=sensor,
        flight_controller=controller,
    )
    return plant, wind


def run_flight_experiment(
    name: str,
    controller: str = DEFAULT_FLIGHT_CONTROLLER,
    sim: str = "twin",
    seed: int = 0,
    disturbance: str = "default",
    params: MorphoGearParams = DEFAULT_PARAMS,
    sensor: str | None = None,
) -> FlightExperimentRun:
    """Fly experiment ``name`` once with flight controller ``controller`` on a fresh twin
    seeded ``seed`` (module docstring).

    Raises
    ------
    ScenarioError
        An unknown experiment, flight controller (key ``flight_controller``), disturbance or
        sensor, or a plant other than the twin (key ``sim``).
    """
    sensor_name = sensor or DEFAULT_SENSOR
    _check(name, controller, sim, disturbance)
    make_sensor(sensor_name)
    plant, wind = _build_plant(name, controller, seed, disturbance, params, sensor_name)
    path = np.array(FLIGHT_PATHS[name], dtype=float)
    watch = WatchedController(
        plant.flight_controller, plant.rotors.thrust_max_n, lambda: float(plant.data.time)
    )
    plant.reset(path[0], 0.0)
    stand_z = plant.sim.stand_z_m
    body_path = path + np.array([0.0, 0.0, stand_z])
    body_path[0] = plant.flight_state().position_m  # as TwinPlant.fly starts its reference
    ref = polyline_reference(body_path, plant.flight_limits)
    t0 = float(plant.data.time)
    poses: list[BodyPose] = []
    reach_window: tuple[float, float] | None = None
    status, message = ExitStatus.REACHED, ""

    sampled = poses.extend
    try:
        sampled(plant.fly(FlyCommand(path, land=False), watch))
        end = path[-1]
        if name == "flight-reach":
            sampled(plant.hover(REACH_SETTLE_S, end, controller=watch))
            t_reach = float(plant.data.time)
            reach_window = (t_reach, t_reach + REACH.total_s)
            sampled(plant.hover(REACH.total_s, end, reach=REACH, controller=watch))
            sampled(plant.hover(REACH_SETTLE_S, end, controller=watch))
        else:
            sampled(plant.hover(HOVER_S, end, controller=watch))
    except PlantFailure as exc:
        status, message = exc.status, str(exc)
        poses.append(plant.truth())

    def reference_at(t_s: float) -> NDArray[np.float64]:
        p = ref.at(min(max(t_s - t0, 0.0), ref.duration_s)).position_m
        return np.asarray(p - np.array([0.0, 0.0, stand_z]))

    times = np.array([p.t_s for p in poses])
    ref_at = np.array([reference_at(t) for t in times]).reshape(-1, 3)
    xyz = np.array([p.xyz for p in poses]).reshape(-1, 3)
    errors = np.linalg.norm(xyz - ref_at, axis=1)
    n_rotors = len(plant.rotors.xy_m)
    thrusts = watch.command_at(times, n_rotors)
    reach_err = None
    if reach_window is not None:
        inside = (times >= reach_window[0]) & (times <= reach_window[1])
        reach_err = errors[inside]
    metrics = FlightMetrics(
        rmse_m=_rms(errors),
        max_error_m=float(errors.max()) if errors.size else 0.0,
        final_error_m=float(errors[-1]) if errors.size else 0.0,
        reach_rmse_m=None if reach_err is None else _rms(reach_err),
        reach_max_error_m=None
        if reach_err is None or not reach_err.size
        else float(reach_err.max()),
        max_tilt_rad=max((_tilt_rad(p) for p in poses), default=0.0),
        rotor_out_of_limits=watch.out_of_limits,
        controller_steps=watch.steps,
        crashed=status in CRASHES,
    )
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
        thrusts_n=thrusts,
        reach_window_s=reach_window,
        wind=wind,
        metrics=metrics,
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
            f"Flight experiments, twin, {k} seeds, disturbance {self.disturbance} (mean ± std; "
            "3D position error of the true pose at every sample)",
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
            "sim": "twin",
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
                run = run_flight_experiment(name, ctl, "twin", seed, disturbance, sensor=sensor)
                runs.append(run)
                if progress is not None:
                    progress(
                        f"{name} {ctl} seed {seed}: RMSE {run.metrics.rmse_m * 100:.2f} cm "
                        f"({run.status.value})"
                    )
    return FlightTable(seed_list, disturbance, runs)
