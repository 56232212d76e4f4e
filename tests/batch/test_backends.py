import json
import sys

import pytest

from morphomove.batch import backends
from morphomove.batch.backends import (
    CHUNKS_PER_WORKER,
    LocalBackend,
    backend_names,
    chunk_bounds,
    in_process,
    open_backend,
)
from morphomove.batch.sweep import load_sweep, make_sweep, run_sweep
from morphomove.errors import ScenarioError

from .conftest import table_without_timing


def _square(x: int) -> int:
    return x * x


def test_results_come_back_in_the_items_order():
    assert list(LocalBackend(2).map(_square, list(range(12)))) == [x * x for x in range(12)]
    assert list(in_process().map(_square, [3])) == [9]


@pytest.mark.parametrize(("items", "workers"), [(200, 2), (40, 2), (7, 2), (1000, 3), (9, 4)])
def test_chunks_cover_the_items_in_order_and_shrink_to_single_items(items, workers):
    bounds = chunk_bounds(items, workers)
    assert [a for a, _ in bounds] == [0] + [b for _, b in bounds[:-1]] and bounds[-1][1] == items
    sizes = [b - a for a, b in bounds]
    assert sizes == sorted(sizes, reverse=True) and min(sizes) == 1
    assert max(sizes) == max(1, items // (workers * CHUNKS_PER_WORKER))
    assert sizes[-workers:] == [1] * workers  # the workers end within one item of each other


def test_jobs_1_and_jobs_2_give_identical_results(small_sweep, tmp_path):
    sweep = load_sweep(small_sweep)
    docs = {}
    for jobs in (1, 2):
        with open_backend("local", jobs) as backend:
            docs[jobs] = run_sweep(sweep, tmp_path / f"j{jobs}", backend).summary
    assert table_without_timing(tmp_path / "j1") == table_without_timing(tmp_path / "j2")
    assert json.dumps(docs[1]) == json.dumps(docs[2])
    assert len(table_without_timing(tmp_path / "j1")) == 16


def test_unknown_backends_and_addresses_are_refused():
    assert backend_names()[:3] == ["local", "ray", "dask"]
    with pytest.raises(ScenarioError, match="--backend"):
        open_backend("slurm")
    with pytest.raises(ScenarioError, match="--address"):
        open_backend("local", 2, "tcp://localhost:8786")


CLUSTER_SWEEP = {
    "controllers": ["mpc", "open-loop"],
    "seeds": 2,
    "grid": {"controller.r": [0.2, 2.0]},
}
"""8 trials: enough to spread over two workers, small beside a cluster's start-up."""


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["ray", "dask"])
def test_cluster_backends_on_a_local_cluster_give_the_local_results(backend, tmp_path):
    sweep = make_sweep(CLUSTER_SWEEP)
    run_sweep(sweep, tmp_path / "local", in_process())
    with open_backend(backend, 2) as engine:
        assert engine.workers == 2
        run_sweep(sweep, tmp_path / backend, engine)
    assert table_without_timing(tmp_path / backend) == table_without_timing(tmp_path / "local")


def test_an_unreachable_scheduler_names_the_address(monkeypatch):
    monkeypatch.setattr(backends, "CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(ScenarioError, match="--address") as info:
        open_backend("dask", 1, "tcp://127.0.0.1:9")  # the discard port: nobody listens
    assert "127.0.0.1:9" in str(info.value)


class _FakeRay:
    """Just enough of ``ray`` to watch which tasks :class:`RayBackend` cancels."""

    def __init__(self) -> None:
        self.cancelled: list[int] = []

    def remote(self, num_cpus: int):
        def wrap(fn):
            class Remote:
                @staticmethod
                def remote(item):
                    return item

            return Remote

        return wrap

    def get(self, ref: int) -> int:
        return ref * ref

    def cancel(self, ref: int) -> None:
        self.cancelled.append(ref)

    def is_initialized(self) -> bool:
        return True  # a running instance: the backend starts none and shuts none down

    def cluster_resources(self) -> dict[str, float]:
        return {"CPU": 2.0}


def test_ray_cancels_only_the_tasks_not_yet_returned(monkeypatch):
    fake = _FakeRay()
    monkeypatch.setitem(sys.modules, "ray", fake)
    backend = backends.RayBackend(jobs=2)
    assert backend.workers == 2
    results = backend.map(_square, [1, 2, 3])
    assert [next(results) for _ in range(3)] == [1, 4, 9]
    results.close()  # the consumer stops at the last yield, as zip does: nothing to cancel
    assert fake.cancelled == []
    results = backend.map(_square, [1, 2, 3])
    assert next(results) == 1
    results.close()  # stopped early: the two unreturned tasks are cancelled
    assert fake.cancelled == [2, 3]
