"""Gait transfer by dynamic similarity: the adult base model's gait, played by a horse of any size.

At equal Froude number (v^2 / g h) the stride period scales with sqrt(hip height h), so the base
gait's period is scaled by sqrt(h / h_base); joint-angle curves are kept (geometric similarity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from equigait.anatomy import HorseSpec, build_spec
from equigait.gait import Gait
from equigait.gait.seed import seed_gait
from equigait.optimise.config import ADULT_AGE_DAYS
from equigait.physics.model import default_gains


def scaled_gait(gait: Gait, hip_height_m: float, base_hip_height_m: float) -> Gait:
    """Dynamic similarity: the same Froude number means period proportional to sqrt(hip height)."""
    return replace(gait, period_s=gait.period_s * math.sqrt(hip_height_m / base_hip_height_m), name="seed")


@dataclass(frozen=True)
class StartPoint:
    """Where a horse's search starts: the calibrated base gait and the reconstructed walk seed,
    both transferred to the horse, and the horse's OWN mass-scaled default gains (the sweep's unit:
    kp = c_j m g h, so a multiplier means the same stiffness relative to body weight at any age)."""

    base_gait: Gait  # the search's start (`result.json`: base_gait_fitness)
    walk_seed: Gait  # the unoptimised reconstruction (`result.json`: walk_seed_fitness)
    base_kp: np.ndarray
    base_kv: np.ndarray


def start_point(spec: HorseSpec, base_gait: Gait) -> StartPoint:
    base_spec = build_spec(ADULT_AGE_DAYS)
    kp, kv = default_gains(spec)
    return StartPoint(
        scaled_gait(base_gait, spec.hip_height_m, base_spec.hip_height_m),
        scaled_gait(seed_gait(), spec.hip_height_m, base_spec.hip_height_m),
        kp,
        kv,
    )
