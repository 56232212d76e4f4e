"""Shared helpers of the batch tests: a small kinematic walk sweep and table comparison."""

from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
import pytest

from morphomove.batch.trial import TIMING_COLUMNS

SMALL_SWEEP = """\
kind: walk
controllers: [mpc, open-loop]
seeds: 2
seed: 7
grid:
  controller.r: [0.2, 2.0]
  simulator.disturbance: [none, default]
"""
"""2 x 2 cells x 2 controllers x 2 seeds = 16 kinematic straight-line walks (~2 s)."""


@pytest.fixture
def small_sweep(tmp_path: Path) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(SMALL_SWEEP)
    return path


def table_without_timing(folder: Path) -> list[dict]:
    """The rows of ``folder/results.parquet`` without the clock columns."""
    table = pq.read_table(folder / "results.parquet")
    keep = [n for n in table.column_names if n not in TIMING_COLUMNS]
    return table.select(keep).to_pylist()
