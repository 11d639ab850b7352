"""Running N independent, resumable jobs (optimisation runs, herd horses) in this process, in local
worker processes or on Ray; and the run-folder lock. It sits at the bottom beside `io` (stdlib and
an optional Ray only), so every command uses the same rules:

- CPU count: the CPUs this process may use (`available_cpus`, the affinity mask).
- Worker threads: `WORKER_THREAD_ENV` (one BLAS/OpenMP thread per worker) is in the environment a
  worker is spawned with, so it is in place before the child imports numpy; Ray gets it through the
  task's runtime_env. Simulation results do not depend on it (the control table avoids BLAS); it
  only keeps N workers from each starting a core-sized thread pool.
- Ray: `ray_connect` (and `ray_session`, its context manager) is the one start-or-join: it probes
  that something answers at `address` (ray.init retries a dead address for minutes), then joins a
  running Ray, connects to `address`, or starts a private local instance that it shuts down.
  The jobs here and `ge.executors.RayExecutor` both use it.
- Parent watchdog: a local worker whose parent dies (kill -9 of the command) exits within
  `WATCH_INTERVAL_S`, so it stops writing into a folder a rerun may be using.
- One failure policy: a job that raises is reported (`Failure`, with its traceback) and the other
  jobs go on; the job stays unfinished on disk, so the next run of the command retries it from its
  checkpoints. A dead worker process is such a failure too.
- Run-folder lock (`exclusive_dir`): one command per folder; a second one fails with a message
  naming the holder (pid, host, command). The lock is an flock, released by the kernel when the
  holder dies, so the stale lock of a killed run never blocks a rerun.
"""

from __future__ import annotations

import fcntl
import logging
import os
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any, TypeVar

from equigait.errors import InputError

J = TypeVar("J")
R = TypeVar("R")

JOB_EXECUTORS = ("inprocess", "local", "ray")
LOCK_NAME = ".lock"
WATCH_INTERVAL_S = 0.2
WORKER_THREAD_ENV: dict[str, str] = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
}


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity mask; os.cpu_count where there is none)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------- worker processes
_ENV_LOCK = threading.Lock()  # os.environ is process-wide: overlays must not interleave


@contextmanager
def spawn_environment(overlay: dict[str, str]) -> Iterator[None]:
    """`overlay` in this process's environment while workers are spawned: a spawned child copies
    the environment at exec, before it imports anything (spawn re-imports __main__)."""
    with _ENV_LOCK:
        saved = {key: os.environ.get(key) for key in overlay}
        os.environ.update(overlay)
        try:
            yield
        finally:
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value


def _watch_parent(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(70)  # orphaned: the command was killed; stop writing into its folder
        time.sleep(WATCH_INTERVAL_S)


def _die_with_parent() -> None:
    """Linux: ask the kernel to SIGKILL this process the moment its parent dies (prctl
    PR_SET_PDEATHSIG), so a worker cannot finish and write a run after its command was killed; the
    polling watchdog stays as the portable fallback (a thread needs the GIL and a time slice, which
    a loaded machine may give it late)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # no libc prctl: the watchdog alone
        return


def init_worker(parent: int) -> None:
    """Initializer of every local worker process: die with the parent (kernel signal where the
    platform has one, and a polling watchdog thread)."""
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(70)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="parent-watchdog").start()


def worker_pool(workers: int) -> ProcessPoolExecutor:
    """A spawn-context process pool whose workers watch their parent. Workers are spawned lazily on
    submit: call `submit` inside `spawn_environment(WORKER_THREAD_ENV)`."""
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=get_context("spawn"),
        initializer=init_worker,
        initargs=(os.getpid(),),
    )


# ---------------------------------------------------------------------- Ray
def check_reachable(address: str, *, source: str = "--address") -> None:
    """Fail fast on a dead 'host:port': ray.init keeps retrying an unreachable GCS for minutes."""
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit() or "://" in address:
        return  # 'auto', 'local', 'ray://...' and the like are Ray's to resolve
    try:
        with socket.create_connection((host, int(port)), timeout=5.0):
            pass
    except OSError as err:
        raise InputError(
            f"no Ray cluster answers at {address!r} ({err}); expected the head node's 'host:port' "
            "(see `ray status`)",
            source=source,
        ) from None


def import_ray(source: str = "--executor ray") -> Any:
    """The optional Ray module, or one line saying how to install it (`source` names the option)."""
    try:
        import ray
    except ImportError:
        raise InputError(
            "the 'ray' executor needs the optional dependency Ray, which is not installed: "
            "install equigait[ray] (pip install 'equigait[ray]')",
            source=source,
        ) from None
    return ray


def ray_connect(
    address: str | None = None,
    workers: int | None = None,
    *,
    executor_source: str = "--executor ray",
    address_source: str = "--address",
) -> tuple[Any, Callable[[], None]]:
    """The one way equigait starts or joins Ray: (ray, close). An `address` is probed first
    (`check_reachable`); then the running connection of this process is joined if it has one
    (close leaves it open), else `address` is connected to (close disconnects; the cluster stays
    up), else a private local instance of `workers` CPUs (default the available CPUs) is started,
    with its own temp dir and no dashboard (close shuts it down and removes the dir). The sources
    name the options at fault in an error: CLI flags by default, argument names for library use."""
    ray = import_ray(executor_source)
    if address is not None:
        check_reachable(address, source=address_source)
    if ray.is_initialized():
        return ray, lambda: None
    quiet: dict[str, Any] = {"logging_level": logging.WARNING, "log_to_driver": False}
    if address is not None:
        try:
            ray.init(address=address, **quiet)
        except ConnectionError as err:
            raise InputError(
                f"could not connect to a Ray cluster at {address!r}: {err}", source=address_source
            ) from None
        return ray, ray.shutdown  # this process's connection only: shutdown() disconnects
    temp_dir = tempfile.mkdtemp(prefix="equigait-ray-")  # keeps concurrent local instances apart
    try:
        ray.init(num_cpus=workers or available_cpus(), _temp_dir=temp_dir, include_dashboard=False, **quiet)
    except BaseException:
        shutil.rmtree(temp_dir, ignore_errors=True)
        raise

    def close() -> None:
        ray.shutdown()
        shutil.rmtree(temp_dir, ignore_errors=True)

    return ray, close


@contextmanager
def ray_session(address: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """Ray, ready for tasks, for the block (`ray_connect`); what this opened it closes."""
    ray, close = ray_connect(address, workers)
    try:
        yield ray
    finally:
        close()


# ---------------------------------------------------------------------- N jobs, one policy
@dataclass(frozen=True)
class Failure:
    job: str
    error: str  # one line: type and message
    detail: str  # the traceback


def check_executor(
    kind: str, workers: int | None, address: str | None, *, kinds: tuple[str, ...] = JOB_EXECUTORS
) -> None:
    """`--executor` (one of `kinds`), `--workers` and `--address` (Ray only)."""
    if kind not in kinds:
        raise InputError(f"expected one of {', '.join(kinds)}, got {kind!r}", source="--executor")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"expected a whole number >= 1, got {workers!r}", source="--workers")
    if address is not None and kind != "ray":
        raise InputError(
            f"a cluster address is only used by --executor ray, not {kind!r}", source="--address"
        )


def failure_of(name: str, err: BaseException) -> Failure:
    # a Ray task's error wraps the job's own exception (`cause`): report that one on the line
    cause = getattr(err, "cause", None)
    root = cause if isinstance(cause, BaseException) else err
    return Failure(name, f"{type(root).__name__}: {root}", "".join(traceback.format_exception(err)))


def run_jobs(
    fn: Callable[[J], R],
    jobs: Sequence[tuple[str, J]],
    *,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_done: Callable[[str, R], None] | None = None,
    ray_retries: int = 3,
) -> list[Failure]:
    """Run `fn(job)` for every (name, job): in this process, one local worker process per job at a
    time (`workers`, default the CPUs), or one Ray task each. `fn` must be a top-level function and
    `job` picklable. `on_done(name, result)` is called in this process as each job finishes (in job
    order among those finishing together); the failures are returned, in job order."""
    check_executor(executor, workers, address)
    failures: list[Failure] = []
    order = {name: i for i, (name, _) in enumerate(jobs)}
    if not jobs:
        return failures
    if executor == "inprocess":
        for name, job in jobs:
            try:
                result = fn(job)
            except Exception as err:  # noqa: BLE001 - one failed job must not stop the others
                failures.append(failure_of(name, err))
                continue
            if on_done is not None:
                on_done(name, result)
    elif executor == "local":
        pool = worker_pool(min(workers or available_cpus(), len(jobs)))
        try:
            with spawn_environment(WORKER_THREAD_ENV):
                futures: dict[Future[R], str] = {pool.submit(fn, job): name for name, job in jobs}
            waiting = set(futures)
            while waiting:
                ready, waiting = wait(waiting, return_when=FIRST_COMPLETED)
                for f in sorted(ready, key=lambda f: order[futures[f]]):
                    try:
                        result = f.result()
                    except Exception as err:  # noqa: BLE001 - a dead worker (BrokenProcessPool) too
                        failures.append(failure_of(futures[f], err))
                        continue
                    if on_done is not None:
                        on_done(futures[f], result)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    else:
        with ray_session(address, workers) as ray:
            # Ray retries a task whose worker died; the retry resumes from the job's checkpoints.
            task = ray.remote(num_cpus=1)(fn).options(
                max_retries=ray_retries, retry_exceptions=False, runtime_env={"env_vars": WORKER_THREAD_ENV}
            )
            refs = {task.remote(job): name for name, job in jobs}
            pending = list(refs)
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                for ref in ready:
                    try:
                        result = ray.get(ref)
                    except Exception as err:  # noqa: BLE001 - one failed job must not stop the others
                        failures.append(failure_of(refs[ref], err))
                        continue
                    if on_done is not None:
                        on_done(refs[ref], result)
    failures.sort(key=lambda f: order[f.job])
    return failures


# ---------------------------------------------------------------------- run-folder lock
_HELD: dict[str, int] = {}  # folders this process has locked (the lock is re-entrant per process)
_HELD_LOCK = threading.Lock()


@contextmanager
def exclusive_dir(folder: Path, command: str) -> Iterator[None]:
    """Hold `folder`'s lock while the block runs. A second holder fails at once with InputError
    naming the first (pid, host, command)."""
    folder.mkdir(parents=True, exist_ok=True)
    key = str(folder.resolve())
    with _HELD_LOCK:
        if key in _HELD:
            _HELD[key] += 1
            reentered = True
        else:
            reentered = False
    if reentered:
        try:
            yield
        finally:
            with _HELD_LOCK:
                _HELD[key] -= 1
        return
    path = folder / LOCK_NAME
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 512, 0).decode("utf-8", "replace").strip() or "another process"
            raise InputError(
                f"is in use by {holder}; wait for it to finish (or stop it), or choose another folder",
                source=str(folder),
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"`{command}` (pid {os.getpid()} on {socket.gethostname()})\n".encode(), 0)
        with _HELD_LOCK:
            _HELD[key] = 1
        try:
            yield
        finally:
            with _HELD_LOCK:
                del _HELD[key]
            os.ftruncate(fd, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
