"""What the benches replay from a finished `equigait optimise` run: its configuration, best gait and gains."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec, build_spec
from equigait.gait import Gait
from equigait.gait.io import load_gait
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.default_walk import default_walk
from equigait.physics.sd_io import load_sd


def calibration_files(calibration: Path | None) -> dict[str, Path]:
    """default_walk's keyword arguments for a calibration folder (base_gait.toml and
    sd_base_range.toml, as `equigait calibrate --out` writes); none for the shipped calibration."""
    if calibration is None:
        return {}
    return {
        "base_gait_file": calibration / "base_gait.toml",
        "base_range_file": calibration / "sd_base_range.toml",
    }


def calibration_cone(calibration: Path | None) -> str:
    """The friction cone a calibration folder was made on (the shipped one's when None)."""
    from equigait.optimise.calibration_data import BASE_RANGE_FILE, load_calibration_cone

    return load_calibration_cone(None if calibration is None else calibration / BASE_RANGE_FILE)


def best_walk(run: Path) -> tuple[OptimiseConfig, Gait, np.ndarray, np.ndarray]:
    """config.json, best_gait.toml and best_sd.toml (kp, kv) of the run folder `run`."""
    cfg = OptimiseConfig.from_json(json.loads((run / "config.json").read_text(encoding="utf-8")))
    kp, kv = load_sd(run / "best_sd.toml")
    return cfg, load_gait(run / "best_gait.toml"), kp, kv


def replay_walks(
    ages: list[float], runs: list[Path], *, default_timestep: float, calibration: Path | None = None
) -> Iterator[tuple[str, HorseSpec, Gait, np.ndarray, np.ndarray, float]]:
    """(label, spec, gait, kp, kv, timestep): each age's default walk of `calibration` (the shipped
    one when None) at `default_timestep`, then each run folder's best walk at the run's own."""
    files = calibration_files(calibration)
    for age in ages:
        spec = build_spec(age)
        w = default_walk(spec, **files)
        yield f"default walk {age:g} d", spec, w.gait, w.kp, w.kv, default_timestep
    for run in runs:
        cfg, gait, kp, kv = best_walk(run)
        yield f"{run} ({cfg.age_days:g} d)", cfg.horse.spec(), gait, kp, kv, cfg.timestep
