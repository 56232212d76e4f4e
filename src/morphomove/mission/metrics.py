"""Path-following metrics of paper Table III: cross-track error, RMSE, max, final, improvement.

The error of a sample is the horizontal distance from the body's position to the reference
polyline (the ``experiment --json`` contract). Pure functions over arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


def cross_track_errors(xy_m: ArrayLike, polyline_m: ArrayLike) -> NDArray[np.float64]:
    """Horizontal distance of each point to the polyline.

    Parameters
    ----------
    xy_m : (S, 2|3) points [m] (z ignored)
    polyline_m : (K, 2|3) reference vertices [m] (z ignored), K >= 1

    Returns
    -------
    (S,) float array [m]
    """
    p = np.asarray(xy_m, dtype=float).reshape(-1, np.shape(xy_m)[-1])[:, :2]
    poly = np.asarray(polyline_m, dtype=float)
    poly = poly.reshape(-1, poly.shape[-1])[:, :2]
    if len(poly) == 1:
        return np.asarray(np.linalg.norm(p - poly[0], axis=1), dtype=float)
    a, b = poly[:-1], poly[1:]
    d = b - a  # (K-1, 2)
    len2 = np.einsum("ij,ij->i", d, d)
    len2 = np.where(len2 > 0, len2, 1.0)
    rel = p[:, None, :] - a[None, :, :]  # (S, K-1, 2)
    t = np.clip(np.einsum("skj,kj->sk", rel, d) / len2, 0.0, 1.0)
    foot = a[None] + t[..., None] * d[None]
    dist = np.linalg.norm(p[:, None, :] - foot, axis=2)
    return np.asarray(dist.min(axis=1), dtype=float)


def rmse(errors_m: ArrayLike) -> float:
    """Root mean square of the errors [m] (0 for no samples)."""
    e = np.asarray(errors_m, dtype=float)
    return float(np.sqrt(np.mean(e**2))) if e.size else 0.0


def improvement_percent(without: float, with_: float) -> float:
    """``100 (without - with) / without``: the paper's "percentage improvement with MPC"."""
    return 100.0 * (without - with_) / without if without > 0 else 0.0


@dataclass(frozen=True)
class TrackingMetrics:
    """Errors of one run [m].

    Attributes
    ----------
    rmse_m, max_error_m, final_error_m : over the cycle-end samples (the state x(k) of eq. (X));
        ``final`` is the cross-track error of the last sample
    substep_rmse_m, substep_max_error_m : over every plant sample, including the gait's
        mid-cycle zig-zag of ``a sin(theta)``
    goal_distance_m : distance from the last sample to the reference's end point
    samples : number of cycle-end samples
    """

    rmse_m: float
    max_error_m: float
    final_error_m: float
    substep_rmse_m: float
    substep_max_error_m: float
    goal_distance_m: float
    samples: int

    def to_json(self) -> dict[str, float | int]:
        """The metric keys of the JSON outputs."""
        return {
            "rmse_m": self.rmse_m,
            "max_error_m": self.max_error_m,
            "final_error_m": self.final_error_m,
            "substep_rmse_m": self.substep_rmse_m,
            "substep_max_error_m": self.substep_max_error_m,
            "goal_distance_m": self.goal_distance_m,
            "samples": self.samples,
        }


def metrics_from_errors(
    cycle_errors_m: Sequence[NDArray[np.float64]],
    sample_errors_m: Sequence[NDArray[np.float64]],
    goal_distance_m: float,
) -> TrackingMetrics | None:
    """Metrics over one or several walks from their cross-track errors [m] (``None`` when
    nothing was walked): the walks' cycle-end errors together give the headline figures, their
    every-sample errors the ``substep_`` ones; ``final_error_m`` is the last walk's last
    cycle-end error (0 when it ended before a cycle did)."""
    if not cycle_errors_m:
        return None
    ce = np.concatenate(cycle_errors_m)
    ae = np.concatenate(sample_errors_m)
    return TrackingMetrics(
        rmse_m=rmse(ce),
        max_error_m=float(ce.max()) if ce.size else 0.0,
        final_error_m=float(cycle_errors_m[-1][-1]) if cycle_errors_m[-1].size else 0.0,
        substep_rmse_m=rmse(ae),
        substep_max_error_m=float(ae.max()) if ae.size else 0.0,
        goal_distance_m=goal_distance_m,
        samples=int(ce.size),
    )


def tracking_metrics(
    cycle_xy_m: ArrayLike, all_xy_m: ArrayLike, polyline_m: ArrayLike
) -> TrackingMetrics:
    """Metrics from the cycle-end positions ``(C, 2)`` and every sample ``(S, 2)`` [m]."""
    allxy = np.asarray(all_xy_m, dtype=float)
    poly = np.asarray(polyline_m, dtype=float)
    end = poly.reshape(-1, poly.shape[-1])[-1, :2]
    last = allxy.reshape(-1, allxy.shape[-1])[-1, :2]
    out = metrics_from_errors(
        [cross_track_errors(cycle_xy_m, polyline_m)],
        [cross_track_errors(allxy, polyline_m)],
        float(np.linalg.norm(last - end)),
    )
    assert out is not None  # one walk given
    return out
