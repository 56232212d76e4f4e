"""Where the trials of a batch run: a small :class:`Backend` role and its registry.

A backend maps a picklable top-level function over a list of picklable items and yields the
results **in the items' order** (whatever order the workers finish in), so a batch's output
does not depend on the backend or the number of workers. The engines do the scheduling; this
module only opens and closes them:

* ``local`` (:class:`LocalBackend`): the standard library's process pool
  (:mod:`multiprocessing`) on this machine, ``jobs`` workers, started for the batch and ended
  with it; ``jobs = 1`` runs in this process, no pool. On Linux the workers are forked: they
  start with this process's imports done, in milliseconds (joblib's loky workers are fresh
  interpreters, each importing the toolkit again: on 2 cores a 200-walk sweep ran at a
  parallel efficiency of 0.65 on them, 0.78-0.86 here). :meth:`LocalBackend.map` hands items
  to the workers in guided chunks (:func:`chunk_bounds`); the batch runners use
  :meth:`LocalBackend.map_unordered` instead (:func:`stream`): one item per message, each
  result back as soon as it is done, so an interrupt loses only the trials running.
* ``ray`` (:class:`RayBackend`, ``pip install morphomove[ray]``): Ray tasks (one CPU each) on
  the cluster at ``address`` (``ray://host:10001`` or ``host:6379``; ``auto``: the one started
  on this machine by ``ray start --head``), or, without an address, on a local Ray instance of
  ``jobs`` CPUs started for the batch and shut down after.
* ``dask`` (:class:`DaskBackend`, ``pip install morphomove[dask]``): ``Client.map`` on the
  scheduler at ``address`` (``tcp://host:8786``), or on a local cluster of ``jobs``
  single-threaded worker processes started for the batch and closed after.

Workers import ``morphomove`` themselves: on a cluster it must be installed (the same version)
on every node. Register another engine with :func:`register_backend`.
"""

from __future__ import annotations

import importlib
import logging
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from types import TracebackType
from typing import Any, Protocol, TypeVar

from morphomove import roles
from morphomove.batch.cache import TrialCache
from morphomove.batch.kinds import trial_runner
from morphomove.batch.limits import MAX_JOBS, check_count
from morphomove.batch.trial import TrialResult, TrialSpec
from morphomove.errors import MissingExtraError, ScenarioError
from morphomove.registry import Registry

T = TypeVar("T")
R = TypeVar("R")


class Backend(Protocol):
    """An engine running a batch (module docstring)."""

    name: str
    workers: int
    """How many trials run at once (the cluster's CPUs for a running cluster, if known)."""

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """``fn(item)`` for each item, yielded in the order of ``items``."""
        ...

    def close(self) -> None:
        """Release what the backend started (a local cluster); idempotent."""
        ...


def default_jobs() -> int:
    """All the cores this process may run on (``--jobs`` default)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


class LocalBackend:
    """Worker processes on this machine (module docstring); ``jobs = 1``: in this process."""

    name = "local"

    def __init__(self, jobs: int, address: str | None = None) -> None:
        if address is not None:
            raise ScenarioError("the local backend takes no --address", "--address")
        self.workers = max(1, jobs)

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """Ordered results; in process when one worker (or one item) is enough."""
        n = min(self.workers, len(items))
        if n <= 1:
            yield from (fn(item) for item in items)
            return
        pool = multiprocessing.get_context(start_method()).Pool(n, initializer=_worker_signals)
        blocks = ((fn, items[a:b]) for a, b in chunk_bounds(len(items), n))
        try:
            for results in pool.imap(_run_chunk, blocks):
                yield from results
            pool.close()
        finally:  # also on an interrupt or an early stop: no worker outlives the batch
            pool.terminate()
            pool.join()

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[tuple[int, R]]:
        """``(index, fn(item))`` for each item as soon as it is done, one item per message: an
        interrupt loses only the items running (:func:`stream`)."""
        n = min(self.workers, len(items))
        if n <= 1:
            yield from ((i, fn(item)) for i, item in enumerate(items))
            return
        pool = multiprocessing.get_context(start_method()).Pool(n, initializer=_worker_signals)
        jobs = ((fn, i, item) for i, item in enumerate(items))
        try:
            yield from pool.imap_unordered(_run_indexed, jobs, chunksize=1)
            pool.close()
        finally:  # also on an interrupt or an early stop: no worker outlives the batch
            pool.terminate()
            pool.join()

    def close(self) -> None:
        """Nothing to release (each batch's pool ends with it)."""


def start_method() -> str:
    """How the local backend starts its workers: ``fork`` on Linux (a worker is a copy of
    this process, with its imports done: it starts in milliseconds), else ``spawn`` (a fresh
    interpreter importing what the trial needs, as macOS and Windows require)."""
    if sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods():
        return "fork"
    return "spawn"


CHUNKS_PER_WORKER = 8
"""The local backend's largest chunk is a worker's share of the items over this: few enough
messages that a short trial's result is not one message each, and on Ctrl-C at most that
fraction of a worker's share is lost with its unfinished chunk."""


def chunk_bounds(items: int, workers: int) -> list[tuple[int, int]]:
    """``(start, stop)`` of the chunks of consecutive items the local workers take in turn.

    Guided: each chunk is a quarter of a worker's share of what is left (``remaining / (2
    workers)``, rounded up), at most the items over ``workers x`` :data:`CHUNKS_PER_WORKER`,
    so the chunks shrink to single items at the end and the workers finish within about one
    item of each other (equal chunks leave one worker idle for half a chunk on average).
    """
    cap = max(1, items // (workers * CHUNKS_PER_WORKER))
    bounds, start = [], 0
    while start < items:
        size = min(cap, -(-(items - start) // (2 * workers)))
        bounds.append((start, start + size))
        start += size
    return bounds


def _run_chunk(job: tuple[Callable[[T], R], Sequence[T]]) -> list[R]:
    """In a local worker: ``fn`` over one chunk of items."""
    fn, chunk = job
    return [fn(item) for item in chunk]


def _run_indexed(job: tuple[Callable[[T], R], int, T]) -> tuple[int, R]:
    """In a local worker: ``(index, fn(item))``."""
    fn, index, item = job
    return index, fn(item)


def stream(backend: Backend, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[tuple[int, R]]:
    """``(index, fn(item))`` for each item, each as soon as the backend hands it back: in the
    order they finish when the backend has a ``map_unordered`` (the local one), else in the
    items' order (:meth:`Backend.map`). What a batch that keeps every result as it comes
    (``sweep``) iterates, so that an interrupt loses only the items still running."""
    unordered = getattr(backend, "map_unordered", None)
    if unordered is not None:
        return iter(unordered(fn, items))
    return enumerate(backend.map(fn, items))


def _worker_signals() -> None:
    """In each local worker: ignore SIGINT (a Ctrl-C reaches the whole process group; the
    dispatching process handles it and ends the pool) and take SIGTERM's default (the pool
    ends its workers with SIGTERM, which must not run this process's handlers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class RayBackend:
    """Ray tasks on a running cluster (``address``) or a local instance started here."""

    name = "ray"

    def __init__(self, jobs: int, address: str | None = None) -> None:
        ray = _optional("ray", "ray")
        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            kw: dict[str, Any] = {
                "include_dashboard": False,
                "log_to_driver": False,
                "logging_level": logging.WARNING,  # no "Started a local Ray instance" line
            }
            if address is None:
                kw["num_cpus"] = max(1, jobs)
            try:
                ray.init(address=address, **kw)
            except ConnectionError as exc:
                raise _unreachable("Ray cluster", address, exc) from None
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", jobs))

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """Submit every item as a one-CPU task; yield the results in order."""
        remote = self._ray.remote(num_cpus=1)(fn)
        refs = [remote.remote(item) for item in items]
        done = 0
        try:
            for ref in refs:
                result = self._ray.get(ref)
                done += 1  # counted before the yield: a consumer may stop at any yield
                yield result
        except BaseException:  # interrupted, or the consumer stopped: cancel what is left
            # only the tasks not yet returned, and not forced: cancelling a task that has
            # already completed aborts the driver process in Ray 2.61 ("Tried to complete
            # task that was not pending"); a local instance is shut down with the backend
            for ref in refs[done:]:
                self._ray.cancel(ref)
            raise

    def close(self) -> None:
        """Shut down the Ray instance this backend started."""
        if self._started:
            self._ray.shutdown()
            self._started = False


class DaskBackend:
    """``dask.distributed`` on a running scheduler (``address``) or a local cluster."""

    name = "dask"

    def __init__(self, jobs: int, address: str | None = None) -> None:
        distributed = _optional("distributed", "dask")
        self._cluster = None
        if address is None:
            self._cluster = distributed.LocalCluster(
                n_workers=max(1, jobs),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            self._client = distributed.Client(self._cluster)
        else:
            try:
                self._client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
            except (OSError, TimeoutError, ValueError) as exc:
                raise _unreachable("Dask scheduler", address, exc) from None
        self.workers = max(1, sum(self._client.nthreads().values()))

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """``Client.map`` (``pure=False``: every item runs); yield the results in order."""
        futures = self._client.map(fn, list(items), pure=False)
        try:
            for future in futures:
                yield future.result()
        finally:
            self._client.cancel(futures)

    def close(self) -> None:
        """Close the client and the local cluster this backend started."""
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


CONNECT_TIMEOUT_S = 30.0
"""How long to wait for a Dask scheduler at ``--address`` [s] (a cluster on a network)."""


def _unreachable(what: str, address: str | None, exc: BaseException) -> ScenarioError:
    """The error for a cluster that cannot be reached at ``--address`` (exit 2)."""
    return ScenarioError(f"cannot reach the {what} at {address!r}: {exc}", "--address")


def _optional(module: str, extra: str) -> Any:
    """Import an optional engine, or say which extra installs it (exit 2)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(f"--backend {extra}", extra) from None


BackendFactory = Callable[[int, "str | None"], Backend]

_BACKENDS: Registry[BackendFactory] = roles.BACKENDS


def register_backend(name: str, factory: BackendFactory | str, *, replace: bool = False) -> None:
    """Make ``factory(jobs, address)``, or its ``"module:attribute"`` (imported on first use),
    available as backend ``name`` (``--backend NAME``)."""
    _BACKENDS.register(name, factory, replace=replace)


def backend_names() -> list[str]:
    """The registered backends."""
    return _BACKENDS.names()


class open_backend:
    """Context manager: backend ``name`` with ``jobs`` workers (``None``: :func:`default_jobs`)
    at ``address``, closed on leaving the block.

    Raises
    ------
    ScenarioError
        On ``--backend`` for an unknown name, on ``--address`` for an address the local
        backend cannot use, on ``jobs`` outside 1 to :data:`~morphomove.batch.limits.MAX_JOBS`.
    MissingExtraError
        (exit 2) For a missing optional engine, with the pip command that installs it.
    """

    def __init__(self, name: str = "local", jobs: int | None = None, address: str | None = None):
        if jobs is not None:
            check_count(jobs, 1, MAX_JOBS, "jobs")
        factory = _BACKENDS.get(name)
        self.backend = factory(jobs if jobs is not None else default_jobs(), address)

    def __enter__(self) -> Backend:
        return self.backend

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.backend.close()


def run_trials(
    specs: Sequence[TrialSpec],
    backend: Backend,
    on_result: Callable[[int, TrialResult], None] | None = None,
    cache: TrialCache | None = None,
) -> list[TrialResult]:
    """Every spec run on ``backend`` (:func:`~morphomove.batch.kinds.trial_runner`), in the
    specs' order; ``on_result(index, result)`` as each comes back (in that order).

    The one runner of every batch command (``compare``, ``experiment NAME``, ``sweep``'s
    trials). ``cache`` (``--resume DIR``, :class:`~morphomove.batch.cache.TrialCache`): the
    trials already kept there are read, not run, and each trial run now is kept as soon as it
    finishes (:func:`stream`), so an interrupt loses only the trials still running.
    """
    results: list[TrialResult | None] = [cache.get(s) if cache is not None else None for s in specs]
    todo = [i for i, r in enumerate(results) if r is None]
    reported = 0

    def report() -> None:  # the results that complete the ordered prefix
        nonlocal reported
        while reported < len(results) and results[reported] is not None:
            if on_result is not None:
                on_result(reported, results[reported])  # type: ignore[arg-type]
            reported += 1

    report()
    if todo:
        run = [specs[i] for i in todo]
        for j, result in stream(backend, trial_runner(run), run):
            results[todo[j]] = result
            if cache is not None:
                cache.put(result)
            report()
    return [r for r in results if r is not None]


def in_process() -> Backend:
    """The backend running everything in this process (``local`` with one worker)."""
    return LocalBackend(1)
