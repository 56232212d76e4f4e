"""What the batch commands (``compare``, ``experiment NAME``) share: ``--resume DIR`` and the
one way they run their trials (:func:`run_batch`: the backend of ``--backend``, ``--jobs`` and
``--address``, the trials kept in ``--resume DIR``, one progress line per trial).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from morphomove.batch.trial import TrialResult, TrialSpec

RESUME_HELP = (
    "keep every finished trial in the folder DIR (created; its parent must exist); run again "
    "with the same DIR, only the trials not yet there run, and the output is the one a single "
    "run writes. The trials are Python pickles: resume only from a folder this toolkit wrote"
)


def add_resume_option(parser: argparse.ArgumentParser) -> None:
    """``--resume DIR`` (:mod:`morphomove.batch.cache`)."""
    parser.add_argument("--resume", metavar="DIR", default=None, help=RESUME_HELP)


def run_batch(
    args: argparse.Namespace,
    specs: Sequence[TrialSpec],
    title: str,
    line: Callable[[int, TrialResult], str | None],
) -> list[TrialResult]:
    """``specs`` run on the backend of ``args`` (``--backend``, ``--jobs``, ``--address``),
    kept in ``--resume DIR``, in their order; ``line(index, result)`` is each trial's progress
    line on stderr (``None``: none, the bar only advances)."""
    from morphomove.batch.backends import open_backend, run_trials
    from morphomove.batch.cache import TrialCache
    from morphomove.progress import ProgressReporter

    cache = TrialCache(args.resume) if getattr(args, "resume", None) else None
    with (
        open_backend(args.backend, args.jobs, args.address) as backend,
        ProgressReporter(title, total=len(specs)) as bar,
    ):

        def report(index: int, result: TrialResult) -> None:
            text = line(index, result)
            if text is None:
                bar.advance()
            else:
                bar.step(text)

        return run_trials(specs, backend, report, cache)
