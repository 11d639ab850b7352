"""Running a herd: every horse optimised, delivered and exported; herd.json kept current.

Layout of the herd folder::

    herd_config.json          the configuration (a rerun must match it)
    herd.json                 the viewer's manifest: the horses done so far, rewritten atomically
    horses/<id>/              each horse's optimise run dir, model.xml, motion.npz, exports, entry.json

Executors: "inprocess" does the horses one after another in this process (each simulator with the
default rollout threads); "local" runs one horse per worker process (spawned, one rollout thread
each); "ray" runs one Ray task per horse. A horse's result depends only on its configuration and
seed, so every executor gives the same herd bit for bit: workers run with one BLAS/OpenMP thread
(`WORKER_THREAD_ENV`, so N workers do not each start a core-sized pool), and that cannot change a
result because the simulation path does not use BLAS (`physics/control_table.py` builds the
controls with numpy's own einsum loop, whose summation order is fixed). A killed herd, rerun with
the same command, skips the horses that are done and resumes the others from their pipeline
checkpoints.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures import ProcessPoolExecutor as _Pool
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from equigait.errors import EquigaitError, InputError
from equigait.ge.checkpoint import atomic_write_text
from equigait.ge.executors import EXECUTOR_KINDS, WORKER_THREAD_ENV, RayExecutor, worker_spawn_environment
from equigait.herd.config import HerdConfig, check_out_dir
from equigait.herd.horse_job import HorseJob, read_done_entry, run_horse
from equigait.optimise.pipeline import Progress
from equigait.viewer.manifest import MANIFEST_NAME

MANIFEST_FORMAT = "equigait-herd"
MANIFEST_VERSION = 1

Entry = dict[str, Any]


def herd_manifest(cfg: HerdConfig, entries: Sequence[Entry]) -> dict[str, Any]:
    """herd.json: the viewer's {"horses": [...]} (in herd order) plus what made the herd."""
    horses = sorted(entries, key=lambda e: int(e["index"]))
    return {
        "format": MANIFEST_FORMAT,
        "version": MANIFEST_VERSION,
        "seed": cfg.seed,
        "count": cfg.count,
        "done": len(horses),
        "complete": len(horses) == cfg.count,
        "config": cfg.to_json(),
        "horses": horses,
    }


def write_manifest(out: Path, cfg: HerdConfig, entries: Sequence[Entry]) -> Path:
    path = out / MANIFEST_NAME
    atomic_write_text(path, json.dumps(herd_manifest(cfg, entries), indent=1, allow_nan=False) + "\n")
    return path


def herd_jobs(cfg: HerdConfig, out: Path, *, nthread: int) -> list[HorseJob]:
    herd_dir = str(out.resolve())
    jobs = []
    for horse in cfg.horses():
        opt = cfg.optimise_config(horse)
        opt.horse.spec()  # builds the body now: a bad growth file or age fails before any simulation
        jobs.append(HorseJob(horse, opt, herd_dir, cfg.formats, nthread))
    return jobs


def _run_local(jobs: Sequence[HorseJob], workers: int) -> Iterator[Entry]:
    # Workers get one BLAS/OpenMP thread and one rollout thread each (HorseJob.nthread), so the cores
    # are shared out. The variables must be in the environment the child is spawned with: BLAS reads
    # them once, when the child first imports numpy (spawn re-imports __main__ before any of our code).
    # The pool spawns its workers lazily, inside submit(), so the submits happen in that environment.
    # Results are the same as in-process ones bit for bit: the simulation path uses no BLAS.
    pool = _Pool(max_workers=workers, mp_context=get_context("spawn"))
    try:
        with worker_spawn_environment():
            pending: dict[Future[Entry], HorseJob] = {pool.submit(run_horse, j): j for j in jobs}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(finished, key=lambda f: pending[f].horse.index):
                job = pending.pop(fut)
                try:
                    yield fut.result()
                except BrokenProcessPool as exc:
                    raise EquigaitError(
                        f"a worker process died while optimising {job.horse.id}; rerun the same command to "
                        "resume the herd"
                    ) from exc
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_ray(jobs: Sequence[HorseJob], workers: int | None, address: str | None) -> Iterator[Entry]:
    # Each task runs with WORKER_THREAD_ENV (one BLAS/OpenMP thread; Ray sets OMP_NUM_THREADS=1 for a
    # 1-CPU task anyway): a Ray worker is a fresh process, so they are in place before it imports numpy.
    with RayExecutor(address=address, num_workers=workers):  # starts or joins Ray, and shuts it down
        import ray

        task = ray.remote(num_cpus=1)(run_horse).options(
            max_retries=1, retry_exceptions=False, runtime_env={"env_vars": WORKER_THREAD_ENV}
        )
        pending = {task.remote(j): j for j in jobs}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                job = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except ray.exceptions.RayTaskError:
                    raise
                except ray.exceptions.RayError as exc:
                    raise EquigaitError(
                        f"the Ray task of {job.horse.id} failed ({type(exc).__name__}: {exc}); rerun the same "
                        "command to resume the herd"
                    ) from exc


def run_herd(
    cfg: HerdConfig,
    out: str | Path,
    *,
    executor: str = "inprocess",
    workers: int | None = None,
    address: str | None = None,
    on_horse: Callable[[Entry, int, int], None] | None = None,
    progress: Callable[[Progress], None] | None = None,
) -> dict[str, Any]:
    """Do (or finish) the herd in `out`; returns the final herd.json content.

    on_horse(entry, done, count) is called after each horse; progress (inprocess only) receives the
    pipeline's per-generation progress of the horse being optimised.
    """
    if executor not in EXECUTOR_KINDS:
        raise InputError(
            f"expected one of {', '.join(EXECUTOR_KINDS)}, got {executor!r}", source="run_herd.executor"
        )
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InputError(f"expected a whole number >= 1, got {workers!r}", source="run_herd.workers")
    if address is not None and executor != "ray":
        raise InputError(
            f"a cluster address is only used by executor 'ray', not {executor!r}", source="run_herd.address"
        )
    out = Path(out)
    check_out_dir(out, cfg)
    jobs = herd_jobs(cfg, out, nthread=0 if executor == "inprocess" else 1)

    entries: dict[int, Entry] = {}
    todo: list[HorseJob] = []
    for job in jobs:
        done = read_done_entry(job.horse_dir)
        if done is None:
            todo.append(job)
        else:
            entries[job.horse.index] = done
    if entries:
        write_manifest(out, cfg, list(entries.values()))

    if not todo:
        stream: Iterator[Entry] = iter(())
    elif executor == "inprocess":
        stream = (run_horse(j, progress) for j in todo)
    elif executor == "local":
        stream = _run_local(todo, workers or min(len(todo), os.cpu_count() or 1))
    else:
        stream = _run_ray(todo, workers, address)
    for entry in stream:
        entries[int(entry["index"])] = entry
        write_manifest(out, cfg, list(entries.values()))
        if on_horse is not None:
            on_horse(entry, len(entries), cfg.count)
    return herd_manifest(cfg, list(entries.values()))
