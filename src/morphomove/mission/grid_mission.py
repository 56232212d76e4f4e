"""A mission on a partly unknown map: sense hidden obstacles, repair the plan, go on.

The scenario's ``world.hidden_obstacles`` are real but unknown to the planner. The robot starts
with the map of ``world.obstacles`` only, plans the optimal route of its objective
(:mod:`morphomove.planning.optimal`) and executes it cell by cell. Before every move it senses:
each hidden box within ``planner.sensor_range_m`` of the robot (Euclidean distance to the box)
is added to the map. When the new map breaks the remaining path, the path is repaired
(:func:`morphomove.planning.repair.repair_path`) and the mission goes on. Without replanning
(``replan=False``) the robot keeps its first plan and stops with ``collided`` when the next move
would enter, or cut the corner of, an occupied cell of the true map.

Two executors share the sensing and repair:

* :func:`run_replanning_mission` moves at grid level, one graph move per step (walk cells at
  z = 0, take-off / landing, flight cells); energy and time of the route actually travelled
  are estimated with :mod:`morphomove.planning.costs`.
* :func:`run_replanning_mpc_mission` (what ``morphomove mission`` runs for a scenario with
  hidden obstacles) drives a plant (``kinematic`` or ``twin``, from
  :mod:`morphomove.sim.registry`, built from the true world) with the mission runner's
  pieces: the MPC walk follower (:func:`~morphomove.mission.follower.follow_path`) for walk
  pieces and ``Plant.fly`` for flights. It executes the plan up to the first point where an
  unseen hidden obstacle comes within range (hovering if that is mid-flight), senses, repairs
  from the robot's actual cell and goes on; every pose is checked against the true obstacles.
  It plans with the scenario's objective, ``paper`` included (Algorithm 1 first and again
  after a sighting that breaks its route), and returns a :class:`ReplanningMissionResult`
  whose ``mission`` is a :class:`~morphomove.mission.results.MissionResult` (the
  ``mission --json`` contract) and whose ``replans`` are the sightings.

The grid-level executor minimises an objective and so supports ``energy``, ``time`` and
``distance`` only.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.errors import NoPathError, ScenarioError
from morphomove.mission.results import MissionResult
from morphomove.planning.base import get_planner
from morphomove.planning.costs import PlanCost, edge_costs, energy_model, estimate_plan
from morphomove.planning.optimal import ModalSearch
from morphomove.planning.plan import Plan, cells_to_segments
from morphomove.planning.repair import _move_ok, keep_or_replan, repair_path
from morphomove.status import ExitStatus
from morphomove.world.boxes import box_distance_m
from morphomove.world.grid import Box, VoxelGrid, rasterise_boxes
from morphomove.world.scenario import Scenario


@dataclass(frozen=True)
class ReplanEvent:
    """One map update during the mission.

    Attributes
    ----------
    step : int
        Move index at which the obstacles were seen.
    position_m : (3,) tuple
        Where the robot was [m].
    revealed : tuple of int
        Indices into ``world.hidden_obstacles``.
    method : str
        ``intact``, ``repair``, ``scratch`` or ``none`` (replanning off).
    expanded : int
        States expanded by the repair (Algorithm 1's expansions for ``paper``).
    time_s : float
        Wall time of the repair [s].
    t_s : float
        Mission time of the sighting [s] (0 in the grid-level mission).
    distance_m : float
        Distance from the robot to the nearest revealed box [m] (0 when not measured).
    """

    step: int
    position_m: tuple[float, float, float]
    revealed: tuple[int, ...]
    method: str
    expanded: int
    time_s: float
    t_s: float = 0.0
    distance_m: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """Plain dict."""
        return {
            "step": self.step,
            "position_m": list(self.position_m),
            "revealed": list(self.revealed),
            "method": self.method,
            "expanded": self.expanded,
            "time_s": self.time_s,
            "t_s": self.t_s,
            "distance_m": self.distance_m,
        }


@dataclass(frozen=True)
class ReplanMissionResult:
    """The end of a replanning mission.

    Attributes
    ----------
    status : ExitStatus
        ``reached``, ``collided`` (next move blocked on the true map) or ``no_path``.
    cells : (M, 3) int array
        Cells visited, in order.
    initial_plan : Plan
        The plan made on the initial map.
    travelled : Plan
        The route actually travelled, as walk / fly segments.
    cost : PlanCost
        Energy / time of the travelled route under the model.
    events : tuple of ReplanEvent
    """

    status: ExitStatus
    cells: NDArray[np.int64]
    initial_plan: Plan
    travelled: Plan
    cost: PlanCost
    events: tuple[ReplanEvent, ...] = field(default=())

    def to_json(self) -> dict[str, Any]:
        """``{"status", "modes_executed", "energy_j", "time_s", "events", "plan", ...}``."""
        out: dict[str, Any] = {"status": self.status.value}
        out["modes_executed"] = self.travelled.modes
        out.update(self.cost.to_json())
        out["replans"] = sum(1 for e in self.events if e.method in ("repair", "scratch"))
        out["events"] = [e.to_json() for e in self.events]
        out["plan"] = self.initial_plan.to_json()
        out["travelled"] = self.travelled.to_json()
        return out


def run_replanning_mission(
    scenario: Scenario,
    objective: str = "energy",
    replan: bool = True,
    max_steps: int = 1_000_000,
) -> ReplanMissionResult:
    """Execute a scenario with hidden obstacles (module docstring).

    Parameters
    ----------
    scenario : Scenario
    objective : ``energy``, ``time`` or ``distance``
    replan : bool
        Repair the plan when sensing breaks it (False: keep the first plan).
    max_steps : int
        Safety bound on moves.

    Raises
    ------
    ScenarioError
        Start or goal inside a hidden obstacle.
    NoPathError
        No route on the initial map.
    """
    if objective not in ("energy", "time", "distance"):
        raise ScenarioError(
            f"the grid-level replanning mission minimises energy, time or distance, not "
            f"{objective!r} (run_replanning_mpc_mission runs the paper's planner)",
            "planner.objective",
        )
    grid = scenario.grid
    res = grid.resolution_m
    infl = scenario.spec.planner.inflation_m
    hidden = list(scenario.hidden_boxes)
    hidden_occ = [rasterise_boxes(grid.shape, res, [b], infl) for b in hidden]
    truth = np.array(grid.occupied, copy=True)
    for occ in hidden_occ:
        truth |= occ
    known = np.array(grid.occupied, copy=True)
    costs = edge_costs(energy_model(scenario.params), objective)
    search = ModalSearch(grid.shape)
    start = grid.world_to_cell(scenario.start)
    goal = grid.world_to_cell(scenario.goal)
    t0 = time.perf_counter()
    first = search.search(known, res, start, goal, costs)
    if not first.found:
        raise NoPathError(
            f"no route from start to goal on the initial map ({first.expanded} states)"
        )
    initial_plan = Plan(
        cells_to_segments(first.path, res), first.expanded, time.perf_counter() - t0, objective
    )
    path = first.path
    idx = 0
    seen = [False] * len(hidden)
    events: list[ReplanEvent] = []
    visited = [path[0]]
    status = ExitStatus.REACHED
    range_m = scenario.spec.planner.sensor_range_m
    for step in range(max_steps):
        here = path[idx]
        pos = grid.cell_to_world(here)
        if here[2] == 0:
            pos[2] = 0.0
        new = [n for n, b in enumerate(hidden) if not seen[n] and box_distance_m(pos, b) <= range_m]
        if new:
            for n in new:
                seen[n] = True
                known |= hidden_occ[n]
            position = (float(pos[0]), float(pos[1]), float(pos[2]))
            if replan:
                rep = repair_path(search, known, res, path, idx, costs)
                if not rep.found:
                    status = ExitStatus.NO_PATH
                    events.append(
                        ReplanEvent(
                            step, position, tuple(new), rep.method, rep.expanded, rep.time_s
                        )
                    )
                    break
                path, idx = rep.path, 0
                events.append(
                    ReplanEvent(step, position, tuple(new), rep.method, rep.expanded, rep.time_s)
                )
            else:
                events.append(ReplanEvent(step, position, tuple(new), "none", 0, 0.0))
        if idx == len(path) - 1:
            break
        if not _move_ok(truth, path[idx], path[idx + 1]):
            status = ExitStatus.COLLIDED
            break
        idx += 1
        visited.append(path[idx])
    else:
        status = ExitStatus.TIMED_OUT
    cells = np.asarray(visited, dtype=np.int64)
    travelled = Plan(cells_to_segments(cells, res), 0, 0.0, objective)
    if status is ExitStatus.REACHED and tuple(int(v) for v in cells[-1]) != goal:
        status = ExitStatus.TIMED_OUT  # pragma: no cover - the loop only ends at the goal
    return ReplanMissionResult(
        status=status,
        cells=cells,
        initial_plan=initial_plan,
        travelled=travelled,
        cost=estimate_plan(travelled, scenario.params),
        events=tuple(events),
    )


# --------------------------------------------------------------------------- with the MPC
@dataclass(frozen=True, eq=False)
class ReplanningMissionResult:
    """The end of a replanning mission driven by the walk follower and the plant's flight.

    Attributes
    ----------
    mission : MissionResult
        The mission as :func:`~morphomove.mission.runner.run_mission` reports it: status
        (``reached``; ``collided`` when the body entered a true obstacle, hidden ones
        included; ``no_path``; or the follower's / plant's failure), the first plan as
        ``plan``, every pose, event and executed segment, and the walk metrics over all of
        them.
    objective : str
        The objective every round planned with (``paper``: Algorithm 1).
    replan : bool
        False for a blind run (the first plan kept, nothing sensed).
    plans : tuple of Plan
        The plan of every round (the first on the initial map, then one per sighting).
    executed : Plan
        What was executed: every walk / fly piece handed to the follower or the plant, in
        order (the end of the route as finally travelled).
    replans : tuple of ReplanEvent
        One per sighting: what was seen, where, how the plan was repaired.
    hidden_boxes : tuple of Box
        ``world.hidden_obstacles`` as ``(min, max)`` corners [m].
    inflation_m : float
        The inflation the rounds planned with (the plant's clearance on the twin), applied to
        the known and the revealed obstacles alike.
    """

    mission: MissionResult
    objective: str
    replan: bool
    plans: tuple[Plan, ...]
    executed: Plan
    replans: tuple[ReplanEvent, ...]
    hidden_boxes: tuple[Box, ...]
    inflation_m: float

    @property
    def status(self) -> ExitStatus:
        """How the mission ended."""
        return self.mission.status

    @property
    def message(self) -> str:
        """What went wrong, if anything."""
        return self.mission.message

    @property
    def poses(self) -> list[Any]:
        """Every observed pose."""
        return self.mission.poses

    @property
    def modes_executed(self) -> list[str]:
        """The modes in the order the robot performed them."""
        return self.mission.modes_executed

    @property
    def events(self) -> tuple[ReplanEvent, ...]:
        """Alias of :attr:`replans`."""
        return self.replans

    def to_json(self) -> dict[str, Any]:
        """The ``mission --json`` contract plus ``objective``, ``replan``, ``replans`` (the
        events), ``executed_plan``, ``plans`` (every round), ``hidden_obstacles`` and
        ``inflation_m``."""
        out = self.mission.to_json()
        out.update(
            {
                "objective": self.objective,
                "replan": self.replan,
                "replans": [e.to_json() for e in self.replans],
                "executed_plan": self.executed.to_json(),
                "plans": [p.to_json() for p in self.plans],
                "hidden_obstacles": [
                    {"min": list(lo), "max": list(hi)} for lo, hi in self.hidden_boxes
                ],
                "inflation_m": self.inflation_m,
            }
        )
        return out


def _first_sighting(
    segments: tuple[Any, ...], hidden: list[Box], seen: list[bool], range_m: float, step_m: float
) -> tuple[int, NDArray[np.float64], list[int]] | None:
    """Where along the plan an unseen hidden box first comes within range: (segment index,
    point, boxes seen there), or None."""
    todo = [n for n in range(len(hidden)) if not seen[n]]
    if not todo:
        return None
    for si, seg in enumerate(segments):
        pts = np.asarray(seg.points, dtype=float)
        if len(pts) == 1:
            pts = np.vstack([pts, pts])
        for a, b in itertools.pairwise(pts):
            n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_m)))
            for t in np.arange(0, n + 1) / n:
                q = a + t * (b - a)
                near = [m for m in todo if box_distance_m(q, hidden[m]) <= range_m]
                if near:
                    return si, q, near
    return None


def _cut(points: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The polyline ``points`` up to its point nearest ``q`` (``q`` appended)."""
    d = np.linalg.norm(points - q, axis=1)
    for m in range(len(points) - 1):
        a, b = points[m], points[m + 1]
        ab = b - a
        t = float(np.dot(q - a, ab) / max(float(np.dot(ab, ab)), 1e-300))
        if 0.0 <= t <= 1.0 and np.linalg.norm(a + t * ab - q) < 1e-9:
            return np.vstack([points[: m + 1], q])
    return np.vstack([points[: int(np.argmin(d)) + 1], q])


def _with_hidden(scenario: Scenario) -> Scenario:
    """The true world: ``scenario`` with its hidden obstacles as ordinary ones (what the plant
    is built from, so the twin's hidden walls are physical geoms)."""
    from morphomove.world.scenario import parse_scenario

    data = scenario.spec.model_dump(exclude_none=True)
    world = data["world"]
    world["obstacles"] = list(world.get("obstacles", [])) + list(world.get("hidden_obstacles", []))
    world["hidden_obstacles"] = []
    return parse_scenario(data, scenario.source)


def _with_inflation(scenario: Scenario, inflation_m: float) -> Scenario:
    """``scenario`` planned with ``planner.inflation_m = inflation_m``."""
    from morphomove.world.scenario import parse_scenario

    if inflation_m == scenario.spec.planner.inflation_m:
        return scenario
    data = scenario.spec.model_dump(exclude_none=True)
    data["planner"]["inflation_m"] = inflation_m
    return parse_scenario(data, scenario.source)


_WARM: set[str] = set()


def _warm_up(paper: bool, costs: Any) -> None:
    """Load the numba kernels of the first plan and of a repair once per process, on a tiny
    world, so that the times reported for the real ones are theirs, not numba's (loading the
    cached kernels takes 0.02-0.2 s on the first call)."""
    key = "paper" if paper else "modal"
    if key in _WARM:
        return
    occ = np.zeros((8, 8, 4), dtype=bool)
    path = np.array([[1, 4, 0], [2, 4, 0], [3, 4, 0], [4, 4, 0], [5, 4, 0], [6, 4, 0]])
    wall = occ.copy()
    wall[4, 2:7, :2] = True
    if paper:
        get_planner("paper").warm_up()
    else:
        search = ModalSearch(occ.shape)
        search.search(occ, 0.1, (1, 4, 0), (6, 4, 0), costs)
        repair_path(search, wall, 0.1, path, 0, costs)
    _WARM.add(key)


def _name_hidden(message: str, n_known: int) -> str:
    """Name the hidden obstacles in a plant's message: the plant is built from the true world,
    where hidden obstacle ``m`` is ordinary obstacle ``n_known + m`` (``world.obstacles.K`` in
    the kinematic plant's messages, geom ``obstacle_K`` in the twin's)."""
    import re

    def sub(match: re.Match[str]) -> str:
        k = int(match.group(1))
        if k < n_known:
            return match.group(0)
        return f"hidden obstacle {k - n_known} (world.hidden_obstacles.{k - n_known})"

    message = re.sub(r"(?:obstacle )?world\.obstacles\.(\d+)", sub, message)
    return re.sub(r"\bobstacle_(\d+)\b", sub, message)


def _legs(segs: tuple[Any, ...]) -> str:
    return " -> ".join(f"{s.mode.value} {s.length_m:.2f} m" for s in segs)


def run_replanning_mpc_mission(
    scenario: Scenario,
    objective: str | None = None,
    replan: bool = True,
    sim: str = "kinematic",
    seed: int = 0,
    controller: str = "mpc",
    max_rounds: int = 50,
    *,
    disturbance: str = "default",
    horizon: int | None = None,
    progress: Callable[[str], None] | None = None,
    on_plant: Callable[[Any], None] | None = None,
) -> ReplanningMissionResult:
    """A replanning mission executed by the MPC walk follower and the plant's flight.

    Each round plans (or repairs) on the known map and executes the plan up to the first point
    where an unseen hidden obstacle comes within ``planner.sensor_range_m`` (walk pieces with
    :func:`~morphomove.mission.follower.follow_path`, flight pieces with ``Plant.fly``,
    hovering at a cut inside a flight). There the obstacle is added to the map and the route
    repaired from the robot's actual cell. Without ``replan`` the first plan is executed blind.
    Every observed pose is checked against the true obstacles (hidden ones included): inside
    one means ``collided``, and the log ends there. The plant is built from the true world, so
    on the twin a hidden wall is a physical obstacle too.

    The objective (default: the scenario's ``planner.objective``) holds for every round:

    * ``energy`` / ``time`` / ``distance``: the optimal (cell, mode) search of
      :mod:`morphomove.planning.optimal` for the first plan, :func:`repair_path` (local repair
      on the same graph and costs, scratch search as the fall-back) after a sighting; the
      walked and flown pieces are shortcut on the known map when ``planner.shortcut`` is on.
    * ``paper``: Algorithm 1 (:func:`~morphomove.planning.algorithm1.plan_bimodal_grid`) for
      the first plan; after a sighting the rest of its route is kept while free, otherwise
      Algorithm 1 is run again from the robot's cell on the updated map
      (:func:`~morphomove.planning.repair.repair_algorithm1`). Algorithm 1's plans are
      executed as planned (no shortcutting), as :func:`~morphomove.mission.runner.run_mission`
      does. Seen in flight, a new Algorithm 1 plan from the hovering robot lands at the first
      cell it can (paper Sec. IV-A: "it is bound to go down").

    On a plant with a ``clearance_m`` (the twin) the rounds plan with obstacles inflated by it,
    revealed ones included (:func:`~morphomove.mission.runner._with_clearance` on the true
    world picks the inflation, so start and goal stay valid).

    Parameters
    ----------
    scenario : Scenario
    objective : str, optional
        ``paper``, ``energy``, ``time`` or ``distance``.
    replan : bool
        Sense and repair (False: keep the first plan).
    sim, seed, disturbance : str, int, str
        The plant (:func:`~morphomove.sim.registry.make_plant`).
    controller : ``mpc`` or ``open-loop``
        The walk follower.
    max_rounds : int
        Safety bound on planning rounds.
    horizon : int, optional
        MPC horizon (``controller.horizon``).
    progress : callable, optional
        Receives one line per segment, event and sighting.
    on_plant : callable, optional
        Called with the plant once built (e.g. a video recorder).

    Raises
    ------
    ScenarioError
        Start or goal inside a hidden obstacle (``world.hidden_obstacles.N``), or a sensor
        range not beyond the planning inflation (``planner.sensor_range_m``).
    """
    from morphomove.control.base import make_walk_controller, walk_settings
    from morphomove.control.commands import FlyCommand
    from morphomove.mission.follower import follow_path
    from morphomove.mission.metrics import cross_track_errors, rmse
    from morphomove.mission.results import EventKind, MissionEvent, SegmentRun
    from morphomove.mission.runner import _aggregate, _with_clearance
    from morphomove.planning.algorithm1 import plan_bimodal_grid
    from morphomove.planning.plan import Mode, Segment
    from morphomove.planning.shortcut import shortcut_segments
    from morphomove.sim.plant import PlantFailure
    from morphomove.sim.registry import make_plant

    t_wall = time.perf_counter()
    say = progress or (lambda _text: None)
    objective = scenario.spec.planner.objective if objective is None else objective
    params = scenario.params
    truth = _with_hidden(scenario)
    plant = make_plant(sim, params, seed=seed, disturbance=disturbance, scenario=truth)
    if on_plant is not None:
        on_plant(plant)
    infl = _with_clearance(truth, plant, say).spec.planner.inflation_m
    planned = _with_inflation(scenario, infl)
    range_m = scenario.spec.planner.sensor_range_m
    if range_m <= infl:
        raise ScenarioError(
            f"sensor range {range_m} m must exceed the planning inflation {infl:.3f} m, or a "
            "hidden obstacle is seen only from inside its inflated cells",
            "planner.sensor_range_m",
        )
    grid = planned.grid
    res = grid.resolution_m
    hidden = list(scenario.hidden_boxes)
    hidden_occ = [rasterise_boxes(grid.shape, res, [b], infl) for b in hidden]
    true_boxes = list(scenario.boxes) + hidden
    known = np.array(grid.occupied, copy=True)
    paper = objective == "paper"
    costs = None if paper else edge_costs(energy_model(params), objective)
    search = ModalSearch(grid.shape)
    settings = walk_settings(scenario.spec.controller, params, horizon)
    walker = make_walk_controller(controller, params, settings.mpc)
    start_m, goal_m = scenario.start, scenario.goal
    goal = grid.world_to_cell(goal_m)

    _warm_up(paper, costs)

    def first_route(g: VoxelGrid) -> tuple[NDArray[np.int64], int]:
        if paper:
            first_plan = plan_bimodal_grid(g, start_m, goal_m)  # raises NoPathError
            return np.array(first_plan.cells), first_plan.expanded_nodes
        assert costs is not None
        occ = np.array(g.occupied, copy=True)  # writable, as the later searches get
        first = search.search(occ, res, g.world_to_cell(start_m), goal, costs)
        if not first.found:
            raise NoPathError(
                f"no route from start {tuple(start_m)} to goal {tuple(goal_m)} on the initial "
                f"map, not even by flying ({first.expanded} states)"
            )
        return first.path, first.expanded

    t0 = time.perf_counter()
    try:
        cells, expanded0 = first_route(grid)
    except NoPathError:
        own = scenario.spec.planner.inflation_m
        if infl <= own:
            raise
        say("no route with the plant's clearance; planning with the scenario's inflation")
        infl, planned = own, scenario
        grid = planned.grid
        hidden_occ = [rasterise_boxes(grid.shape, res, [b], infl) for b in hidden]
        known = np.array(grid.occupied, copy=True)
        cells, expanded0 = first_route(grid)

    def round_segments(route: NDArray[np.int64]) -> tuple[Any, ...]:
        if paper:
            return cells_to_segments(route, res, touch_and_go=True)
        segs = cells_to_segments(route, res)
        if planned.spec.planner.shortcut:
            ro = known.copy()
            ro.setflags(write=False)
            segs = shortcut_segments(segs, VoxelGrid(ro, res, grid.size_m))
        return segs

    pose = plant.reset(np.array([start_m[0], start_m[1], 0.0]), 0.0)
    poses: list[Any] = [pose]
    modes: list[str] = []
    plans: list[Plan] = []
    replans: list[ReplanEvent] = []
    events: list[MissionEvent] = []
    runs: list[SegmentRun] = []
    executed: list[Segment] = []
    cycle_err: list[NDArray[np.float64]] = []
    all_err: list[NDArray[np.float64]] = []
    seen = [False] * len(hidden)
    status, message = ExitStatus.REACHED, ""
    plan_time, plan_expanded = time.perf_counter() - t0, expanded0

    def event(kind: EventKind, seg: int, detail: str = "", p: Any = None) -> None:
        p = plant.observe() if p is None else p
        xyz = (round(p.x_m, 9), round(p.y_m, 9), round(p.z_m, 9))
        events.append(MissionEvent(round(p.t_s, 9), kind, xyz, seg, detail))
        say(
            f"[t = {p.t_s:7.2f} s] {kind.value:<12} segment {seg} at "
            f"({p.x_m:.3f}, {p.y_m:.3f}, {p.z_m:.3f})" + (f": {detail}" if detail else "")
        )

    def first_hit(new_poses: list[Any]) -> int | None:
        for n, p in enumerate(new_poses):
            for lo, hi in true_boxes:
                if all(a <= v <= b for v, a, b in zip(p.xyz, lo, hi, strict=True)):
                    return n
        return None

    for _ in range(max_rounds):
        segs = round_segments(cells)
        round_plan = Plan(segs, plan_expanded, plan_time, objective)
        round_plan = round_plan.with_extras(estimate_plan(round_plan, params).to_json())
        plans.append(round_plan)
        if len(plans) == 1:
            say(f"planned {scenario.name} ({objective}): {_legs(segs)} ({plan_time:.3f} s)")
        sight = _first_sighting(segs, hidden, seen, range_m, res / 2) if replan else None
        if sight is not None:  # already in range where the robot stands: sense before moving
            at = plant.observe().xyz
            near = [n for n in range(len(hidden)) if not seen[n]]
            near = [n for n in near if box_distance_m(at, hidden[n]) <= range_m]
            if near:
                sight = (-1, at, near)
        todo = list(segs) if sight is None else list(segs[: sight[0] + 1])
        for si, seg in enumerate(todo):
            pts = np.array(seg.points, dtype=float)
            cut = sight is not None and si == sight[0]
            if cut:
                assert sight is not None
                pts = _cut(pts, sight[1])
            here_m = plant.observe().xyz
            if si == 0:  # the round starts where the robot is, not at its cell's centre
                pts[0] = here_m if seg.mode is Mode.FLY or here_m[2] > 1e-6 else (*here_m[:2], 0.0)
            if sight is None and si == len(todo) - 1:
                g = np.asarray(goal_m, dtype=float)
                if np.linalg.norm(pts[-1] - g) > 1e-9:  # the goal, not its cell's centre:
                    if len(pts) > 2 and np.linalg.norm(pts[-1] - g) <= res:
                        pts[-1] = g  # in place of the centre (no little step back at the end)
                    else:
                        pts = np.vstack([pts, g])
            if len(pts) < 2 or float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) < 1e-9:
                continue
            k = len(executed)
            executed.append(Segment(seg.mode, pts))
            first_pose = len(poses) - 1
            length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
            fail: ExitStatus | None = None
            if seg.mode is Mode.WALK:
                modes.append("walk")
                event(EventKind.WALK_START, k, f"{len(pts)} points, {length:.2f} m")
                log = follow_path(plant, pts, walker, settings)
                new_poses = log.poses[1:]
                hit = first_hit(new_poses)
                if hit is not None:
                    new_poses = new_poses[: hit + 1]
                poses.extend(new_poses)
                limit = len(new_poses)
                ends = np.array([e for e in log.cycle_end_index[1:] if e <= limit], dtype=int)
                xy = np.array([[p.x_m, p.y_m] for p in log.poses[: limit + 1]])
                ce = cross_track_errors(xy[ends], pts) if len(ends) else np.zeros(0)
                ae = cross_track_errors(xy[1:], pts) if len(xy) > 1 else np.zeros(0)
                cycle_err.append(ce)
                all_err.append(ae)
                fail = log.status if log.status is not ExitStatus.REACHED else None
                runs.append(
                    SegmentRun(
                        k,
                        "walk",
                        first_pose,
                        len(poses) - 1,
                        _aggregate([ce], [ae], log.goal_distance_m),
                        ExitStatus.COLLIDED if hit is not None else log.status,
                        tuple(int(e) + first_pose for e in ends),
                        pts,
                    )
                )
                if hit is None:
                    event(
                        EventKind.WALK_END,
                        k,
                        f"{len(ends)} gait cycles, RMSE {rmse(ce) * 100:.2f} cm, "
                        f"{log.goal_distance_m * 100:.2f} cm from the segment end",
                    )
                message = log.message
            else:
                modes.append("fly")
                land = bool(pts[-1, 2] <= 1e-9) and not cut
                airborne = plant.observe().z_m > 1e-6
                kind = EventKind.TAKE_OFF
                event(
                    kind,
                    k,
                    f"{len(pts)} points, {length:.2f} m"
                    + (" (from the hover)" if airborne else ""),
                )
                try:
                    new_poses = plant.fly(FlyCommand(pts, land=land))
                except PlantFailure as exc:
                    new_poses, fail, message = [], exc.status, str(exc)
                hit = first_hit(new_poses)
                if hit is not None:
                    new_poses = new_poses[: hit + 1]
                poses.extend(new_poses)
                runs.append(
                    SegmentRun(
                        k,
                        "fly",
                        first_pose,
                        len(poses) - 1,
                        None,
                        ExitStatus.COLLIDED if hit is not None else (fail or ExitStatus.REACHED),
                        (),
                        pts,
                    )
                )
                if land and hit is None and fail is None:
                    event(EventKind.LANDING, k)
            if hit is not None:
                status, message = ExitStatus.COLLIDED, "the body entered an obstacle"
                if hidden:
                    p = poses[-1]
                    inside = [
                        n
                        for n, (lo, hi) in enumerate(hidden)
                        if all(a <= v <= b for v, a, b in zip(p.xyz, lo, hi, strict=True))
                    ]
                    if inside:
                        message = f"the body entered hidden obstacle {inside[0]}"
                event(EventKind.FAILURE, k, message, poses[-1])
                break
            if fail is not None:
                status, message = fail, _name_hidden(message, len(scenario.boxes))
                event(EventKind.FAILURE, k, message)
                break
        if status is not ExitStatus.REACHED or sight is None:
            break
        # sense, update the map, repair from where the robot actually is
        now = plant.observe()
        pos = now.xyz
        new = sight[2]
        for n in new:
            seen[n] = True
            known |= hidden_occ[n]
        here = grid.world_to_cell(pos if pos[2] > 1e-6 else (pos[0], pos[1], 0.0))
        centres = grid.cell_to_world(cells)
        centres[cells[:, 2] == 0, 2] = 0.0
        rest = cells[int(np.argmin(np.linalg.norm(centres - pos, axis=1))) :]
        path = np.vstack([np.asarray(here, dtype=np.int64)[None, :], rest])
        if known[here]:
            rep = None
        elif paper:
            known_grid = VoxelGrid(known.copy(), res, grid.size_m)
            algorithm1 = partial(plan_bimodal_grid, known_grid, goal_m=goal_m)
            rep = keep_or_replan(known_grid, path, 0, algorithm1)
        else:
            assert costs is not None
            rep = repair_path(search, known, res, path, 0, costs)
        position = (float(pos[0]), float(pos[1]), float(pos[2]))
        dist = min(box_distance_m(pos, hidden[n]) for n in new)
        seen_txt = ", ".join(
            f"hidden obstacle {n} [{', '.join(f'{v:g}' for v in hidden[n][0])}]-"
            f"[{', '.join(f'{v:g}' for v in hidden[n][1])}]"
            for n in new
        )
        if rep is None:
            status = ExitStatus.NO_PATH
            message = "the robot stands inside the inflated cells of a revealed obstacle"
            replans.append(
                ReplanEvent(len(poses) - 1, position, tuple(new), "none", 0, 0.0, now.t_s, dist)
            )
            say(f"[t = {now.t_s:7.2f} s] revealed     {seen_txt} {dist:.2f} m away: {message}")
            break
        ev = ReplanEvent(
            len(poses) - 1,
            position,
            tuple(new),
            rep.method,
            rep.expanded,
            rep.time_s,
            now.t_s,
            dist,
        )
        replans.append(ev)
        how = {
            "intact": "the plan stays intact",
            "repair": "local repair",
            "scratch": "Algorithm 1 again from here" if paper else "search from scratch",
        }[rep.method]
        say(
            f"[t = {now.t_s:7.2f} s] revealed     {seen_txt} {dist:.2f} m away, robot at "
            f"({pos[0]:.3f}, {pos[1]:.3f}, {pos[2]:.3f}): {how}, {rep.expanded} states "
            f"expanded, {rep.time_s * 1e3:.2f} ms"
        )
        if not rep.found:
            status, message = ExitStatus.NO_PATH, "no route on the updated map"
            say(f"[t = {now.t_s:7.2f} s] no route to the goal on the updated map")
            break
        cells = rep.path
        plan_time, plan_expanded = rep.time_s, rep.expanded
        if rep.method != "intact":
            say(f"{' ' * 17}new plan: {_legs(round_segments(cells))}")
    else:
        status, message = ExitStatus.TIMED_OUT, f"more than {max_rounds} planning rounds"
    final = poses[-1]  # the log ends at a collision; a kinematic plant would walk on
    goal_dist = float(np.linalg.norm(final.xy - np.asarray(goal_m[:2])))
    last = max(len(executed) - 1, 0)
    if status is ExitStatus.REACHED:
        if (
            goal_dist <= settings.goal_tolerance_m
            and abs(final.z_m - goal_m[2]) <= settings.goal_tolerance_m
        ):
            event(EventKind.GOAL_REACHED, last, f"{goal_dist * 100:.2f} cm from the goal")
        else:
            status = ExitStatus.TIMED_OUT
            message = (
                f"mission ended {goal_dist:.3f} m from the goal (tolerance "
                f"{settings.goal_tolerance_m} m)"
            )
            event(EventKind.FAILURE, last, message)
    mission = MissionResult(
        status=status,
        plan=plans[0],
        poses=poses,
        events=events,
        modes_executed=modes,
        segments=runs,
        metrics=_aggregate(cycle_err, all_err, goal_dist),
        sim=sim,
        seed=seed,
        message=message if status is not ExitStatus.REACHED else "",
        wall_time_s=time.perf_counter() - t_wall,
    )
    travelled = Plan(tuple(executed), 0, 0.0, objective)
    travelled = travelled.with_extras(estimate_plan(travelled, params).to_json())
    return ReplanningMissionResult(
        mission=mission,
        objective=objective,
        replan=replan,
        plans=tuple(plans),
        executed=travelled,
        replans=tuple(replans),
        hidden_boxes=tuple(hidden),
        inflation_m=infl,
    )
