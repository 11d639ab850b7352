"""The walk a generated horse gets before any optimisation: the shipped base-model gait moved to the
horse by dynamic similarity, on the horse's own mass-scaled gains times the calibrated multipliers.

This is the search's start point (the grammar's centre) and what `equigait simulate` plays when no
gait or gains are given.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec, build_spec
from equigait.gait import Gait
from equigait.optimise.calibration_data import load_base_gait, load_sd_multipliers
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.optimise.transfer import scaled_gait
from equigait.physics.model import default_gains

__all__ = ["ADULT_AGE_DAYS", "DefaultWalk", "default_walk", "scaled_gait"]


@dataclass(frozen=True)
class DefaultWalk:
    gait: Gait
    kp: np.ndarray  # (nj,) joint_names() order
    kv: np.ndarray
    multipliers: tuple[float, float]


def default_walk(
    spec: HorseSpec, *, base_gait_file: Path | None = None, base_range_file: Path | None = None
) -> DefaultWalk:
    base = build_spec(ADULT_AGE_DAYS)
    gait = scaled_gait(load_base_gait(base_gait_file), spec.hip_height_m, base.hip_height_m)
    km, bm = load_sd_multipliers(base_range_file)
    kp, kv = default_gains(spec)
    return DefaultWalk(gait, kp * km, kv * bm, (km, bm))
