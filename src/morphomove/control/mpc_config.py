"""The MPC path follower's settings (paper Table II), apart from the CasADi solver itself.

:class:`MPCConfig` is what a walk controller is built with (``WalkSettings.mpc``) and what the
scenario's ``controller:`` section turns into; it lives here, NumPy-free and CasADi-free, so
that the controller protocols (:mod:`morphomove.control.base`) import no implementation. The
QP solvers it may name are the registry ``roles.QP_SOLVERS`` (CasADi ``conic`` plugins, each a
:class:`QPSolverPlugin` constant below, loaded only when asked for).

:func:`penalised_stages` is the cost's set ``P`` of :mod:`morphomove.control.mpc`: the stages
whose predicted positions are penalised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from morphomove import roles
from morphomove.errors import ParameterError

Penalise = Literal["cycle_end", "all"]
OnFailure = Literal["raise", "hold"]


@dataclass(frozen=True)
class QPSolverPlugin:
    """A CasADi ``conic`` plugin the MPC's box QP may be solved with (``controller.solver``).

    Attributes
    ----------
    plugin : the plugin's name as :func:`casadi.conic` takes it
    """

    plugin: str


DAQP = QPSolverPlugin("daqp")
"""DAQP: an exact dual active-set method (the default)."""
QPOASES = QPSolverPlugin("qpoases")
"""qpOASES: an online active-set method."""
OSQP = QPSolverPlugin("osqp")
"""OSQP: ADMM, run to tight tolerances."""
QRQP = QPSolverPlugin("qrqp")
"""CasADi's own active-set QP solver."""
HIGHS = QPSolverPlugin("highs")
"""HiGHS: its QP solver."""

SUPPORTED_SOLVERS: tuple[str, ...] = tuple(roles.QP_SOLVERS.names())
"""The built-in QP solvers (``roles.QP_SOLVERS``): the CasADi ``conic`` plugins that build and
pass the optimality check on this box QP. ``controller.solver`` is checked against the registry
when the scenario is validated, so a misspelt plugin is refused before CasADi prints its
multi-line plugin-loading errors."""


@dataclass(frozen=True)
class MPCConfig:
    """MPC settings (paper Table II defaults).

    Attributes
    ----------
    horizon : N, sub-steps predicted (>= 2: two sub-steps per gait cycle)
    q_diag : (Q_x, Q_y) state weights
    r : input weight R
    bound_m : bound on each sub-step length along its diagonal [m]; ``None``: a_max (eq. amax)
    penalise : ``"cycle_end"`` (stages 2, 4, ...; default) or ``"all"`` (every stage 1..N)
    solver : CasADi ``conic`` plugin, a name of ``roles.QP_SOLVERS``
    on_failure : ``"raise"`` a ControlError, or ``"hold"`` still (zero sub-steps)

    Raises
    ------
    ParameterError
        On ``controller.NAME`` for a setting out of its range or an unknown solver.
    """

    horizon: int = 3
    q_diag: tuple[float, float] = (3.0, 3.0)
    r: float = 0.2
    bound_m: float | None = None
    penalise: Penalise = "cycle_end"
    solver: str = "daqp"
    on_failure: OnFailure = "raise"

    def __post_init__(self) -> None:
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int) or self.horizon < 2:
            raise ParameterError(
                f"must be an integer >= 2, got {self.horizon!r}: the follower applies two "
                "sub-steps (one per diagonal pair) per gait cycle, as in the paper, so N = 1 "
                "would only ever step pair 0",
                "controller.horizon",
            )
        if any(not (q > 0 and math.isfinite(q)) for q in self.q_diag) or len(self.q_diag) != 2:
            raise ParameterError(
                f"needs two positive weights, got {self.q_diag!r}", "controller.q_diag"
            )
        if not (self.r > 0 and math.isfinite(self.r)):
            raise ParameterError(f"must be positive, got {self.r!r}", "controller.r")
        if self.bound_m is not None and not (self.bound_m > 0 and math.isfinite(self.bound_m)):
            raise ParameterError(f"must be positive, got {self.bound_m!r}", "controller.bound_m")
        if self.penalise not in ("cycle_end", "all"):
            raise ParameterError(
                f"must be cycle_end or all, got {self.penalise!r}", "controller.penalise"
            )
        if self.solver not in roles.QP_SOLVERS:
            raise ParameterError(roles.QP_SOLVERS.unknown(self.solver), "controller.solver")
        if self.on_failure not in ("raise", "hold"):
            raise ParameterError(
                f"must be raise or hold, got {self.on_failure!r}", "controller.on_failure"
            )


def penalised_stages(horizon: int, penalise: Penalise = "cycle_end") -> tuple[int, ...]:
    """The stages ``k`` (1-based, after ``k`` sub-steps) whose positions enter the cost."""
    if penalise == "all" or horizon == 1:
        return tuple(range(1, horizon + 1))
    return tuple(range(2, horizon + 1, 2))
