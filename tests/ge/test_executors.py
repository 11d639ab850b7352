"""Executors against real worker processes and a real local Ray instance.

Fitness callables live at module level so spawned workers and Ray workers can import them.
"""

from __future__ import annotations

import os
import socket
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest

from equigait.errors import EquigaitError, InputError
from equigait.ge.executors import (
    EXECUTOR_KINDS,
    Executor,
    InProcessExecutor,
    ProcessPoolExecutor,
    RayExecutor,
    make_executor,
    split_batch,
)

BATCH_SIZES = [0, 1, 7, 23]  # empty, single, prime, several times the worker count
WORKERS = 3


def score_by_formula(phenotypes: Sequence[str]) -> list[float]:
    """Deterministic, hash-free and position-sensitive, with values that are not round numbers."""
    return [sum((i + 1) * ord(c) for i, c in enumerate(p)) / 7.0 + len(p) ** 0.5 for p in phenotypes]


def report_thread_env(phenotypes: Sequence[str]) -> list[float]:
    return [float(os.environ.get("OMP_NUM_THREADS", "-1")) for _ in phenotypes]


def wrong_length(phenotypes: Sequence[str]) -> list[float]:
    return [0.0] * (len(phenotypes) + 1)


@dataclass(frozen=True)
class RaisesOn:
    """A buggy fitness: ValueError when it meets `bad`."""

    bad: str

    def __call__(self, phenotypes: Sequence[str]) -> list[float]:
        if self.bad in phenotypes:
            raise ValueError(f"cannot score {self.bad!r}")
        return score_by_formula(phenotypes)


@dataclass(frozen=True)
class DiesOnce:
    """Kills its worker process the first time it runs; the marker file makes it once only.

    Renaming is atomic, so when several workers race for the marker exactly one of them dies.
    """

    marker: str

    def __call__(self, phenotypes: Sequence[str]) -> list[float]:
        try:
            os.rename(self.marker, self.marker + ".used")
        except FileNotFoundError:
            return score_by_formula(phenotypes)
        os._exit(1)


def always_dies(phenotypes: Sequence[str]) -> list[float]:
    os._exit(1)


def phenotypes(n: int) -> list[str]:
    return [f"<v{i}>*({i % 5}+sin(t*{i}))" for i in range(n)]


@pytest.fixture
def marker(tmp_path: Path) -> Path:
    path = tmp_path / "die-once"
    path.touch()
    return path


@pytest.fixture(scope="module")
def pool() -> Iterator[ProcessPoolExecutor]:
    with ProcessPoolExecutor(workers=WORKERS) as executor:
        yield executor


@pytest.fixture(scope="module")
def ray_executor() -> Iterator[RayExecutor]:
    ray = pytest.importorskip("ray")
    # Ray workers import the fitness by module name and do not see pytest's sys.path entries, so
    # this module's callables travel by value (a real fitness lives in an installed package).
    this_module = sys.modules[__name__]
    ray.cloudpickle.register_pickle_by_value(this_module)
    executor = RayExecutor(num_workers=WORKERS)
    try:
        yield executor
    finally:
        executor.close()
        ray.cloudpickle.unregister_pickle_by_value(this_module)


# --- chunking -----------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [0, 1, 2, 5, 7, 23, 100])
@pytest.mark.parametrize("parts", [1, 2, 3, 8])
def test_split_batch_is_contiguous_balanced_and_complete(size: int, parts: int) -> None:
    spans = split_batch(size, parts)
    assert len(spans) == min(size, parts)
    assert [i for span in spans for i in span] == list(range(size))
    lengths = [len(span) for span in spans]
    assert all(length >= 1 for length in lengths)
    if lengths:
        assert max(lengths) - min(lengths) <= 1
        assert lengths == sorted(lengths, reverse=True)
    assert split_batch(size, parts) == spans


def test_split_batch_rejects_nonsense() -> None:
    with pytest.raises(ValueError):
        split_batch(3, 0)
    with pytest.raises(ValueError):
        split_batch(-1, 2)


# --- in process ---------------------------------------------------------------------------------


def test_inprocess_calls_fitness_once_with_the_whole_batch() -> None:
    calls: list[list[str]] = []

    def recording(batch: Sequence[str]) -> list[float]:
        calls.append(list(batch))
        return score_by_formula(batch)

    batch = phenotypes(11)
    with InProcessExecutor() as executor:
        assert executor.evaluate(recording, tuple(batch)) == score_by_formula(batch)
    assert calls == [batch]


def test_wrong_number_of_scores_is_an_error() -> None:
    with pytest.raises(EquigaitError, match="returned 4 scores for 3 phenotypes"):
        InProcessExecutor().evaluate(wrong_length, phenotypes(3))


# --- local process pool -------------------------------------------------------------------------


@pytest.mark.timeout(60)
@pytest.mark.parametrize("size", BATCH_SIZES)
def test_process_pool_matches_inprocess(pool: ProcessPoolExecutor, size: int) -> None:
    batch = phenotypes(size)
    expected = InProcessExecutor().evaluate(score_by_formula, batch)
    assert pool.evaluate(score_by_formula, batch) == expected
    assert pool.evaluate(RaisesOn("never"), batch) == expected


@pytest.mark.timeout(60)
def test_process_pool_workers_run_single_threaded_numerics(
    pool: ProcessPoolExecutor, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OMP_NUM_THREADS", "7")
    # Force fresh workers so they are spawned while the parent says 7.
    fresh = ProcessPoolExecutor(workers=2)
    try:
        assert fresh.evaluate(report_thread_env, phenotypes(4)) == [1.0] * 4
    finally:
        fresh.close()
    assert os.environ["OMP_NUM_THREADS"] == "7"


@pytest.mark.timeout(60)
def test_process_pool_survives_a_dying_worker(pool: ProcessPoolExecutor, marker: Path) -> None:
    batch = phenotypes(23)
    assert pool.evaluate(DiesOnce(str(marker)), batch) == score_by_formula(batch)
    assert not marker.exists() and Path(str(marker) + ".used").exists()  # a worker really died
    assert pool.evaluate(score_by_formula, batch) == score_by_formula(batch)


@pytest.mark.timeout(60)
def test_process_pool_gives_up_after_max_retries() -> None:
    with (
        ProcessPoolExecutor(workers=2, max_retries=1) as executor,
        pytest.raises(EquigaitError, match=r"worker process died.*rebuilt 1 time"),
    ):
        executor.evaluate(always_dies, phenotypes(4))


@pytest.mark.timeout(60)
def test_process_pool_reraises_fitness_errors_with_chunk(pool: ProcessPoolExecutor) -> None:
    batch = phenotypes(10)  # chunks of 4, 3, 3: index 5 is in chunk 2
    with pytest.raises(ValueError, match="cannot score") as info:
        pool.evaluate(RaisesOn(batch[5]), batch)
    assert any("chunk 2 of 3 (phenotypes 4..6 of a batch of 10)" in note for note in info.value.__notes__)
    assert pool.evaluate(score_by_formula, batch) == score_by_formula(batch)  # pool still usable


def test_closed_pool_refuses_work() -> None:
    executor = ProcessPoolExecutor(workers=1)
    executor.close()
    executor.close()
    with pytest.raises(EquigaitError, match="after close"):
        executor.evaluate(score_by_formula, phenotypes(2))


# --- Ray ----------------------------------------------------------------------------------------


@pytest.mark.timeout(120)
def test_ray_matches_inprocess_and_isolates_worker_threads(ray_executor: RayExecutor) -> None:
    for size in BATCH_SIZES:
        batch = phenotypes(size)
        assert ray_executor.evaluate(score_by_formula, batch) == InProcessExecutor().evaluate(
            score_by_formula, batch
        )
    assert ray_executor.evaluate(report_thread_env, phenotypes(5)) == [1.0] * 5


@pytest.mark.timeout(120)
def test_ray_survives_a_dying_worker(ray_executor: RayExecutor, marker: Path) -> None:
    batch = phenotypes(13)
    assert ray_executor.evaluate(DiesOnce(str(marker)), batch) == score_by_formula(batch)
    assert Path(str(marker) + ".used").exists()


@pytest.mark.timeout(120)
def test_ray_reraises_fitness_errors_and_reports_exhausted_retries(ray_executor: RayExecutor) -> None:
    batch = phenotypes(9)
    with pytest.raises(ValueError, match="cannot score") as info:
        ray_executor.evaluate(RaisesOn(batch[8]), batch)
    assert any("chunk 3 of 3" in note for note in info.value.__notes__)
    # A second executor reuses this process's Ray connection and must leave it up on close.
    with (
        RayExecutor(num_workers=1, max_retries=0) as no_retries,
        pytest.raises(EquigaitError, match="chunk 1 of 1.*failed after 0 retries"),
    ):
        no_retries.evaluate(always_dies, phenotypes(2))
    assert ray_executor.evaluate(score_by_formula, batch) == score_by_formula(batch)


@pytest.mark.timeout(120)
def test_make_executor_ray_joins_the_running_instance(ray_executor: RayExecutor) -> None:
    batch = phenotypes(5)
    with make_executor("ray", workers=2) as joined:
        assert isinstance(joined, RayExecutor) and joined.num_workers == 2
        assert joined.evaluate(score_by_formula, batch) == score_by_formula(batch)
    assert ray_executor.evaluate(score_by_formula, batch) == score_by_formula(batch)  # still up


def test_unreachable_ray_address_is_an_input_error() -> None:
    pytest.importorskip("ray")
    with socket.socket() as probe:  # a port nobody listens on: bound, never listening
        probe.bind(("127.0.0.1", 0))
        address = f"127.0.0.1:{probe.getsockname()[1]}"
        with pytest.raises(InputError, match="no Ray cluster answers"):
            RayExecutor(address=address)


def test_missing_ray_is_an_input_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # what `import ray` sees when it is not installed
    with pytest.raises(InputError, match=r"install equigait\[ray\]"):
        RayExecutor()


# --- make_executor ------------------------------------------------------------------------------


def test_make_executor_builds_each_local_kind() -> None:
    with make_executor("inprocess") as inprocess:
        assert isinstance(inprocess, InProcessExecutor) and isinstance(inprocess, Executor)
    with make_executor("local", workers=2) as local:
        assert isinstance(local, ProcessPoolExecutor) and local.workers == 2


@pytest.mark.parametrize("kind", ["", "Ray", "threads", "in-process"])
def test_make_executor_rejects_unknown_kind(kind: str) -> None:
    with pytest.raises(InputError, match="expected one of") as info:
        make_executor(kind)
    assert all(allowed in str(info.value) for allowed in EXECUTOR_KINDS)


@pytest.mark.parametrize("workers", [0, -2, 1.5, True])
def test_make_executor_rejects_bad_worker_counts(workers: object) -> None:
    with pytest.raises(InputError, match="workers: expected an integer >= 1"):
        make_executor("local", workers=workers)  # type: ignore[arg-type]


def test_make_executor_rejects_address_without_ray() -> None:
    with pytest.raises(InputError, match="address"):
        make_executor("local", address="127.0.0.1:6379")
