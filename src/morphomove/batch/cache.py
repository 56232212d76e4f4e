"""``--resume DIR`` of the commands that are not sweeps (``compare``, ``experiment NAME``): every
finished trial kept in a folder, keyed by its spec hash, so that the command run again with the
same folder runs only the trials not yet there.

A sweep keeps its results in its table (:mod:`morphomove.batch.store`), whose rows are metrics;
the other commands tabulate whole runs (a walk's log, a flight's trajectory, a compare row), so
each finished :class:`~morphomove.batch.trial.TrialResult` is kept whole, pickled, one file per
trial (``<spec_hash>.pickle``, written to a temporary file and renamed: a file there is
complete). Only finished trials are kept (a failed one runs again). The file format is
Python's :mod:`pickle`: resume only from a folder this toolkit wrote (a pickle file from
elsewhere can run code when it is read), and with the same version of the toolkit.

The results come back in the specs' order whether they were run or read, so a resumed command's
JSON is the one it would have written in one go (wall-time fields apart).
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path

from morphomove.batch.trial import TrialResult, TrialSpec
from morphomove.errors import ScenarioError

SUFFIX = ".pickle"
"""The file suffix of one kept trial."""


class TrialCache:
    """The finished trials kept in ``folder`` (created on the first :meth:`put`; its parent
    must exist).

    Raises
    ------
    ScenarioError
        On ``--resume`` when ``folder`` exists and is not a folder, or its parent does not exist.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ScenarioError(f"{str(self.folder)!r} exists and is not a folder", "--resume")
        if not self.folder.absolute().parent.is_dir():
            raise ScenarioError(
                f"folder {str(self.folder.absolute().parent)!r} does not exist", "--resume"
            )

    def path(self, spec: TrialSpec) -> Path:
        """The file of trial ``spec``."""
        return self.folder / f"{spec.spec_hash}{SUFFIX}"

    def get(self, spec: TrialSpec) -> TrialResult | None:
        """The kept result of ``spec``, ``None`` when it is not there (or cannot be read)."""
        path = self.path(spec)
        if not path.is_file():
            return None
        try:
            with path.open("rb") as f:
                result = pickle.load(f)
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            return None
        if not isinstance(result, TrialResult) or result.spec != spec:
            return None
        if spec.keep_run and result.run is None:  # kept without its run: run it again
            return None
        return result

    def put(self, result: TrialResult) -> None:
        """Keep ``result`` if it finished (a failed trial is not kept)."""
        if not result.ok:
            return
        self.folder.mkdir(exist_ok=True)
        path = self.path(result.spec)
        tmp = path.with_suffix(SUFFIX + ".tmp")
        with tmp.open("wb") as f:
            pickle.dump(result, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)

    def __len__(self) -> int:
        if not self.folder.is_dir():
            return 0
        return sum(1 for _ in self.folder.glob(f"*{SUFFIX}"))
