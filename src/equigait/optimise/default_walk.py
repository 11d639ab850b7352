"""The walk a generated horse gets before any optimisation: the shipped base-model gait moved to the
horse by dynamic similarity, on the horse's own mass-scaled gains times the calibrated multipliers.

This is the search's start point (the grammar's centre) and what `equigait simulate` plays when no
gait or gains are given.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equigait.anatomy import HorseSpec
from equigait.gait import Gait
from equigait.optimise.calibration_data import load_base_gait, load_sd_multipliers
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.optimise.transfer import scaled_gait, start_point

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
    start = start_point(spec, load_base_gait(base_gait_file))  # the search's own start point
    km, bm = load_sd_multipliers(base_range_file)
    return DefaultWalk(start.base_gait, start.base_kp * km, start.base_kv * bm, (km, bm))
