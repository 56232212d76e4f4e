"""A sweep's results table on disk: ``results.parquet`` and ``results.csv``, written together.

One row per finished trial, sorted by trial number: where it sits in the sweep (``trial``,
``cell``, ``spec_hash``), what it was (``kind``, ``controller``, ``seed``, one column per swept
key, named by the key), how it went (``status`` ``ok`` or ``failed``, ``outcome``, ``message``:
a failed trial is a row too) and its numbers (the trial's metrics, then ``elapsed_s``). Both
files are rewritten whole through :class:`morphomove.io.Outputs` (each into a temporary file,
both renamed only once both are complete), so neither is ever half-written and they always
hold the same rows; the tables are written at least every :data:`TABLE_S` while the sweep
runs and once more when it ends or is interrupted.

Between two writes of the tables, each finished trial's row is appended, as it comes back, to
the write-ahead file :data:`RESULTS_WAL` (one JSON line, handed to the operating system at
once and forced to the disk at least every :data:`CHECKPOINT_S`), which is emptied once the
tables hold its rows. A crash or a kill of the process (SIGKILL, OOM) therefore loses only the
trials still running; a power cut at most :data:`CHECKPOINT_S` of results.

Resuming (:meth:`ResultStore.load`) checks the Parquet file's columns (a table without
``spec_hash`` or ``status`` is refused on ``--out`` before any trial runs), reads it and the
write-ahead file back (a torn last line is dropped) and keeps the rows whose spec hash
belongs to the sweep: those trials are not run again.

Column types: numbers are float64 (int64 when every value of the column is an integer), text
stays text, and any other value (a list such as ``controller.q_diag``) is written as JSON text.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from morphomove.batch.trial import TIMING_COLUMNS, Override, TrialResult, thaw
from morphomove.errors import ScenarioError
from morphomove.io import Outputs

RESULTS_PARQUET = "results.parquet"
"""The results table, Parquet (what a resumed sweep reads)."""
RESULTS_CSV = "results.csv"
"""The same table, CSV."""
SUMMARY_JSON = "summary.json"
"""The statistics per cell (:mod:`morphomove.batch.summary`)."""

RESULTS_WAL = "results.partial.jsonl"
"""The write-ahead file: the rows not yet in the tables, one JSON object a line."""

CHECKPOINT_S = 10.0
"""Longest time between two forced writes (``fsync``) of the write-ahead file [s]: at most
this much work is lost on a power cut; a killed process loses only its running trials, and an
interrupt (SIGINT, SIGTERM) writes every finished trial to the tables before the command
ends."""

TABLE_S = 60.0
"""Longest time between two rewrites of the tables while a sweep runs [s] (each rewrite is
the whole table; the write-ahead file keeps the rows in between)."""

REQUIRED_COLUMNS = ("spec_hash", "status")
"""The columns a table must have to be resumed from."""

HEAD_COLUMNS = ("trial", "cell", "spec_hash", "kind", "controller", "seed")
"""The first columns, in this order (then the swept keys, then :data:`STATUS_COLUMNS`)."""
STATUS_COLUMNS = ("status", "outcome", "message")
"""How a trial went."""


def result_row(
    trial: int, cell: int, params: Sequence[Override], result: TrialResult
) -> dict[str, Any]:
    """The table row of ``result``, trial number ``trial`` of cell ``cell`` with the swept
    ``params``."""
    spec = result.spec
    row: dict[str, Any] = {
        "trial": trial,
        "cell": cell,
        "spec_hash": spec.spec_hash,
        "kind": spec.kind,
        "controller": spec.controller,
        "seed": spec.seed,
    }
    row.update({key: thaw(value) for key, value in params})
    row.update({"status": result.status, "outcome": result.outcome, "message": result.message})
    row.update(result.metrics)
    row["elapsed_s"] = result.elapsed_s
    return row


def _column(values: list[Any]) -> pa.Array:
    """One column with the module's type rules."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array(values, pa.bool_())
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in present)
    if present and numbers:
        kind = pa.int64() if all(isinstance(v, int) for v in present) else pa.float64()
        return pa.array(values, kind)
    if all(isinstance(v, str) for v in present):
        return pa.array(values, pa.string())
    return pa.array(
        [None if v is None else v if isinstance(v, str) else json.dumps(v) for v in values],
        pa.string(),
    )


def table_of(rows: Iterable[dict[str, Any]], keys: Sequence[str] = ()) -> pa.Table:
    """The results table of ``rows`` (sorted by ``trial``), the swept ``keys`` after the head
    columns."""
    ordered = sorted(rows, key=lambda r: int(r["trial"]))
    names: list[str] = [*HEAD_COLUMNS, *keys, *STATUS_COLUMNS]
    for row in ordered:
        names += [k for k in row if k not in names and k not in TIMING_COLUMNS]
    names += [k for k in TIMING_COLUMNS if any(k in r for r in ordered)]
    return pa.table({n: _column([r.get(n) for r in ordered]) for n in names})


def _text_writer(text: str) -> Callable[[Path], None]:
    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return write


class ResultStore:
    """The results of one sweep in folder ``folder`` (created when missing, its parent must
    exist), by spec hash.

    Parameters
    ----------
    folder : the output folder (``sweep --out``)
    keys : the swept keys (their columns come first)
    """

    def __init__(self, folder: str | Path, keys: Sequence[str] = ()) -> None:
        self.folder = Path(folder)
        self.keys = tuple(keys)
        self.rows: dict[str, dict[str, Any]] = {}
        self._written = self._synced = time.monotonic()
        self._wal: Any = None

    @property
    def parquet(self) -> Path:
        """The Parquet file."""
        return self.folder / RESULTS_PARQUET

    @property
    def csv(self) -> Path:
        """The CSV file."""
        return self.folder / RESULTS_CSV

    @property
    def wal(self) -> Path:
        """The write-ahead file."""
        return self.folder / RESULTS_WAL

    def load(self, place: dict[str, tuple[int, int]]) -> int:
        """Read the rows of an earlier run of the sweep (the table, then the write-ahead
        file); keep those whose spec hash is in ``place`` (``{spec_hash: (trial, cell)}`` of
        the sweep now, which renumbers them); return how many were kept.

        Raises
        ------
        ScenarioError
            On ``--out`` when the table there cannot be read or lacks
            :data:`REQUIRED_COLUMNS`.
        """
        for row in [*self._table_rows(), *self._wal_rows()]:
            h = row.get("spec_hash")
            if isinstance(h, str) and h in place:
                row["trial"], row["cell"] = place[h]
                self.rows[h] = {k: v for k, v in row.items() if v is not None}
        return len(self.rows)

    def check_rows(self, expected: dict[str, dict[str, Any]]) -> None:
        """Refuse rows that carry a trial's spec hash but not its identity: for each kept row,
        the values of ``expected[spec_hash]`` (``{"kind": ..., "controller": ..., "seed":
        ...}``) must be the row's.

        Raises
        ------
        ScenarioError
            On ``--out``, naming the first row that differs (the table was edited or mixed).
        """
        for h, row in self.rows.items():
            for column, value in expected.get(h, {}).items():
                if row.get(column) != value:
                    raise ScenarioError(
                        f"cannot resume from {str(self.folder)!r}: the row of trial "
                        f"{row.get('trial')} has {column} {row.get(column)!r}, but its spec "
                        f"hash {h[:12]}... is of {column} {value!r} (an edited or mixed table); "
                        "remove it to start over (or --no-resume)",
                        "--out",
                    )

    def _table_rows(self) -> list[dict[str, Any]]:
        if not self.parquet.is_file():
            return []
        try:
            table = pq.read_table(self.parquet)
        except (OSError, pa.ArrowException) as exc:
            raise ScenarioError(
                f"cannot resume from {str(self.parquet)!r}: {str(exc)[:200]}; remove it to "
                "start over (or --no-resume)",
                "--out",
            ) from None
        missing = [c for c in REQUIRED_COLUMNS if c not in table.column_names]
        if missing:
            raise ScenarioError(
                f"cannot resume from {str(self.parquet)!r}: it has no {missing[0]!r} column "
                "(not a sweep's results table); remove it to start over (or --no-resume)",
                "--out",
            )
        return list(table.to_pylist())

    def _wal_rows(self) -> list[dict[str, Any]]:
        try:
            text = self.wal.read_text(encoding="utf-8", errors="replace")
        except FileNotFoundError:
            return []
        except OSError as exc:
            raise ScenarioError(
                f"cannot read {str(self.wal)!r}: {exc.strerror or exc}", "--out"
            ) from None
        rows = []
        for line in text.splitlines():
            try:
                row = json.loads(line)
            except ValueError:
                continue  # a line torn by a kill: that trial runs again
            if isinstance(row, dict) and all(c in row for c in REQUIRED_COLUMNS):
                rows.append(row)
        return rows

    def start(self) -> None:
        """Open the write-ahead file (creating the folder), keeping the rows loaded: written
        to the tables first when the file held some (so it starts empty)."""
        self.folder.mkdir(exist_ok=True)
        if self.rows or self.wal.exists():
            self.flush()
        self._wal = open(self.wal, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()

    def add(self, row: dict[str, Any]) -> None:
        """Record one finished trial's row (appended to the write-ahead file when started)."""
        self.rows[str(row["spec_hash"])] = row
        if self._wal is not None:
            self._wal.write(json.dumps(row, default=str) + "\n")
            self._wal.flush()
            if time.monotonic() - self._synced >= CHECKPOINT_S:
                os.fsync(self._wal.fileno())
                self._synced = time.monotonic()

    def due(self) -> bool:
        """Whether :data:`TABLE_S` passed since the last write of the tables."""
        return time.monotonic() - self._written >= TABLE_S

    def table(self) -> pa.Table:
        """Every row so far, sorted by trial number."""
        return table_of(self.rows.values(), self.keys)

    def flush(self, extra: dict[str, Any] | None = None) -> list[Path]:
        """Write the table (Parquet and CSV), and ``extra`` (``{name: JSON document}``, e.g.
        the summary) beside it, all together or none, then empty the write-ahead file; return
        the files written."""
        self.folder.mkdir(exist_ok=True)
        table = self.table()
        paths = [self.parquet, self.csv]
        with Outputs() as out:
            out.write(self.parquet, lambda tmp: pq.write_table(table, tmp))
            out.write(self.csv, lambda tmp: pa_csv.write_csv(table, tmp))
            for name, doc in (extra or {}).items():
                text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
                path = self.folder / name
                out.write(path, _text_writer(text))
                paths.append(path)
        if self._wal is not None:
            self._wal.truncate(0)  # an append-mode file: the next row goes at the start
        else:
            self.wal.unlink(missing_ok=True)
        self._written = time.monotonic()
        return paths

    def close(self) -> None:
        """Close the write-ahead file; it is removed when the tables hold all its rows."""
        if self._wal is not None:
            empty = os.fstat(self._wal.fileno()).st_size == 0
            self._wal.close()
            self._wal = None
            if empty:
                self.wal.unlink(missing_ok=True)
