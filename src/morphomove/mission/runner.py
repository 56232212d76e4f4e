"""The mission runner: plan -> segments -> walk follower / flight -> :class:`MissionResult`.

As in the paper's Unity mission (Section VI, Figs. 9-11): the bi-modal planner (Algorithm 1)
splits the route into walk and fly segments; each walk segment is followed by the MPC walk
follower (:func:`morphomove.mission.follower.follow_path`), each fly segment by the plant's own
flight (``Plant.fly``), landing at its end when walking follows (or when it ends on the ground).

The robot starts standing at the scenario's ``start``; the first walk segment starts there and
the last one ends at the scenario's ``goal`` (the planner's points are cell centres, up to half a
cell away). The mission is reached when the final position is within the follower's
``goal_tolerance_m`` of the goal (horizontally, and in height).

Errors are measured over the walk segments (cycle ends, cross-track to each segment's polyline):
the ``mission --json`` ``rmse_m`` / ``max_error_m`` / ``final_error_m``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.control.base import WalkController, make_walk_controller, walk_settings
from morphomove.control.commands import BodyPose, FlyCommand
from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.follower import follow_path
from morphomove.mission.metrics import TrackingMetrics, cross_track_errors, rmse
from morphomove.mission.results import EventKind, MissionEvent, MissionResult, SegmentRun
from morphomove.planning.plan import Mode, Plan
from morphomove.sim.plant import Plant, PlantFailure
from morphomove.sim.registry import make_plant
from morphomove.status import ExitStatus

Progress = Callable[[str], None]


def _xyz(p: BodyPose) -> tuple[float, float, float]:
    return (round(p.x_m, 9), round(p.y_m, 9), round(p.z_m, 9))


def _walk_points(plan: Plan, index: int, start: Any, goal: Any) -> NDArray[np.float64]:
    """The walk polyline of segment ``index``, from the start / to the goal where they apply."""
    pts = np.asarray(plan.segments[index].points, dtype=float)
    if index == 0 and np.linalg.norm(pts[0, :2] - np.asarray(start)[:2]) > 1e-9:
        pts = np.vstack([[start[0], start[1], 0.0], pts])
    last = len(plan.segments) - 1
    if index == last and np.linalg.norm(pts[-1, :2] - np.asarray(goal)[:2]) > 1e-9:
        pts = np.vstack([pts, [goal[0], goal[1], 0.0]])
    return pts


def _aggregate(
    cycle_err: list[NDArray[np.float64]], all_err: list[NDArray[np.float64]], goal_dist: float
) -> TrackingMetrics | None:
    if not cycle_err:
        return None
    ce = np.concatenate(cycle_err)
    ae = np.concatenate(all_err)
    return TrackingMetrics(
        rmse_m=rmse(ce),
        max_error_m=float(ce.max()) if ce.size else 0.0,
        final_error_m=float(cycle_err[-1][-1]) if cycle_err[-1].size else 0.0,
        substep_rmse_m=rmse(ae),
        substep_max_error_m=float(ae.max()) if ae.size else 0.0,
        goal_distance_m=goal_dist,
        samples=int(ce.size),
    )


def execute_plan(
    plan: Plan,
    plant: Plant,
    scenario: Any,
    walker: WalkController | None = None,
    controller: str = "mpc",
    horizon: int | None = None,
    progress: Progress | None = None,
    sim: str = "kinematic",
    seed: int = 0,
) -> MissionResult:
    """Execute ``plan`` on ``plant`` from the scenario's start (the plant is reset there)."""
    t_wall = time.perf_counter()
    say = progress or (lambda _text: None)
    params = scenario.params
    settings = walk_settings(scenario.spec.controller, params, horizon)
    if walker is None:
        walker = make_walk_controller(controller, params, settings.mpc)
    start, goal = scenario.start, scenario.goal
    pose = plant.reset(np.array([start[0], start[1], 0.0]), 0.0)
    poses: list[BodyPose] = [pose]
    events: list[MissionEvent] = []
    modes: list[str] = []
    runs: list[SegmentRun] = []
    cycle_err: list[NDArray[np.float64]] = []
    all_err: list[NDArray[np.float64]] = []
    status = ExitStatus.REACHED
    message = ""

    def event(kind: EventKind, seg: int, detail: str = "") -> None:
        p = plant.observe()
        events.append(MissionEvent(round(p.t_s, 9), kind, _xyz(p), seg, detail))
        say(
            f"[t = {p.t_s:7.2f} s] {kind.value:<12} segment {seg} at "
            f"({p.x_m:.3f}, {p.y_m:.3f}, {p.z_m:.3f})" + (f": {detail}" if detail else "")
        )

    n_seg = len(plan.segments)
    for i, seg in enumerate(plan.segments):
        first = len(poses) - 1
        if seg.mode is Mode.WALK:
            pts = _walk_points(plan, i, start, goal)
            if len(pts) < 2 and np.linalg.norm(pts[0, :2] - plant.observe().xy) < 1e-9:
                continue
            modes.append("walk")
            event(EventKind.WALK_START, i, f"{len(pts)} points, {seg.length_m:.2f} m")
            log = follow_path(plant, pts, walker, settings)
            poses.extend(log.poses[1:])
            xy = log.xy
            ends = log.cycle_end_index[1:]
            ce = cross_track_errors(xy[ends], pts) if len(ends) else np.zeros(0)
            ae = cross_track_errors(xy[1:], pts) if len(xy) > 1 else np.zeros(0)
            cycle_err.append(ce)
            all_err.append(ae)
            seg_metrics = _aggregate([ce], [ae], log.goal_distance_m)
            runs.append(
                SegmentRun(
                    i,
                    "walk",
                    first,
                    len(poses) - 1,
                    seg_metrics,
                    log.status,
                    tuple(int(k) + first for k in ends),
                    pts,
                )
            )
            detail = (
                f"{len(log.substeps_m)} gait cycles, RMSE {rmse(ce) * 100:.2f} cm, "
                f"{log.goal_distance_m * 100:.2f} cm from the segment end"
            )
            event(EventKind.WALK_END, i, detail)
            if log.status is not ExitStatus.REACHED:
                status, message = log.status, log.message
                event(EventKind.FAILURE, i, message)
                break
        else:
            modes.append("fly")
            land = i + 1 < n_seg or float(seg.points[-1, 2]) <= 0.0
            event(EventKind.TAKE_OFF, i, f"{len(seg.points)} points, {seg.length_m:.2f} m")
            try:
                new = plant.fly(FlyCommand(np.asarray(seg.points, dtype=float), land=land))
            except PlantFailure as exc:
                status, message = exc.status, str(exc)
                event(EventKind.FAILURE, i, message)
                runs.append(
                    SegmentRun(i, "fly", first, len(poses) - 1, None, status, (), seg.points)
                )
                break
            poses.extend(new)
            runs.append(
                SegmentRun(
                    i, "fly", first, len(poses) - 1, None, ExitStatus.REACHED, (), seg.points
                )
            )
            if land:
                event(EventKind.LANDING, i)

    final = plant.observe()
    goal_dist = float(np.linalg.norm(final.xy - np.asarray(goal[:2])))
    height_err = abs(final.z_m - float(goal[2]))
    if status is ExitStatus.REACHED:
        if goal_dist <= settings.goal_tolerance_m and height_err <= settings.goal_tolerance_m:
            event(EventKind.GOAL_REACHED, n_seg - 1, f"{goal_dist * 100:.2f} cm from the goal")
        else:
            status = ExitStatus.TIMED_OUT
            message = (
                f"mission ended {goal_dist:.3f} m from the goal (tolerance "
                f"{settings.goal_tolerance_m} m)"
            )
            event(EventKind.FAILURE, n_seg - 1, message)
    return MissionResult(
        status=status,
        plan=plan,
        poses=poses,
        events=events,
        modes_executed=modes,
        segments=runs,
        metrics=_aggregate(cycle_err, all_err, goal_dist),
        sim=sim,
        seed=seed,
        message=message,
        wall_time_s=time.perf_counter() - t_wall,
    )


def _with_clearance(scenario: Any, plant: Plant, say: Progress) -> Any:
    """The scenario to plan on: obstacles inflated by the clearance the plant declares, if any.

    A physical plant (the MuJoCo twin) declares the clearance its body needs (rotor tips,
    legs); the planner's grid is a point robot's, so planning with ``planner.inflation_m`` below
    it would route the body into the walls. When the start or goal would lie inside the
    inflated obstacles, the largest inflation that keeps them valid is used (said on the
    progress stream).
    """
    from morphomove.errors import MorphoMoveError
    from morphomove.world.scenario import parse_scenario

    clearance = float(plant.capabilities.clearance_m)
    own = scenario.spec.planner.inflation_m
    if clearance <= own:
        return scenario

    def inflated(by: float) -> Any:
        data = scenario.spec.model_dump(exclude_none=True)
        data["planner"]["inflation_m"] = round(by, 3)
        try:
            return parse_scenario(data, scenario.source)
        except MorphoMoveError:
            return None

    best = inflated(clearance)
    if best is not None:
        say(f"planning with obstacles inflated by the plant's clearance, {clearance:.2f} m")
        return best
    # the start or goal is closer to an obstacle than that: take the largest inflation they allow
    lo, hi = own, clearance
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        if inflated(mid) is not None:
            lo = mid
        else:
            hi = mid
    best = inflated(lo) if lo > own else None
    if best is None:
        say(f"planning without the plant's {clearance:.2f} m clearance (start or goal too close)")
        return scenario
    say(
        f"planning with obstacles inflated by {lo:.3f} m: the start or goal is too close to an "
        f"obstacle for the plant's full clearance of {clearance:.2f} m"
    )
    return best


def _check_start_on_the_ground(scenario: Any) -> None:
    """A mission starts standing: the plants are reset on the ground, so a start in a cell above
    the ground layer (which ``plan`` accepts: the robot lands first) is refused here."""
    k = scenario.grid.world_to_cell(scenario.start)[2]
    if k >= 1:
        raise ScenarioError(
            f"a mission starts with the robot standing on the ground, but the start "
            f"{tuple(scenario.start)} is {scenario.start[2]:g} m up (ground layer: z < "
            f"{scenario.spec.world.resolution_m:g} m); set its z to 0",
            "start",
        )


def no_path_result(exc: NoPathError, sim: str, seed: int, wall_time_s: float) -> MissionResult:
    """The result of a mission that found no route: status ``no_path``, no plan, no poses."""
    return MissionResult(
        ExitStatus.NO_PATH,
        None,
        [],
        [],
        [],
        sim=sim,
        seed=seed,
        message=str(exc),
        wall_time_s=wall_time_s,
    )


def run_mission(
    scenario: Any,
    sim: str = "kinematic",
    seed: int = 0,
    disturbance: str = "default",
    controller: str = "mpc",
    horizon: int | None = None,
    progress: Progress | None = None,
    objective: str | None = None,
    on_plant: Callable[[Plant], None] | None = None,
) -> MissionResult:
    """Plan ``scenario`` (a :class:`~morphomove.world.scenario.Scenario`) and execute the plan.

    A scenario without any route gives a result with status ``no_path`` (and no plan).
    ``on_plant`` is called with the plant once it is built (e.g. to attach a video recorder).
    A scenario with ``world.hidden_obstacles`` runs the replanning mission
    (:func:`morphomove.mission.replanning.run_replanning_mpc_mission`, which holds the
    sightings as well) and returns its :class:`MissionResult`.
    """
    from morphomove.planning.base import plan as make_plan

    say = progress or (lambda _text: None)
    _check_start_on_the_ground(scenario)
    if scenario.spec.world.hidden_obstacles:
        from morphomove.mission.replanning import run_replanning_mpc_mission

        t_start = time.perf_counter()
        try:
            return run_replanning_mpc_mission(
                scenario,
                objective,
                sim=sim,
                seed=seed,
                controller=controller,
                disturbance=disturbance,
                horizon=horizon,
                progress=progress,
                on_plant=on_plant,
            ).mission
        except NoPathError as exc:
            say(f"no path: {exc}")
            return no_path_result(exc, sim, seed, time.perf_counter() - t_start)
    plant = make_plant(sim, scenario.params, seed=seed, disturbance=disturbance, scenario=scenario)
    if on_plant is not None:
        on_plant(plant)
    t0 = time.perf_counter()
    try:
        planned = _with_clearance(scenario, plant, say)
        try:
            the_plan = make_plan(planned, objective)
        except NoPathError:
            if planned is scenario:
                raise
            say("no route with the plant's clearance; planning with the scenario's inflation")
            the_plan = make_plan(scenario, objective)
    except NoPathError as exc:
        say(f"no path: {exc}")
        return no_path_result(exc, sim, seed, time.perf_counter() - t0)
    legs = " -> ".join(f"{s.mode.value} {s.length_m:.2f} m" for s in the_plan.segments)
    say(f"planned {scenario.name}: {legs} ({the_plan.planning_time_s:.2f} s)")
    result = execute_plan(
        the_plan, plant, scenario, None, controller, horizon, progress, sim=sim, seed=seed
    )
    return replace(result, wall_time_s=time.perf_counter() - t0)
