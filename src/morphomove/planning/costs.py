"""The cost of an edge and of any :class:`Plan` under the energy and time model, per objective.

The paper's planner (Section IV, Algorithm 1) has no notion of cost beyond grid distance: it
walks whenever it can (lines 1-8) and takes off from the explored ground cell nearest the goal
(lines 9-14). To compare routes and to search for the cheapest one (:mod:`.optimal`) we need what
a metre of walking and a metre of flying cost in joules and seconds. Every number derives from
:class:`~morphomove.robot.MorphoGearParams` (so the scenario's ``robot:`` key overrides it).
The model itself (walking by the canter gait, flying by momentum theory, the battery
cross-check) is :mod:`.energy`, re-exported here.

Costs of a route (see :func:`estimate_plan`): walk segments cost their polyline length at the
walking rates; fly segments cost every piece as :mod:`.energy` prices it, plus a take-off when
the segment starts on the ground (z = 0) and a landing when it ends on the ground. The search
of :mod:`.optimal` uses exactly these edge costs, so its optimum and this estimate agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from morphomove.planning.energy import SERVO_COUNT, EnergyModel, energy_model, hover_endurance_s
from morphomove.planning.plan import Mode, Plan
from morphomove.robot import MorphoGearParams

__all__ = [
    "GROUND_EPS_M",
    "OBJECTIVES",
    "SERVO_COUNT",
    "CostWeights",
    "EdgeCosts",
    "EnergyModel",
    "PlanCost",
    "edge_costs",
    "energy_model",
    "estimate_plan",
    "flight_piece_cost",
    "hover_endurance_s",
    "objective_weights",
    "path_move_costs",
    "plan_extras",
]

GROUND_EPS_M = 1e-9
"""A point with ``z <= GROUND_EPS_M`` stands on the ground."""

OBJECTIVES = ("energy", "time", "distance")
"""Objectives of the optimal search (``paper`` is Algorithm 1, not a cost)."""


@dataclass(frozen=True)
class CostWeights:
    """The objective as weights of energy [1/J], time [1/s] and length [1/m] in one cost.

    ``energy`` is (1, 0, 0), ``time`` (0, 1, 0), ``distance`` (0, 0, 1); the search minimises
    ``w_energy E + w_time T + w_length L`` summed over edges.
    """

    energy: float
    time: float
    length: float


def objective_weights(objective: str) -> CostWeights:
    """The :class:`CostWeights` of ``energy``, ``time`` or ``distance``.

    Raises
    ------
    ValueError
        For any other name (the schema already restricts ``planner.objective``).
    """
    table = {
        "energy": CostWeights(1.0, 0.0, 0.0),
        "time": CostWeights(0.0, 1.0, 0.0),
        "distance": CostWeights(0.0, 0.0, 1.0),
    }
    if objective not in table:
        raise ValueError(f"objective must be one of {', '.join(table)}, got {objective!r}")
    return table[objective]


@dataclass(frozen=True)
class EdgeCosts:
    """Scalar coefficients of the edge costs for one objective (what the numba kernel needs).

    A walk edge of length ``L`` costs ``walk_per_m * L``. A flight piece ``(dh, dz)`` costs
    ``fly_time_coef * max(dh / fly_speed, |dz| / climb_speed) + climb_per_m * max(dz, 0)
    + length_coef * sqrt(dh^2 + dz^2)``. A take-off / landing adds ``takeoff`` / ``landing``.
    ``heuristic_per_m`` times the straight-line distance never exceeds the cost of any route
    (admissible and consistent): it is the sum, per term, of the cheapest rate of any move.
    """

    walk_per_m: float
    fly_time_coef: float
    fly_speed_m_s: float
    climb_speed_m_s: float
    climb_per_m: float
    length_coef: float
    takeoff: float
    landing: float
    heuristic_per_m: float

    @property
    def level_flight_per_m(self) -> float:
        """Cost of one metre of level flight at cruise speed."""
        return self.fly_time_coef / self.fly_speed_m_s + self.length_coef

    def kernel_vector(self) -> NDArray[np.float64]:
        """The coefficients as the numba kernels of :mod:`.optimal` read them.

        Returns
        -------
        (10,) float array
            ``[walk_per_m, fly_time_coef, 1 / fly_speed, 1 / climb_speed, climb_per_m,
            length_coef, takeoff, landing, heuristic_per_m, lattice]`` where ``lattice`` is 1
            when walking costs at least level flight per metre (the lattice heuristic of
            :mod:`.optimal` is then a valid bound), else 0.
        """
        return np.array(
            [
                self.walk_per_m,
                self.fly_time_coef,
                1.0 / self.fly_speed_m_s,
                1.0 / self.climb_speed_m_s,
                self.climb_per_m,
                self.length_coef,
                self.takeoff,
                self.landing,
                self.heuristic_per_m,
                1.0 if self.walk_per_m >= self.level_flight_per_m - 1e-12 else 0.0,
            ],
            dtype=np.float64,
        )


def path_move_costs(
    path: NDArray[np.int64], resolution_m: float, costs: EdgeCosts
) -> NDArray[np.float64]:
    """Objective cost of each move of a cell path, as the search of :mod:`.optimal` charges it.

    Parameters
    ----------
    path : (M, 3) int array of cells
    resolution_m : float
        Cell edge [m].
    costs : EdgeCosts
        The objective.

    Returns
    -------
    (M - 1,) float array.
    """
    res = resolution_m
    a = np.asarray(path[:-1], dtype=float)
    b = np.asarray(path[1:], dtype=float)
    d = b - a
    dh = res * np.hypot(d[:, 0], d[:, 1])
    dz = res * d[:, 2]
    walk = (a[:, 2] == 0) & (b[:, 2] == 0)
    takeoff = (a[:, 2] == 0) & (b[:, 2] > 0)
    landing = (a[:, 2] > 0) & (b[:, 2] == 0)
    dz = np.where(takeoff, 1.5 * res, np.where(landing, -1.5 * res, dz))
    t = np.maximum(dh / costs.fly_speed_m_s, np.abs(dz) / costs.climb_speed_m_s)
    fly = (
        costs.fly_time_coef * t
        + costs.climb_per_m * np.maximum(dz, 0.0)
        + costs.length_coef * np.hypot(dh, dz)
    )
    out = np.where(walk, costs.walk_per_m * dh, fly)
    out = out + np.where(takeoff, costs.takeoff, 0.0) + np.where(landing, costs.landing, 0.0)
    return np.asarray(out, dtype=np.float64)


def edge_costs(model: EnergyModel, objective: str) -> EdgeCosts:
    """The :class:`EdgeCosts` of ``objective`` under ``model``."""
    w = objective_weights(objective)
    vw = model.walk_speed_m_s
    walk_per_m = w.energy * model.walk_power_w / vw + w.time / vw + w.length
    fly_time_coef = w.energy * model.fly_power_w + w.time
    # Fastest flight: both axes saturated, |v| = sqrt(v_fly^2 + v_climb^2).
    v_air = math.hypot(model.fly_speed_m_s, model.climb_speed_m_s)
    h_energy = min(model.walk_power_w / vw, model.fly_power_w / v_air)
    h_time = min(1.0 / vw, 1.0 / v_air)
    return EdgeCosts(
        walk_per_m=walk_per_m,
        fly_time_coef=fly_time_coef,
        fly_speed_m_s=model.fly_speed_m_s,
        climb_speed_m_s=model.climb_speed_m_s,
        climb_per_m=w.energy * model.climb_energy_j_per_m,
        length_coef=w.length,
        takeoff=w.energy * model.takeoff_energy_j + w.time * model.takeoff_time_s,
        landing=w.energy * model.landing_energy_j + w.time * model.landing_time_s,
        heuristic_per_m=w.energy * h_energy + w.time * h_time + w.length,
    )


@dataclass(frozen=True)
class PlanCost:
    """Energy, time and length of a route under the model.

    Attributes
    ----------
    energy_j, time_s, length_m : float
        Totals [J], [s], [m].
    walk_m, fly_m : float
        Length walked and flown [m].
    takeoffs, landings : int
        Mode switches counted (a fly segment starting / ending at z = 0).
    """

    energy_j: float
    time_s: float
    length_m: float
    walk_m: float
    fly_m: float
    takeoffs: int
    landings: int

    def to_json(self) -> dict[str, Any]:
        """``{"energy_j", "time_s", ...}`` as plain floats and ints."""
        return {
            "energy_j": float(self.energy_j),
            "time_s": float(self.time_s),
            "walk_m": float(self.walk_m),
            "fly_m": float(self.fly_m),
            "takeoffs": int(self.takeoffs),
            "landings": int(self.landings),
        }


def flight_piece_cost(
    model: EnergyModel, points: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Energy [J] and time [s] of each piece of a flown polyline.

    Parameters
    ----------
    points : (K, 3) float array [m]

    Returns
    -------
    (K - 1,) float arrays: energy and time of each piece (helper of :func:`estimate_plan`).
    """
    d = np.diff(np.asarray(points, dtype=float), axis=0)
    dh = np.hypot(d[:, 0], d[:, 1])
    dz = d[:, 2]
    t = np.maximum(dh / model.fly_speed_m_s, np.abs(dz) / model.climb_speed_m_s)
    e = model.fly_power_w * t + model.climb_energy_j_per_m * np.maximum(dz, 0.0)
    return e, t


def estimate_plan(plan: Plan, params_or_model: MorphoGearParams | EnergyModel) -> PlanCost:
    """Energy and time of any :class:`Plan` (the paper's included) under the model.

    Walk segments cost their length at the walking rates; fly segments cost every piece as in
    the module docstring, plus a take-off when the segment's first point is on the ground
    (``z <= 1e-9``) and a landing when its last point is.
    """
    model = (
        params_or_model
        if isinstance(params_or_model, EnergyModel)
        else energy_model(params_or_model)
    )
    energy = time = walk = fly = 0.0
    takeoffs = landings = 0
    for seg in plan.segments:
        pts = np.asarray(seg.points, dtype=float)
        length = seg.length_m
        if seg.mode is Mode.WALK:
            walk += length
            time += length / model.walk_speed_m_s
            energy += length * model.walk_energy_j_per_m
            continue
        fly += length
        if len(pts) >= 2:
            e, t = flight_piece_cost(model, pts)
            energy += float(e.sum())
            time += float(t.sum())
        if len(pts) and pts[0, 2] <= GROUND_EPS_M:
            takeoffs += 1
            energy += model.takeoff_energy_j
            time += model.takeoff_time_s
        if len(pts) and pts[-1, 2] <= GROUND_EPS_M:
            landings += 1
            energy += model.landing_energy_j
            time += model.landing_time_s
    return PlanCost(
        energy_j=energy,
        time_s=time,
        length_m=walk + fly,
        walk_m=walk,
        fly_m=fly,
        takeoffs=takeoffs,
        landings=landings,
    )


def plan_extras(plan: Plan, params: MorphoGearParams) -> dict[str, Any]:
    """``{"energy_j", "time_s", ...}`` of a plan, for :attr:`Plan.extras` / ``plan --json``."""
    return estimate_plan(plan, params).to_json()
