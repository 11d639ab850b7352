"""Running an experiment: the manifest, one pipeline run per `RunSpec`, spread over cores or Ray.

State lives on disk only (`layout`). `manifest.json` records the design and every run's seed; a
run is finished when `runs/<run_id>/result.json` exists; an unfinished run resumes from the
pipeline's own per-phase, per-generation checkpoints. So an experiment killed at any moment and
started again with the same command redoes no finished run and loses at most the generation in
flight.

Workers (`equigait.jobs.run_jobs`): distinct runs go to distinct processes (`local`: spawned
workers that exit when the command dies; `ray`: one Ray task per run), each running its own
`Pipeline` with one rollout thread; `lockstep`: threads of this process whose searches are simulated
together, one batch per horse per round, on every CPU (`lockstep_runner`). A run's result depends
only on its `RunSpec` (config and seed), never on the worker that ran it. A run that raises is logged to `failures.log` and left
unfinished while the others go on (the jobs layer's one failure policy).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.experiments.design import ExperimentConfig, RunSpec, run_specs
from equigait.experiments.layout import (
    FAILURES_LOG,
    MANIFEST,
    MANIFEST_FORMAT,
    is_finished,
    load_manifest,
    run_dir,
)
from equigait.io import read_json, write_json
from equigait.jobs import JOB_EXECUTORS, available_cpus, check_executor, exclusive_dir, run_jobs

RUNNERS = (*JOB_EXECUTORS, "lockstep")
OnDone = Callable[[RunSpec, dict[str, Any], int, int], None]

__all__ = ["available_cpus", "is_finished", "load_manifest", "run_dir", "run_experiment"]


@dataclass(frozen=True)
class Failure:
    run_id: str
    error: str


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
        old = read_json(path)
        if not isinstance(old, dict) or old != json.loads(json.dumps(manifest)):
            diff = _difference(old.get("config", {}) if isinstance(old, dict) else {}, manifest["config"])
            raise InputError(
                f"holds an experiment with another configuration ({diff}); "
                "rerun with the same options to resume it, or choose another --out",
                source=str(out),
            )
    else:
        write_json(path, manifest)
    return specs


def _check_started_fitness(out: Path, specs: Sequence[RunSpec]) -> None:
    """Each started run's config.json holds the weights it began with: refuse if they are not the
    ones this design gives it (`optimise.rundir.check_started_fitness`)."""
    from equigait.optimise.rundir import check_started_fitness

    for spec in specs:
        check_started_fitness(
            run_dir(out, spec) / "config.json",
            spec.optimise_config(),
            whole="design",
            remedy="resume with --fitness FILE holding the weights the runs were started with, or choose another --out",
        )


def _difference(old: dict[str, Any], new: dict[str, Any]) -> str:
    keys = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
    return "; ".join(f"{k}: was {old.get(k)!r}, now {new.get(k)!r}" for k in keys[:3]) or "run list differs"


def run_one(job: tuple[dict[str, Any], str]) -> dict[str, Any]:
    """Do (or finish) one run into its folder; top-level so process pools and Ray can call it."""
    from equigait.optimise.pipeline import Pipeline

    spec_json, out_dir = job
    spec = RunSpec.from_json(spec_json)
    path = Path(out_dir)
    done = path / "result.json"
    if done.exists():
        return dict(read_json(done))
    return Pipeline(spec.optimise_config(), path, nthread=1).run()


def check_runner(runner: str, workers: int | None, address: str | None) -> None:
    check_executor(runner, workers, address, kinds=RUNNERS)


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
    by_id = {s.run_id: s for s in specs}
    pending = [s for s in specs if not is_finished(out, s)]
    total, done = len(specs), len(specs) - len(pending)

    def finished(run_id: str, result: dict[str, Any]) -> None:
        nonlocal done
        done += 1
        if on_done is not None:
            on_done(by_id[run_id], result, done, total)

    if runner == "lockstep":
        from equigait.experiments.lockstep_runner import run_lockstep

        failures = run_lockstep([(s, run_dir(out, s)) for s in pending], workers=workers, on_done=finished)
    else:
        failures = run_jobs(
            run_one,
            [(s.run_id, (s.to_json(), str(run_dir(out, s)))) for s in pending],
            executor=runner,
            workers=workers,
            address=address,
            on_done=finished,
        )
    if failures:
        with open(out / FAILURES_LOG, "a", encoding="utf-8") as log:
            for f in failures:
                log.write(f"=== {f.job} ({time.strftime('%Y-%m-%d %H:%M:%S')})\n{f.detail}\n")
    return [Failure(f.job, f.error) for f in failures]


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
    with exclusive_dir(out, "equigait experiment"):
        _check_started_fitness(out, specs)  # under the lock: no other command is writing a run folder
        failures = execute(specs, out, runner=runner, workers=workers, address=address, on_done=on_done)
        summary = write_outputs(out)
    summary["failed_runs"] = [asdict(f) for f in failures]
    return summary
