"""Scores for candidates that fell or diverged: worse than any candidate that walked.

Each fitness caps every walking component at `error_cap`, so a walking score is at most
`bound = error_cap * sum(weights)`. Then, lower is better:

    walked:    [0, bound]
    fallen:    bound + 1 + (1 - upright) / 2 + 1 / (2 (1 + distance))   in (bound + 1, bound + 2]:
               longer upright (share of the run before the first fall) and further before/while
               falling rank better (distance < 0 or not finite counts as 0)
    diverged:  bound + 3                        the simulation itself is unusable, worst of all

Configs bound weights and caps to <= 1e6 so that bound + 1 stays resolvable in float64.
"""

from __future__ import annotations

import numpy as np

from equigait.physics.metrics_types import Metrics

MAX_WEIGHT = 1e6
MAX_CAP = 1e6


def walking_bound(weights: tuple[float, ...], error_cap: float) -> float:
    return float(error_cap * sum(weights))


def fallen_floor(bound: float) -> float:
    """Every fallen (or diverged) candidate scores strictly above this; every walker at or below `bound`."""
    return bound + 1.0


def capped(error: np.ndarray, cap: float) -> np.ndarray:
    """Clip a non-negative error to [0, cap]; NaN (no measurement) counts as the cap."""
    e = np.asarray(error, dtype=np.float64)
    return np.clip(np.where(np.isnan(e), cap, e), 0.0, cap)


def apply_failures(walk_score: np.ndarray, metrics: Metrics, bound: float) -> np.ndarray:
    walk = np.clip(
        np.nan_to_num(np.asarray(walk_score, dtype=np.float64), nan=bound, posinf=bound), 0.0, bound
    )
    d = np.asarray(metrics.distance_m, dtype=np.float64)
    d = np.where(np.isfinite(d), np.maximum(d, 0.0), 0.0)
    up = np.asarray(metrics.upright_fraction, dtype=np.float64)
    up = np.clip(np.where(np.isfinite(up), up, 0.0), 0.0, 1.0)
    fallen_score = fallen_floor(bound) + 0.5 * (1.0 - up) + 0.5 / (1.0 + d)
    diverged = np.asarray(metrics.diverged, dtype=bool)
    fallen = np.asarray(metrics.fallen, dtype=bool)
    out = np.where(fallen, fallen_score, walk)
    return np.where(diverged, bound + 3.0, out).astype(np.float64, copy=False)
