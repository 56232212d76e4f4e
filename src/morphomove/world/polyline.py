"""Polyline clean-up shared by the flight reference and the plants' point-mass flight."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def simplify_polyline(points_m: ArrayLike, tol: float = 1e-9) -> NDArray[np.float64]:
    """Drop repeated points and interior points on the straight line of their neighbours.

    Parameters
    ----------
    points_m : (K, D) float array, D = 2 or 3 [m]
    tol : a point within ``tol`` [m] of the previous kept one is a repeat; an interior point
        whose turn has a sine of at most ``tol`` is on the line (a reversal is always kept)

    Returns
    -------
    (M, D) float array, M <= K, first and last points kept.
    """
    pts_in = np.asarray(points_m, dtype=float)
    pts = [pts_in[0]]
    for p in pts_in[1:]:
        if np.linalg.norm(p - pts[-1]) > tol:
            pts.append(p)
    if len(pts) < 3:
        return np.asarray(pts, dtype=float)
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        u = pts[i] - out[-1]
        v = pts[i + 1] - pts[i]
        cross = np.linalg.norm(np.cross(u, v)) if len(u) == 3 else abs(u[0] * v[1] - u[1] * v[0])
        if cross > tol * np.linalg.norm(u) * np.linalg.norm(v) or float(np.dot(u, v)) < 0:
            out.append(pts[i])
    out.append(pts[-1])
    return np.asarray(out, dtype=float)
