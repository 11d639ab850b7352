"""Running a herd: every horse optimised, delivered and exported; herd.json kept current.

Layout of the herd folder::

    herd_config.json          the configuration (a rerun must match it)
    herd.json                 the viewer's manifest: the horses done so far, rewritten atomically
    herd.usda                 with --formats usd: a USD stage referencing every done horse's .usd,
                              side by side in rows (rewritten at the end of each command)
    horses/<id>/              each horse's optimise run dir, model.xml, motion.npz, exports, entry.json

Executors (`equigait.jobs.run_jobs`): "inprocess" does the horses one after another in this process
(each simulator with the default rollout threads); "local" runs one horse per spawned worker
process (one rollout thread each; workers exit when the command dies); "ray" runs one Ray task per
horse. A horse's result depends only on its configuration and seed, so every executor gives the
same herd (the simulation does not depend on the thread count: the control table avoids BLAS). A
horse that fails is reported and the others go on (the jobs layer's one failure policy); the herd
then stays incomplete, and a rerun of the same command retries it. A killed herd, rerun with the
same command, skips the horses that are done and resumes the others from their pipeline
checkpoints; a horse started on other fitness weights (the defaults changed since) is refused
in one line, as an experiment's run is. The herd folder is locked while a command works on it.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from equigait.herd.config import HerdConfig, check_out_dir
from equigait.herd.horse_job import HorseJob, read_done_entry, run_horse
from equigait.io import write_json
from equigait.jobs import check_executor, exclusive_dir, run_jobs
from equigait.optimise.rundir import check_started_fitness
from equigait.optimise.search import Progress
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
    write_json(path, herd_manifest(cfg, entries), indent=1)
    return path


def herd_jobs(cfg: HerdConfig, out: Path, *, nthread: int) -> list[HorseJob]:
    herd_dir = str(out.resolve())
    jobs = []
    for horse in cfg.horses():
        opt = cfg.optimise_config(horse)
        opt.horse.spec()  # builds the body now: a bad growth file or age fails before any simulation
        jobs.append(HorseJob(horse, opt, herd_dir, cfg.formats, nthread))
    return jobs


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
    pipeline's per-generation progress of the horse being optimised. The returned dict's
    `failed_horses` lists the horses that raised this time (id and error).
    """
    check_executor(executor, workers, address)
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

    def finished(_name: str, entry: Entry) -> None:
        entries[int(entry["index"])] = entry
        write_manifest(out, cfg, list(entries.values()))
        if on_horse is not None:
            on_horse(entry, len(entries), cfg.count)

    with exclusive_dir(out, "equigait herd"):
        # under the lock: no other command is writing a horse's folder; a finished herd runs
        # nothing new, so it cannot mix and is left to rerun as it always did
        for job in jobs if todo else ():
            # a herd records --fitness in herd_config.json when given, so only one begun without
            # it gets here, and a --fitness file now would change that record: another --out
            check_started_fitness(
                job.horse_dir / "config.json",
                job.optimise,
                whole="herd",
                remedy="start the herd again with another --out (or finish it with the release it began on)",
            )
        if executor == "inprocess" and progress is not None:
            jobs_fn: Callable[[HorseJob], Entry] = functools.partial(_run_with_progress, progress)
        else:
            jobs_fn = run_horse
        failures = run_jobs(
            jobs_fn,
            [(j.horse.id, j) for j in todo],
            executor=executor,
            workers=workers,
            address=address,
            on_done=finished,
            ray_retries=1,
        )
        if "usd" in cfg.formats and entries:
            write_usd_herd(out, list(entries.values()))
    manifest = herd_manifest(cfg, list(entries.values()))
    manifest["failed_horses"] = [{"id": f.job, "error": f.error} for f in failures]
    return manifest


def write_usd_herd(out: Path, entries: Sequence[Entry]) -> Path:
    """herd.usda in `out` referencing each done horse's .usd (herd order), at the clips' frame rate."""
    import mujoco

    from equigait.export.layout import footprint
    from equigait.export.motion import DEFAULT_FPS
    from equigait.export.motion_io import MODEL_FILE
    from equigait.export.usd import write_herd_usda  # usd-core is slow to load: only when asked for

    horses = []
    for entry in sorted(entries, key=lambda e: int(e["index"])):
        model = mujoco.MjModel.from_xml_path(str(out / entry["run_dir"] / MODEL_FILE))
        horses.append((str(entry["id"]), out / entry["files"]["usd"], footprint(model)))
    # Every horse of a herd is exported at the same rate; a stage has one.
    return write_herd_usda(horses, out, float(entries[0].get("fps", DEFAULT_FPS)))


def _run_with_progress(progress: Callable[[Progress], None], job: HorseJob) -> Entry:
    return run_horse(job, progress)
