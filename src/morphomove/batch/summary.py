"""Statistics of a sweep per cell: mean, standard deviation and percentiles of every metric.

A group is one cell (one combination of the swept values) and, for walk sweeps, one
controller. Over its completed trials (``status`` ``ok``) each numeric metric gets its mean,
population standard deviation and the :data:`PERCENTILES`; failed trials are counted, never
averaged. The clock columns (:data:`~morphomove.batch.trial.TIMING_COLUMNS`) are left out, so
the summary of the same sweep is the same on every backend and for any ``--jobs``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from morphomove.batch.store import HEAD_COLUMNS, STATUS_COLUMNS
from morphomove.batch.trial import TIMING_COLUMNS

PERCENTILES = (5, 25, 50, 75, 95)
"""The percentiles given per metric (``p5`` ... ``p95``; NumPy's linear interpolation)."""


def percentiles(rows: np.ndarray) -> np.ndarray:
    """The :data:`PERCENTILES` of each row of the 2-D float array ``rows`` (finite values,
    at least one per row), shape ``(len(PERCENTILES), rows)``.

    NumPy's ``percentile`` with its default linear method, to the bit: virtual index
    ``(n - 1) q``, the sorted neighbours ``a`` and ``b`` at its floor and ceiling and
    ``a + (b - a) g`` for a fraction ``g`` below one half, ``b - (b - a)(1 - g)`` from one
    half (NumPy's ``_lerp``). Written out because ``np.percentile`` imports ``numpy.ma``
    on its first call, a noticeable share of a short sweep's start-up."""
    ordered = np.sort(rows, axis=1)
    n = ordered.shape[1]
    virtual = (n - 1) * (np.asarray(PERCENTILES) / 100)
    below = np.floor(virtual)
    above = below + 1
    last = virtual >= n - 1
    below[last] = above[last] = -1
    gamma = virtual - below
    a = ordered[:, below.astype(np.intp)]
    b = ordered[:, above.astype(np.intp)]
    diff = b - a
    return np.where(gamma >= 0.5, b - diff * (1 - gamma), a + diff * gamma).T


def metric_stats(values: Sequence[float]) -> dict[str, float]:
    """``{"mean", "std", "p5", ..., "p95"}`` of ``values`` (at least one)."""
    a = np.asarray(values, dtype=float)
    out = {"mean": float(a.mean()), "std": float(a.std())}
    for p, v in zip(PERCENTILES, percentiles(a[np.newaxis])[:, 0], strict=True):
        out[f"p{p}"] = float(v)
    return out


def columns_stats(columns: dict[str, list[float]]) -> dict[str, dict[str, float]]:
    """:func:`metric_stats` of every column (each at least one value), in the columns' order.

    The columns of one length are stacked row by row and reduced along the rows, one NumPy
    call per statistic instead of one per column (the same numbers: each row is reduced as
    its own contiguous array)."""
    by_length: dict[int, list[str]] = {}
    for name, values in columns.items():
        by_length.setdefault(len(values), []).append(name)
    stats: dict[str, dict[str, float]] = {}
    for names in by_length.values():
        a = np.array([columns[name] for name in names], dtype=float)
        means, stds = a.mean(axis=1), a.std(axis=1)
        pcts = percentiles(a)
        for i, name in enumerate(names):
            stats[name] = {"mean": float(means[i]), "std": float(stds[i])}
            for j, p in enumerate(PERCENTILES):
                stats[name][f"p{p}"] = float(pcts[j, i])
    return {name: stats[name] for name in columns}


def summarise(rows: Iterable[dict[str, Any]], keys: Sequence[str]) -> list[dict[str, Any]]:
    """One entry per cell and controller, in cell order: ``{"cell", "controller", "params":
    {key: value}, "trials", "failed", "outcomes": {outcome: count}, "metrics": {name:
    metric_stats}}`` for the results-table ``rows`` of a sweep over ``keys``."""
    groups: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for row in sorted(rows, key=lambda r: int(r["trial"])):
        groups.setdefault((int(row["cell"]), str(row.get("controller", ""))), []).append(row)
    skip = {*HEAD_COLUMNS, *STATUS_COLUMNS, *TIMING_COLUMNS, *keys}
    out = []
    for (cell, controller), these in sorted(groups.items()):
        ok = [r for r in these if r["status"] == "ok"]
        outcomes: dict[str, int] = {}
        for r in ok:
            outcomes[str(r["outcome"])] = outcomes.get(str(r["outcome"]), 0) + 1
        names: list[str] = []
        for r in ok:
            names += [k for k, v in r.items() if k not in skip and k not in names and _num(v)]
        columns = {name: [float(r[name]) for r in ok if _num(r.get(name))] for name in names}
        metrics = columns_stats({name: values for name, values in columns.items() if values})
        out.append(
            {
                "cell": cell,
                "controller": controller,
                "params": {k: these[0].get(k) for k in keys},
                "trials": len(these),
                "failed": len(these) - len(ok),
                "outcomes": dict(sorted(outcomes.items())),
                "metrics": metrics,
            }
        )
    return out


def _num(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and np.isfinite(value)


def format_summary(groups: Sequence[dict[str, Any]], metric: str, keys: Sequence[str]) -> str:
    """A fixed-width table of ``metric`` (mean ± std, median) per group."""
    head = "".join(f"{k:>22}" for k in keys)
    lines = [
        f"{head}{'controller':>12}{'trials':>8}{'failed':>8}{metric + ' mean ± std':>26}"
        f"{'median':>12}"
    ]
    for g in groups:
        vals = "".join(f"{_short(g['params'].get(k)):>22}" for k in keys)
        m = g["metrics"].get(metric)
        stat = f"{m['mean']:>14.5g} ± {m['std']:<9.3g}" if m else f"{'-':>26}"
        med = f"{m['p50']:>12.5g}" if m else f"{'-':>12}"
        lines.append(f"{vals}{g['controller']:>12}{g['trials']:>8}{g['failed']:>8}{stat}{med}")
    return "\n".join(lines)


def _short(value: Any) -> str:
    text = f"{value:.4g}" if isinstance(value, float) else str(value)
    return text if len(text) <= 20 else text[:17] + "..."
