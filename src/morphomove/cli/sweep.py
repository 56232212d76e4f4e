"""``morphomove sweep SPEC.yaml --out DIR [--jobs N] [--backend local|ray|dask] [--address A]
[--resume | --no-resume] [--seed S] [--set KEY=VALUE ...] [--plot OUT.png]``: a grid or
random sample over scenario keys, times seeds.

The sweep file is described in :mod:`morphomove.batch.sweep`; it is validated whole before the
first trial (a bad key or value: exit 2 naming it). ``--set KEY=VALUE`` fixes a scenario key
in every trial as the file's ``fixed:`` section does (replacing a fixed key it overlaps; a key
the file sweeps is an error naming it); ``summary.json`` records them as ``overrides`` (and the
fixed keys every trial ran with as ``fixed``). The trials run on the backend
(:mod:`morphomove.batch.backends`); ``DIR`` (created if missing; its parent must exist) gets
``results.parquet`` and ``results.csv`` (one row per trial, failed ones included) and
``summary.json`` (mean, std, percentiles per cell, :mod:`morphomove.batch.summary`); each
trial's row is appended to ``results.partial.jsonl`` as it ends
(:mod:`morphomove.batch.store`). ``DIR`` is checked before the sweep file is read (an empty
name, a file, a missing parent, a folder that cannot be written into: exit 2) and held by
this run (:mod:`morphomove.batch.out_folder`: a second sweep into it exits 2 naming the
holder). Run again with the same ``DIR``, the sweep resumes: trials already in the table are
not run again (``--no-resume``: every trial runs, the table is replaced). ``summary.json``
carries ``"schema_version": 2``.
Progress on stderr (a line every 2 s while a long sample's cells are validated; then done,
failed, ETA, a moving average; a bar on a terminal); the summary table to stdout.
Exit codes: 0 the sweep completed (whatever failed trials it had); 2 bad input; 130 / 143
interrupted (every finished trial written).
"""

from __future__ import annotations

import argparse
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from morphomove.cli import add_batch_options, check_output_paths, non_negative_int
from morphomove.cli.options import add_set_option, set_overrides
from morphomove.progress import say_stderr


def register(sub: Any) -> None:
    """Add the ``sweep`` sub-command."""
    p = sub.add_parser(
        "sweep",
        help="run a grid or random sample of scenario parameters over seeds, in parallel",
        description=(
            "Run every cell of a sweep file (a grid or random sample over dotted scenario keys) "
            "with its seeds; write the results table (Parquet, CSV) and a summary per cell."
        ),
    )
    p.add_argument("spec", metavar="SPEC.yaml", help="the sweep file")
    p.add_argument(
        "--out",
        metavar="DIR",
        required=True,
        help="results folder (created; an existing one is resumed)",
    )
    p.add_argument(
        "--seed",
        type=non_negative_int,
        default=None,
        help="root seed of the trial seeds and of a random sample (default: the file's seed)",
    )
    add_set_option(
        p,
        "fixed in every trial, as the file's fixed: keys (it replaces a fixed key; a key the "
        "file sweeps is an error); in each trial's spec hash, so a resumed sweep with another "
        "--set runs its trials anew",
    )
    add_batch_options(p)
    p.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="resume from the results table in --out DIR, keyed by each trial's spec hash (the "
        "default: the trials already there are not run again); --no-resume runs every trial "
        "and replaces the table",
    )
    p.add_argument(
        "--plot", metavar="OUT.png", default=None, help="write the metric against a parameter"
    )
    p.set_defaults(func=run)


BURST_GAP_S = 0.02
"""Results closer together than this came back in one burst (a cluster's ordered results)."""

ETA_MIN_RESULTS = 10
"""Results before the first estimate (the first trials also pay the workers' start and the
kernels' first compilation)."""

ETA_WINDOW = 200
"""The estimate is a moving average over about this many of the latest bursts."""


class Eta:
    """The time left, as a moving average of the latest results' rate.

    Results may come back in bursts (a cluster hands back results held behind a slower one),
    a dozen within a millisecond: a rate counted result by result would promise minutes for
    seconds of work. The estimate uses only whole bursts (the time and count at the end of
    each), over the latest :data:`ETA_WINDOW` of them, and is ``?`` until
    :data:`ETA_MIN_RESULTS` results had come back before the current burst.
    """

    def __init__(
        self, clock: Callable[[], float] = time.monotonic, min_results: int = ETA_MIN_RESULTS
    ) -> None:
        self._clock = clock
        self._min = min_results
        self._last = clock()
        self._done = 0
        self._marks: deque[tuple[float, int]] = deque([(self._last, 0)], maxlen=ETA_WINDOW)

    def result(self, total: int) -> str:
        """Count one result of ``total``; the time left, as text."""
        now = self._clock()
        if now - self._last > BURST_GAP_S and self._done > self._marks[-1][1]:
            self._marks.append((self._last, self._done))
        self._last = now
        self._done += 1
        (t0, n0), (t1, n1) = self._marks[0], self._marks[-1]
        if n1 < self._min or n1 == n0 or t1 <= t0:
            return "?"
        left = (t1 - t0) / (n1 - n0) * max(0, total - self._done)
        return f"{left:.0f} s" if left < 120 else f"{left / 60:.1f} min"


CHECK_NOTICE_S = 2.0
"""Validating the cells is reported on stderr once it has taken this long, then as often."""


def _cell_progress(clock: Callable[[], float] = time.monotonic) -> Callable[[int, int], None]:
    """``on_check`` of :func:`~morphomove.batch.sweep.load_sweep`: a line on stderr every
    :data:`CHECK_NOTICE_S` while a long sample's cells are validated, with the time left."""
    started = clock()
    shown = [started]

    def report(done: int, cells: int) -> None:
        now = clock()
        if now - shown[0] < CHECK_NOTICE_S or done == 0:
            return
        shown[0] = now
        left = (now - started) / done * (cells - done)
        say_stderr(f"checking cells: {done:,} of {cells:,}, {left:.0f} s left")

    return report


def run(args: argparse.Namespace) -> int:
    """Load and validate the sweep, run it, print the summary, write the outputs."""
    from morphomove.batch.backends import open_backend
    from morphomove.batch.kinds import label_of
    from morphomove.batch.out_folder import check_out_folder
    from morphomove.batch.summary import format_summary
    from morphomove.batch.sweep import load_sweep, run_sweep
    from morphomove.progress import ProgressReporter

    check_output_paths({"--plot": args.plot}, inputs={"SPEC.yaml": args.spec})
    check_out_folder(args.out)
    sweep = load_sweep(args.spec, args.seed, set_overrides(args), _cell_progress())
    total = len(sweep.trials)
    counts = {"done": 0, "failed": 0, "todo": total}
    eta = Eta()
    with (
        open_backend(args.backend, args.jobs, args.address) as backend,
        ProgressReporter("sweep", total=total) as bar,
    ):

        def resumed(n: int) -> None:
            counts["todo"] = total - n
            bar.set_total(total - n)
            if n:
                bar.say(f"resuming: {n} of {total} trials already in {args.out}")

        def on_trial(trial: Any, result: Any) -> None:
            counts["done"] += 1
            counts["failed"] += not result.ok
            m = result.metrics.get(sweep.metric)
            what = (
                f"failed ({result.message})"
                if not result.ok
                else f"{result.outcome}"
                + (f", {sweep.metric} {m:.5g}" if isinstance(m, int | float) else "")
            )
            bar.step(
                f"[{counts['done']}/{counts['todo']}, {counts['failed']} failed, ETA "
                f"{eta.result(counts['todo'])}] "
                f"{label_of(trial.spec)}: {what}"
            )

        outcome = run_sweep(sweep, args.out, backend, on_trial, resumed, resume=args.resume)
    summary = outcome.summary
    print(format_summary(summary["cells"], sweep.metric, sweep.keys))
    print(
        f"{summary['trials']} trials ({outcome.resumed} resumed, {outcome.ran} run), "
        f"{outcome.failed} failed"
    )
    for path in outcome.paths:
        print(f"wrote {path}")
    if args.plot:
        from morphomove.viz.sweep_plot import save_sweep_plot

        save_sweep_plot(summary, args.plot)
        print(f"wrote {args.plot}")
    return 0
