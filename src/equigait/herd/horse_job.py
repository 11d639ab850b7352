"""One horse of a herd, start to finish: optimise, deliver, export, and its herd.json entry.

`run_horse` is what a worker process or Ray task runs; `HorseJob` is its frozen, picklable input.
The horse folder is its state: the pipeline resumes from its checkpoints, the delivery and exports
are redone only when missing, and `entry.json` (written last, atomically) marks the horse done.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco

from equigait.export import export_all
from equigait.export.manifest_entry import manifest_entry
from equigait.export.motion import Motion
from equigait.export.motion_io import load_run
from equigait.export.video import render_video
from equigait.herd.deliver import prepare_run
from equigait.herd.sample import HorseDraw
from equigait.io import write_json
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.search import Progress

ENTRY_FILE = "entry.json"
HORSES_DIR = "horses"
VIDEO = "mp4"
# What a failed offscreen render raises: no EGL/OSMesa library (ImportError, OSError), no usable GL
# context (RuntimeError, mujoco.FatalError), or ffmpeg refusing the stream (OSError, BrokenPipeError).
RENDER_ERRORS: tuple[type[BaseException], ...] = (ImportError, OSError, RuntimeError, mujoco.FatalError)


@dataclass(frozen=True)
class HorseJob:
    horse: HorseDraw
    optimise: OptimiseConfig
    herd_dir: str  # absolute: Ray workers need not share the driver's working directory
    formats: tuple[str, ...]
    nthread: int = 0  # rollout threads of the horse's simulator (1 in parallel workers)

    @property
    def horse_dir(self) -> Path:
        return Path(self.herd_dir) / HORSES_DIR / self.horse.id


def read_done_entry(horse_dir: Path) -> dict[str, Any] | None:
    """The horse's entry if it is done: entry.json, result.json and every listed file exist."""
    path = horse_dir / ENTRY_FILE
    if not (path.is_file() and (horse_dir / "result.json").is_file()):
        return None
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):  # unreadable, not UTF-8, not JSON: the horse is done again
        return None
    herd_dir = horse_dir.parent.parent
    files = entry.get("files", {}) if isinstance(entry, dict) else {}
    if not files or not all((herd_dir / p).is_file() for p in files.values()):
        return None
    return dict(entry)


def _render(model: mujoco.MjModel, motion: Motion, path: Path) -> tuple[Path | None, str | None]:
    try:
        return render_video(model, motion, path), None
    except RENDER_ERRORS as exc:
        path.unlink(missing_ok=True)
        return None, f"{type(exc).__name__}: {exc}".strip()


def entry_extra(job: HorseJob, motion: Motion, result: dict[str, Any]) -> dict[str, Any]:
    meta = motion.metadata
    return {
        "index": job.horse.index,
        "dimensions": {
            "hip_height_m": meta["hip_height_m"],
            "withers_height_m": meta["withers_height_m"],
            "body_length_m": meta["body_length_m"],
            "stance_width_m": meta["stance_width_m"],
            "conformation": meta["conformation"],
        },
        "mean_speed_mps": meta["mean_speed_mps"],
        "footfall_order": meta["footfall_order"],
        "gait_fitness": result["gait_fitness"],
        "best_fitness": result["best_fitness"],
        "evaluations": result["evaluations"],
        "run_dir": job.horse_dir.relative_to(job.herd_dir).as_posix(),
        "wall_s": result["wall_s"],
    }


def run_horse(job: HorseJob, progress: Callable[[Progress], None] | None = None) -> dict[str, Any]:
    """Do (or finish) one horse; returns its herd.json entry (paths relative to the herd folder)."""
    done = read_done_entry(job.horse_dir)
    if done is not None:
        return done
    result = Pipeline(job.optimise, job.horse_dir, nthread=job.nthread, progress=progress).run()
    prepare_run(job.horse_dir, horse_id=job.horse.id)
    model, motion = load_run(job.horse_dir)
    files = export_all(model, motion, job.horse_dir, [f for f in job.formats if f != VIDEO])
    extra = entry_extra(job, motion, result)
    if VIDEO in job.formats:
        video, why = _render(model, motion, job.horse_dir / f"{motion.horse_id}.{VIDEO}")
        if video is not None:
            files[VIDEO] = video
        else:
            extra["skipped"] = {VIDEO: f"offscreen rendering failed ({why})"}
    entry = manifest_entry(motion, files, job.herd_dir, **extra)
    write_json(job.horse_dir / ENTRY_FILE, entry, indent=1)
    return entry
