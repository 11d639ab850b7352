"""Running an experiment: the manifest, one pipeline run per `RunSpec`, spread over cores or Ray.

State lives on disk only. `manifest.json` records the design and every run's seed; a run is
finished when `runs/<run_id>/result.json` exists; an unfinished run resumes from the pipeline's
own per-phase, per-generation checkpoints. So an experiment killed at any moment and started again
with the same command redoes no finished run and loses at most the generation in flight.

Workers: distinct runs go to distinct processes (`local`: a spawn-context process pool; `ray`: one
Ray task per run), each running its own `Pipeline` with one rollout thread. A run's result depends
only on its `RunSpec` (config and seed), never on the worker that ran it. A local worker whose
parent dies (SIGKILL of the command) exits within a second, so a restarted command never shares a
run directory with an orphan.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import shutil
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
from equigait.files import read_json_object
from equigait.ge.executors import WORKER_THREAD_ENV, worker_spawn_environment
from equigait.optimise.pipeline import write_json

MANIFEST = "manifest.json"
MANIFEST_FORMAT = 1
RUNNERS = ("inprocess", "local", "ray")

FAILURES_LOG = "failures.log"

OnDone = Callable[[RunSpec, dict[str, Any], int, int], None]


@dataclass(frozen=True)
class Failure:
    run_id: str
    error: str


def run_dir(out: Path, spec: RunSpec) -> Path:
    return out / "runs" / spec.run_id


def is_finished(out: Path, spec: RunSpec) -> bool:
    return (run_dir(out, spec) / "result.json").exists()


def prepare(config: ExperimentConfig, out: Path) -> list[RunSpec]:
    """Create `out` and its manifest, or check that the manifest there is this design."""
    specs = run_specs(config)
    manifest: dict[str, Any] = {
        "format": MANIFEST_FORMAT,
        "config": config.to_json(),
        "runs": [s.to_json() for s in specs],
    }
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output directory: {exc.strerror}", source=str(out)) from None
    path = out / MANIFEST
    if path.exists():
        old = read_json_object(path)
        if old != json.loads(json.dumps(manifest)):
            raise InputError(
                f"holds an experiment with another configuration ({_difference(old.get('config', {}), manifest['config'])}); "
                "rerun with the same options to resume it, or choose another --out",
                source=str(out),
            )
    else:
        write_json(path, manifest)
    return specs


def _difference(old: dict[str, Any], new: dict[str, Any]) -> str:
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    return "; ".join(f"{k}: was {old.get(k)!r}, now {new.get(k)!r}" for k in keys[:3]) or "run list differs"


def load_manifest(out: Path) -> tuple[dict[str, Any], list[RunSpec]]:
    path = out / MANIFEST
    if not path.exists():
        raise InputError(
            "no experiment here (manifest.json missing); run `equigait experiment paper` first",
            source=str(out),
        )
    doc = read_json_object(path)
    try:
        return doc["config"], [RunSpec.from_json(d) for d in doc["runs"]]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise InputError(
            f"not an experiment manifest ({type(exc).__name__}: {exc})", source=str(path)
        ) from None


@contextmanager
def exclusive(out: Path) -> Iterator[None]:
    """One experiment command per output directory at a time (released when the process dies)."""
    with open(out / ".lock", "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(
                "another `equigait experiment` command is running on this directory", source=str(out)
            ) from None
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


# ---------------------------------------------------------------------- one run (any worker)
def run_one(spec_json: dict[str, Any], out_dir: str) -> dict[str, Any]:
    """Do (or finish) one run into `out_dir`; top-level so process pools and Ray can call it."""
    from equigait.optimise.pipeline import Pipeline

    spec = RunSpec.from_json(spec_json)
    path = Path(out_dir)
    done = path / "result.json"
    if done.exists():
        return dict(json.loads(done.read_text(encoding="utf-8")))
    return Pipeline(spec.optimise_config(), path, nthread=1).run()


def _watch_parent(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(70)  # orphaned: the command was killed; stop writing into its directory
        time.sleep(0.2)


def _init_local_worker(parent: int) -> None:
    os.environ.update(WORKER_THREAD_ENV)  # for subprocesses the run may start; BLAS read it at spawn
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


# ---------------------------------------------------------------------- dispatch
def check_runner(runner: str, workers: int | None, address: str | None) -> None:
    if runner not in RUNNERS:
        raise InputError(
            f"expected one of {', '.join(RUNNERS)}, got {runner!r}", source="run_experiment.runner"
        )
    if address is not None and runner != "ray":
        raise InputError("a cluster address is only used with runner 'ray'", source="run_experiment.address")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"expected a whole number >= 1, got {workers!r}", source="run_experiment.workers")


def execute(
    specs: Sequence[RunSpec],
    out: Path,
    *,
    runner: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_done: OnDone | None = None,
) -> list[Failure]:
    """Run every unfinished run of `specs`. A run that raises is logged to `failures.log` and left
    unfinished while the others go on; the failures are returned."""
    check_runner(runner, workers, address)
    out = out.resolve()
    pending = [s for s in specs if not is_finished(out, s)]
    total, done = len(specs), len(specs) - len(pending)
    failures: list[Failure] = []

    def finished(spec: RunSpec, result: dict[str, Any]) -> None:
        nonlocal done
        done += 1
        if on_done is not None:
            on_done(spec, result, done, total)

    def failed(spec: RunSpec, err: BaseException) -> None:
        # The run stays unfinished (no result.json): the next invocation retries it from its checkpoints.
        detail = "".join(traceback.format_exception(err))
        with open(out / FAILURES_LOG, "a", encoding="utf-8") as log:
            log.write(f"=== {spec.run_id} ({time.strftime('%Y-%m-%d %H:%M:%S')})\n{detail}\n")
        failures.append(Failure(spec.run_id, f"{type(err).__name__}: {err}"))

    if runner == "inprocess":
        for s in pending:
            try:
                result = run_one(s.to_json(), str(run_dir(out, s)))
            except Exception as err:  # noqa: BLE001 - one failed run must not stop the others
                failed(s, err)
                continue
            finished(s, result)
    elif runner == "local" and pending:
        _run_local(pending, out, workers or available_cpus(), finished, failed)
    elif pending:
        _run_ray(pending, out, workers, address, finished, failed)
    return failures


def available_cpus() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def _run_local(
    pending: Sequence[RunSpec],
    out: Path,
    workers: int,
    finished: Callable[[RunSpec, dict[str, Any]], None],
    failed: Callable[[RunSpec, BaseException], None],
) -> None:
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(pending)),
        mp_context=get_context("spawn"),
        initializer=_init_local_worker,
        initargs=(os.getpid(),),
    )
    futures: dict[Future[dict[str, Any]], RunSpec] = {}
    try:
        # Workers are spawned inside submit(): in this environment, so one BLAS/OpenMP thread is set
        # before the child imports numpy (the initializer runs after the imports: too late for BLAS).
        with worker_spawn_environment():
            for s in pending:
                futures[pool.submit(run_one, s.to_json(), str(run_dir(out, s)))] = s
        waiting = set(futures)
        while waiting:
            ready, waiting = wait(waiting, return_when=FIRST_COMPLETED)
            for f in sorted(ready, key=lambda f: pending.index(futures[f])):
                try:
                    result = f.result()
                except Exception as err:  # noqa: BLE001 - one failed run must not stop the others
                    failed(futures[f], err)
                    continue
                finished(futures[f], result)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_ray(
    pending: Sequence[RunSpec],
    out: Path,
    workers: int | None,
    address: str | None,
    finished: Callable[[RunSpec, dict[str, Any]], None],
    failed: Callable[[RunSpec, BaseException], None],
) -> None:
    try:
        import ray
    except ImportError:
        raise InputError(
            "needs Ray: pip install 'equigait[ray]'", source="run_experiment.runner ray"
        ) from None
    owns, temp_dir = False, None
    if not ray.is_initialized():
        quiet: dict[str, Any] = {"logging_level": logging.WARNING, "log_to_driver": False}
        if address is not None:
            try:
                ray.init(address=address, **quiet)
            except ConnectionError as err:
                raise InputError(
                    f"could not connect to a Ray cluster at {address!r}: {err}",
                    source="run_experiment.address",
                ) from None
        else:
            temp_dir = tempfile.mkdtemp(prefix="equigait-ray-")
            ray.init(
                num_cpus=workers or available_cpus(), _temp_dir=temp_dir, include_dashboard=False, **quiet
            )
        owns = True
    try:
        # Ray retries a task whose worker died; the retry resumes from the run's checkpoints.
        task = ray.remote(num_cpus=1, max_retries=3)(run_one).options(
            runtime_env={"env_vars": WORKER_THREAD_ENV}
        )
        refs = {task.remote(s.to_json(), str(run_dir(out, s))): s for s in pending}
        waiting = list(refs)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                try:
                    result = ray.get(ref)
                except Exception as err:  # noqa: BLE001 - one failed run must not stop the others
                    failed(refs[ref], err)
                    continue
                finished(refs[ref], result)
    finally:
        if owns:
            ray.shutdown()
        if temp_dir is not None:
            shutil.rmtree(temp_dir, ignore_errors=True)


# ---------------------------------------------------------------------- the whole thing
def run_experiment(
    config: ExperimentConfig,
    out: str | Path,
    *,
    runner: str = "local",
    workers: int | None = None,
    address: str | None = None,
    on_done: OnDone | None = None,
) -> dict[str, Any]:
    """Run (or finish) the experiment in `out`, then write the CSV, figures, summary and report (of the
    finished runs). The returned summary's `failed_runs` lists runs that raised this time."""
    from equigait.experiments.report import write_outputs

    out = Path(out)
    check_runner(runner, workers, address)
    specs = prepare(config, out)
    with exclusive(out):
        failures = execute(specs, out, runner=runner, workers=workers, address=address, on_done=on_done)
        summary = write_outputs(out)
    summary["failed_runs"] = [asdict(f) for f in failures]
    return summary
