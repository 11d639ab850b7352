"""Executors: where a batch of phenotypes is scored (this process, local processes, or Ray).

The GE engine hands an executor a picklable batch fitness (a top-level function, or a frozen
dataclass instance with ``__call__``) and a list of phenotype strings; every executor returns one
float per phenotype, in input order, identical to calling the fitness in this process.

Parallel executors split the batch into contiguous chunks of balanced size (``split_batch``), so
the same batch and worker count always give the same chunks. A worker process that dies (a
segfault in native code, the OOM killer, ``os._exit``) is a system failure: its unfinished chunks
are retried on fresh workers, up to ``max_retries`` times. An exception raised by the fitness
itself is a bug: it is re-raised at once, with the chunk it came from noted on it.

Thread oversubscription: each worker runs with ``OMP_NUM_THREADS=1`` and the matching BLAS
variables (``WORKER_THREAD_ENV``), so N workers do not each start a core-sized BLAS/OpenMP pool.
The local pool puts them in the environment the worker is spawned with, which is the only way they
reach libraries imported before any of our code runs in the child (spawn re-imports ``__main__``);
Ray gets them through the task's ``runtime_env``. A fitness that wants threads (a multi-threaded
physics rollout) sets its own thread count explicitly; these variables do not limit it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from concurrent.futures import ProcessPoolExecutor as _FuturesPool
from concurrent.futures import wait as _wait_all
from concurrent.futures.process import BrokenProcessPool
from contextlib import AbstractContextManager
from multiprocessing import get_context
from types import TracebackType
from typing import Protocol, Self, runtime_checkable

from equigait.errors import EquigaitError, InputError
from equigait.jobs import JOB_EXECUTORS, WORKER_THREAD_ENV, init_worker, ray_connect
from equigait.jobs import available_cpus as _available_cpus
from equigait.jobs import spawn_environment as _spawn_environment

Fitness = Callable[[Sequence[str]], Sequence[float]]

EXECUTOR_KINDS: tuple[str, ...] = JOB_EXECUTORS  # the kinds a batch or a job can run on: the same


@runtime_checkable
class Executor(Protocol):
    """What the GE engine calls (the one executor protocol); also context managers here."""

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]: ...

    def close(self) -> None: ...


def split_batch(size: int, parts: int) -> list[range]:
    """Contiguous index ranges covering ``range(size)``: ``min(parts, size)`` of them, lengths differing by at most 1.

    Longer chunks come first. Empty batch -> no chunks.
    """
    if size < 0 or parts < 1:
        raise ValueError(f"split_batch needs size >= 0 and parts >= 1, got size={size}, parts={parts}")
    count = min(parts, size)
    if count == 0:
        return []
    base, extra = divmod(size, count)
    starts = [i * base + min(i, extra) for i in range(count + 1)]
    return [range(starts[i], starts[i + 1]) for i in range(count)]


def _score_chunk(fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
    """Runs in the worker: one fitness call on one chunk, checked and turned into plain floats."""
    scores = list(fitness(phenotypes))
    if len(scores) != len(phenotypes):
        raise EquigaitError(
            f"fitness {_describe(fitness)} returned {len(scores)} scores for {len(phenotypes)} phenotypes; "
            "it must return exactly one score per phenotype, in input order"
        )
    return [float(score) for score in scores]


def _init_worker(parent: int) -> None:
    # Backstop for a worker started outside `_spawn_environment` (it is a no-op otherwise).
    os.environ.update(WORKER_THREAD_ENV)
    # The parent watchdog: a worker whose command was killed (kill -9) exits instead of living on.
    init_worker(parent)


def _describe(fitness: object) -> str:
    name = getattr(fitness, "__qualname__", None) or type(fitness).__qualname__
    module = getattr(fitness, "__module__", None) or type(fitness).__module__
    return f"{module}.{name}"


def _chunk_note(index: int, count: int, span: range, size: int) -> str:
    return (
        f"while scoring chunk {index + 1} of {count} "
        f"(phenotypes {span.start}..{span.stop - 1} of a batch of {size})"
    )


def _check_count(value: int | None, field: str, minimum: int) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(f"expected an integer >= {minimum}, got {value!r}", source=field)
    return value


class _ExecutorBase:
    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Release workers. Idempotent."""


class InProcessExecutor(_ExecutorBase):
    """Scores the whole batch with one fitness call in this process (`Engine.run`'s default)."""

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
        return _score_chunk(fitness, list(phenotypes))


DirectExecutor = InProcessExecutor  # the engine's former name for it, kept for callers


def worker_spawn_environment() -> AbstractContextManager[None]:
    """Spawn worker processes inside this (pool creation and submits): they start with
    ``WORKER_THREAD_ENV``, set before the child imports numpy or any BLAS."""
    return _spawn_environment(WORKER_THREAD_ENV)


class ProcessPoolExecutor(_ExecutorBase):
    """Scores chunks of the batch in parallel in local worker processes.

    Workers are started with the 'spawn' method (safe with threads, same on every OS) and kept
    between ``evaluate`` calls. ``workers`` defaults to the CPUs this process may use.
    ``max_retries`` is how many times one ``evaluate`` call may rebuild the pool after a worker died.
    """

    def __init__(self, workers: int | None = None, max_retries: int = 3) -> None:
        self.workers: int = _check_count(workers, "workers", 1) or _available_cpus()
        self.max_retries: int = _check_count(max_retries, "max_retries", 0) or 0
        self._context = get_context("spawn")
        self._pool: _FuturesPool | None = None
        self._closed = False

    def _live_pool(self) -> _FuturesPool:
        if self._pool is None:
            self._pool = _FuturesPool(
                max_workers=self.workers,
                mp_context=self._context,
                initializer=_init_worker,
                initargs=(os.getpid(),),
            )
        return self._pool

    def _discard_pool(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
        if self._closed:
            raise EquigaitError("ProcessPoolExecutor.evaluate called after close()")
        batch = list(phenotypes)
        spans = split_batch(len(batch), self.workers)
        results: list[list[float] | None] = [None] * len(spans)
        unfinished = list(range(len(spans)))
        deaths = 0
        while unfinished:
            broken = self._run_chunks(fitness, batch, spans, unfinished, results)
            if not broken:
                break
            deaths += 1
            self._discard_pool()
            if deaths > self.max_retries:
                chunks = ", ".join(str(i + 1) for i in broken)
                raise EquigaitError(
                    f"a worker process died while scoring chunk(s) {chunks} of {len(spans)} with fitness "
                    f"{_describe(fitness)}, and the pool was rebuilt {self.max_retries} time(s) without "
                    "success (a crash in native code, the OOM killer, or os._exit in the fitness)"
                )
            unfinished = broken
        return [score for chunk in results if chunk is not None for score in chunk]

    def _run_chunks(
        self,
        fitness: Fitness,
        batch: list[str],
        spans: list[range],
        indices: list[int],
        results: list[list[float] | None],
    ) -> list[int]:
        """Score the chunks ``indices`` into ``results``; return those lost to a dead worker."""
        futures: dict[int, Future[list[float]]] = {}
        try:
            pool = self._live_pool()
            # Workers are spawned lazily inside submit(), so this is where they get their environment.
            with _spawn_environment(WORKER_THREAD_ENV):
                for i in indices:
                    futures[i] = pool.submit(_score_chunk, fitness, batch[spans[i].start : spans[i].stop])
        except (BrokenProcessPool, OSError):
            # A worker that dies while later chunks are being submitted breaks the pool under the
            # submitting thread: the next lazy spawn then fails with BrokenProcessPool or, in the
            # race where the pool's management thread has already closed its pipes, with
            # OSError("handle is closed"). Either way the chunks not submitted count as lost with
            # the others below, and the pool is rebuilt (at most max_retries times).
            pass
        _wait_all(futures.values())
        broken: list[int] = []
        for i in indices:  # chunk order, so the error raised for a buggy fitness is deterministic
            future = futures.get(i)
            if future is None:
                broken.append(i)
                continue
            try:
                results[i] = future.result()
            except BrokenProcessPool:
                broken.append(i)
            except Exception as err:
                err.add_note(_chunk_note(i, len(spans), spans[i], len(batch)) + " in a worker process")
                raise
        return broken

    def close(self) -> None:
        self._closed = True
        self._discard_pool()


class RayExecutor(_ExecutorBase):
    """Scores chunks of the batch as Ray tasks, on a local Ray instance or an existing cluster.

    ``address=None`` starts a private local instance (``num_workers`` CPUs, no dashboard, quiet
    logs, its own temp dir) that ``close`` shuts down; with an address it connects to that cluster
    and ``close`` leaves it running. If Ray is already initialised in this process, that
    connection is used as is and left open. ``num_workers`` (the number of chunks) defaults to the
    CPUs of the cluster. ``max_retries`` is Ray's per-task retry count for system failures (worker
    death); exceptions raised by the fitness are never retried.

    Ray workers import the fitness's module by name, and unlike spawned local workers they do not
    inherit this process's ``sys.path`` (only the script directory and working directory are
    forwarded), so the fitness must live in an installed package or next to the driver script.
    """

    def __init__(
        self, address: str | None = None, num_workers: int | None = None, max_retries: int = 3
    ) -> None:
        self.max_retries: int = _check_count(max_retries, "max_retries", 0) or 0
        requested = _check_count(num_workers, "num_workers", 1)
        # The one start-or-join (jobs.ray_connect); a library caller's errors name the arguments.
        self._ray, self._disconnect = ray_connect(
            address, requested, executor_source="executor", address_source="ray address"
        )
        self._closed = False
        self.num_workers: int = requested or max(1, int(self._ray.cluster_resources().get("CPU", 1)))
        self._task = self._ray.remote(num_cpus=1)(_score_chunk)

    def evaluate(self, fitness: Fitness, phenotypes: Sequence[str]) -> list[float]:
        if self._closed:
            raise EquigaitError("RayExecutor.evaluate called after close()")
        ray = self._ray
        batch = list(phenotypes)
        spans = split_batch(len(batch), self.num_workers)
        if not spans:
            return []
        fitness_ref = ray.put(fitness)  # one copy in the object store, shared by every chunk
        task = self._task.options(
            max_retries=self.max_retries, retry_exceptions=False, runtime_env={"env_vars": WORKER_THREAD_ENV}
        )
        refs = [task.remote(fitness_ref, batch[span.start : span.stop]) for span in spans]
        scores: list[float] = []
        for i, ref in enumerate(refs):
            try:
                scores.extend(ray.get(ref))
            except ray.exceptions.RayTaskError as err:
                # Raised by the fitness; `err` is also an instance of the original exception type.
                err.add_note(_chunk_note(i, len(spans), spans[i], len(batch)) + " in a Ray task")
                raise
            except ray.exceptions.RayError as err:
                raise EquigaitError(
                    f"the Ray task for chunk {i + 1} of {len(spans)} (fitness {_describe(fitness)}) failed "
                    f"after {self.max_retries} retries: {type(err).__name__}: {err}"
                ) from err
        return scores

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._disconnect()


def make_executor(kind: str, *, workers: int | None = None, address: str | None = None) -> Executor:
    """Build an executor by name: 'inprocess', 'local' (process pool) or 'ray'.

    ``workers`` is the number of parallel workers (ignored by 'inprocess'); ``address`` is a Ray
    cluster address and only valid with 'ray'.
    """
    if kind not in EXECUTOR_KINDS:
        raise InputError(
            f"unknown executor {kind!r}; expected one of {', '.join(repr(k) for k in EXECUTOR_KINDS)}",
            source="executor",
        )
    _check_count(workers, "workers", 1)
    if address is not None and kind != "ray":
        raise InputError(
            f"a cluster address is only used by the 'ray' executor, not {kind!r}", source="address"
        )
    if kind == "inprocess":
        return InProcessExecutor()
    if kind == "local":
        return ProcessPoolExecutor(workers=workers)
    return RayExecutor(address=address, num_workers=workers)
