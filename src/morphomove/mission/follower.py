"""The walk-follow loop: observe -> MPC -> WalkCommand -> plant, once per gait cycle.

As the paper's robot did (Section V-B and the authors' node), the MPC runs once per gait cycle
and the first two optimal sub-steps (one per diagonal pair, pair 0 first) are executed; then the
pose is observed again. The robot walks on between cycles: each command but the last is sent
with ``final=False`` and the MPC's third predicted sub-step (where the last swing lands, if
a penalised stage depends on it; else the plant's guess, the pair repeating its sub-step); the
last one is the command after which the MPC's model predicts the stop below (or the last
planned open-loop cycle). If the walk ends otherwise, an empty final command stands it up.
The reference for stage ``k`` is the path point ``k`` nominal sub-step progresses ahead of
the robot's projected progress (:mod:`morphomove.control.reference`).

The walk ends when the body is within ``stop_tolerance_m`` of the path's end (with its progress
within ``goal_tolerance_m`` of the path's length, so that a closed loop is walked), or when
``max_cycles`` is used up; it counts as reached when the final distance to the end is within
``goal_tolerance_m``. The open-loop baseline (:mod:`morphomove.control.open_loop`) runs through
the same loop without observing anything; it ends when its plan is exhausted.

Errors are measured at the cycle ends (:attr:`WalkLog.cycle_end_index`), the state ``x(k)`` of
eq. (X); the trajectory keeps every plant sample (several per sub-step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from morphomove.control.commands import BodyPose, WalkCommand
from morphomove.control.mpc import MPC, MPCConfig, MPCStep, penalised_stages
from morphomove.control.open_loop import OpenLoopController, nominal_substeps
from morphomove.control.reference import PathReference, make_path, project, stage_references
from morphomove.errors import ControlError, ParameterError
from morphomove.robot import MorphoGearParams
from morphomove.sim.plant import Plant, PlantFailure
from morphomove.status import ExitStatus

ControllerName = Literal["mpc", "open-loop"]


@dataclass(frozen=True)
class FollowerConfig:
    """Settings of the walk follower.

    Attributes
    ----------
    step_length_m : nominal sub-step length [m]; ``None`` (default): the robot's
        ``walk_step_length_m`` (0.12 m by default, what the twin's rough model walked), the
        one source that the energy model also reads
    goal_tolerance_m : final distance to the path's end that counts as reached [m]
    stop_tolerance_m : the MPC walk stops once this close to the end [m]
    taper_m : distance before the end over which the reference slows down [m];
        ``None``: two nominal gait cycles of progress
    min_frac : slowest reference progress in the taper, as a fraction of nominal
    max_cycles : cycle budget; ``None``: 3x the nominal cycles for the path, plus 20
    """

    step_length_m: float | None = None
    goal_tolerance_m: float = 0.05
    stop_tolerance_m: float = 0.01
    taper_m: float | None = None
    min_frac: float = 0.25
    max_cycles: int | None = None

    def __post_init__(self) -> None:
        for name in ("step_length_m", "goal_tolerance_m", "stop_tolerance_m", "min_frac"):
            v = getattr(self, name)
            if v is None and name == "step_length_m":
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(f"must be positive, got {v!r}", f"controller.{name}")


def configs_from_spec(spec: Any, horizon: int | None = None) -> tuple[MPCConfig, FollowerConfig]:
    """MPC and follower settings from a scenario's ``controller:`` section (a ``ControllerSpec``).

    ``horizon`` (the CLI's ``--horizon``) overrides ``controller.horizon``. An unset
    ``controller.step_length_m`` leaves :attr:`FollowerConfig.step_length_m` ``None``: the walk
    uses the robot's ``walk_step_length_m`` (a scenario's ``Scenario.params`` already carries an
    explicit ``controller.step_length_m`` there, see
    :func:`morphomove.world.scenario.parse_scenario`).
    """
    kw: dict[str, Any] = {}
    for name in ("bound_m", "penalise", "solver", "on_failure"):
        value = getattr(spec, name, None)
        if value is not None:
            kw[name] = value
    mpc = MPCConfig(
        horizon=int(horizon if horizon is not None else spec.horizon),
        q_diag=(float(spec.q_diag[0]), float(spec.q_diag[1])),
        r=float(spec.r),
        **kw,
    )
    fkw = {
        name: getattr(spec, name)
        for name in ("step_length_m", "goal_tolerance_m")
        if getattr(spec, name, None) is not None
    }
    return mpc, FollowerConfig(**fkw)


@dataclass(frozen=True, eq=False)
class WalkLog:
    """What one walk along a path produced.

    Attributes
    ----------
    controller : "mpc" or "open-loop"
    path : the reference polyline
    poses : every sample, starting with the pose before the first sub-step
    cycle_end_index : (C + 1,) int array, index into ``poses`` of the start and of each cycle end
    substeps_m : (C, 2) executed (commanded) sub-steps [m]
    steps : the MPC solves (empty for open loop)
    status : REACHED, TIMED_OUT, CONTROL_FAILED, or a plant failure's status
    goal_distance_m : horizontal distance from the last pose to the path's end [m]
    message : what went wrong, if anything
    """

    controller: str
    path: PathReference
    poses: list[BodyPose]
    cycle_end_index: NDArray[np.int64]
    substeps_m: NDArray[np.float64]
    steps: list[MPCStep] = field(default_factory=list)
    status: ExitStatus = ExitStatus.REACHED
    goal_distance_m: float = 0.0
    message: str = ""

    @property
    def cycle_end_xy(self) -> NDArray[np.float64]:
        """``(C + 1, 2)`` positions at the start and at every cycle end [m]."""
        return np.array([[self.poses[i].x_m, self.poses[i].y_m] for i in self.cycle_end_index])

    @property
    def xy(self) -> NDArray[np.float64]:
        """``(S, 2)`` every sampled position [m]."""
        return np.array([[p.x_m, p.y_m] for p in self.poses])


def _nominal_cycles(path: PathReference, step_length_m: float, theta: float) -> int:
    return math.ceil(path.length_m / (2 * step_length_m * math.cos(theta)))


def follow_path(
    plant: Plant,
    points_m: ArrayLike,
    params: MorphoGearParams,
    controller: ControllerName = "mpc",
    mpc: MPC | None = None,
    config: FollowerConfig | None = None,
) -> WalkLog:
    """Walk ``points_m`` (K, 2|3) from the plant's current pose with the chosen controller.

    Never raises for a run that merely goes wrong: plant failures and MPC failures end the walk
    with their status in the :class:`WalkLog`.
    """
    cfg = config if config is not None else FollowerConfig()
    step_length_m = (
        cfg.step_length_m if cfg.step_length_m is not None else params.walk_step_length_m
    )
    path = make_path(points_m)
    theta = params.diagonal_angle_rad
    progress = step_length_m * math.cos(theta)
    taper = cfg.taper_m if cfg.taper_m is not None else 2 * 2 * progress
    max_cycles = (
        cfg.max_cycles
        if cfg.max_cycles is not None
        else 3 * _nominal_cycles(path, step_length_m, theta) + 20
    )
    bound_m = mpc.bound_m if mpc is not None else params.a_max_m
    if step_length_m > bound_m:
        raise ParameterError(
            f"nominal sub-step {step_length_m} m exceeds the sub-step bound {bound_m:.4f} m "
            "(a_max, eq. amax)",
            "controller.step_length_m",
        )
    pose = plant.observe()
    poses: list[BodyPose] = [pose]
    ends = [0]
    executed: list[NDArray[np.float64]] = []
    steps: list[MPCStep] = []
    status = ExitStatus.REACHED
    message = ""
    s = project(path, pose.xy)

    open_loop: OpenLoopController | None = None
    if controller == "open-loop":
        bound = mpc.bound_m if mpc is not None else params.a_max_m
        plan = nominal_substeps(
            path,
            pose.xy,
            pose.yaw_rad,
            theta,
            step_length_m,
            bound,
            taper,
            cfg.min_frac,
            max_cycles,
        )
        open_loop = OpenLoopController(plan)
    elif controller == "mpc":
        if mpc is None:
            mpc = MPC(params)
        mpc.reset()
    else:
        raise ParameterError(
            f"unknown controller {controller!r}; use mpc or open-loop", "controller"
        )

    walking = False  # the plant was left mid-gait by a non-final command
    for cycle in range(max_cycles):
        nxt: float | None = None  # predicted next sub-step (where the last swing lands)
        if open_loop is not None:
            cmd = open_loop.next_cycle()
            if cmd is None:
                break
            final = open_loop.done
            if not final:
                nxt = float(open_loop.plan_m[len(executed) + 1][0])
        else:
            assert mpc is not None
            near_end = s >= path.length_m - cfg.goal_tolerance_m  # not a loop's start
            if near_end and np.linalg.norm(path.end_m - pose.xy) <= cfg.stop_tolerance_m:
                break
            refs = stage_references(path, s, mpc.horizon, progress, taper, cfg.min_frac)
            try:
                step = mpc.solve(pose.xy, pose.yaw_rad, refs, first_pair=0, applied=2)
            except ControlError as exc:
                status, message = ExitStatus.CONTROL_FAILED, str(exc)
                break
            steps.append(step)
            cmd = step.substeps_m[:2] if mpc.horizon >= 2 else step.substeps_m[:1]
            # the last command of the walk: the stop test above predicted on the MPC's model
            pred = step.predicted_m[len(cmd) - 1]
            final = bool(
                project(path, pred, s_hint_m=s) >= path.length_m - cfg.goal_tolerance_m
                and np.linalg.norm(path.end_m - pred) <= cfg.stop_tolerance_m
            )
            # the third sub-step is a prediction only if a penalised stage depends on it
            if max(penalised_stages(mpc.horizon, mpc.config.penalise)) >= 3:
                nxt = float(step.substeps_m[2])
        final = final or cycle == max_cycles - 1
        try:
            new = plant.walk(
                WalkCommand(
                    np.asarray(cmd, dtype=float), first_pair=0, final=final, next_substep_m=nxt
                )
            )
        except PlantFailure as exc:
            status, message = exc.status, str(exc)
            walking = False
            last = plant.observe()  # keep where the run ended (e.g. at the obstacle) in the log
            if not poses or last.t_s > poses[-1].t_s:
                poses.append(last)
            break
        walking = not final
        executed.append(np.resize(np.asarray(cmd, dtype=float), 2))
        poses.extend(new)
        ends.append(len(poses) - 1)
        pose = plant.observe()
        s = project(path, pose.xy, s_hint_m=s)
    else:
        if open_loop is None:
            status = ExitStatus.TIMED_OUT
            message = f"walk did not reach the end of the path within {max_cycles} gait cycles"

    if walking:  # the walk ended mid-gait (prediction off, or the MPC failed): stand up
        try:
            poses.extend(plant.walk(WalkCommand(np.zeros(0), final=True)))
        except PlantFailure as exc:
            status, message = exc.status, str(exc)
        pose = plant.observe()
    goal_distance = float(np.linalg.norm(path.end_m - pose.xy))
    if status is ExitStatus.REACHED and goal_distance > cfg.goal_tolerance_m:
        status = ExitStatus.MISSED_GOAL if open_loop is not None else ExitStatus.TIMED_OUT
        message = message or (
            f"walk ended {goal_distance:.3f} m from the end of the path "
            f"(tolerance {cfg.goal_tolerance_m} m)"
        )
    return WalkLog(
        controller=controller,
        path=path,
        poses=poses,
        cycle_end_index=np.asarray(ends, dtype=np.int64),
        substeps_m=np.array(executed).reshape(-1, 2),
        steps=steps,
        status=status,
        goal_distance_m=goal_distance,
        message=message,
    )
