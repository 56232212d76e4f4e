"""The documented upper bounds of the counts a batch takes, and their one check.

Every count a user gives (trials, seeds, random worlds, workers) is checked against its bound
arithmetically, before anything is allocated (:func:`check_count`), so that a typo such as
``--seeds 1000000000`` is an error naming the argument (exit 2) in milliseconds instead of an
out-of-memory kill an hour later. The sweep file's own bounds are in
:mod:`morphomove.batch.sweep_spec`.
"""

from __future__ import annotations

from morphomove.errors import ScenarioError

MAX_JOBS = 1024
"""Most workers a batch may ask for (``--jobs``: processes, a local cluster's CPUs)."""

MAX_SEEDS = 10_000
"""Most seeds an experiment may run (``experiment --seeds``; the paper's table uses 20, and
each seed is one run per controller)."""

MAX_RANDOM_WORLDS = 10_000
"""Most random worlds a comparison may plan (``compare --random``; each is planned with
every objective)."""


def check_count(value: object, low: int, high: int, name: str) -> int:
    """``value`` when it is an integer in ``[low, high]``.

    Raises
    ------
    ScenarioError
        (exit 2) On ``name``, for anything else (a bool, a float, a number out of range).
    """
    if isinstance(value, bool) or not isinstance(value, int):
        raise ScenarioError(f"expected an integer, got {value!r}", name)
    if not low <= value <= high:
        raise ScenarioError(f"must be an integer from {low:,} to {high:,}, got {value:,}", name)
    return value
