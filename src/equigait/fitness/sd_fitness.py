"""Spring-damper fitness (paper §5.2): how closely the joints follow the commanded gait; lower is better.

    score = w_tracking    * rms / tracking_scale_deg               all driven joints together
          + w_worst_joint * max_j rms_j / tracking_scale_deg       the joint that follows worst
          + w_energy      * COT / reference_cot                    (off by default)

Every component is capped at `error_cap`; NaN counts as the cap. Fallen and diverged candidates
score above every walker (see `failure`), so the s-d sweep's "most stable" values come first.

Defaults, all [ESTIMATE]s (the paper gives no weights):
- tracking_scale_deg 5: 5 deg RMS scores 1 per unit weight; about the between-horse SD of walk
  peak angles (3-11 deg, Nicodemus & Holt 2006), so errors below it are within natural variation.
- w_worst_joint 0.5: a uniform stiffness that is too weak shows first in one heavy joint (shoulder,
  hip) while the overall RMS still looks fine; half weight keeps the overall fit primary.
- w_energy 0: the paper scores s-d values on tracking only; a small weight (0.05) would prefer the
  softer of two equally faithful settings.
- error_cap 10 (50 deg RMS at the default scale).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from equigait.fitness.config_table import Rule, check_number, from_table
from equigait.fitness.failure import MAX_CAP, MAX_WEIGHT, apply_failures, capped, walking_bound
from equigait.fitness.gait_fitness import REFERENCE_COT
from equigait.physics.metrics_types import Metrics

_WEIGHT = Rule(high=MAX_WEIGHT)
_RULES: Mapping[str, Rule] = {
    "w_tracking": _WEIGHT,
    "w_worst_joint": _WEIGHT,
    "w_energy": _WEIGHT,
    "tracking_scale_deg": Rule(low_open=True, high=1e6),
    "reference_cot": Rule(low_open=True, high=1e6),
    "error_cap": Rule(low_open=True, high=MAX_CAP),
}
_WEIGHTS = ("w_tracking", "w_worst_joint", "w_energy")


@dataclass(frozen=True)
class SDFitnessConfig:
    w_tracking: float = 1.0
    w_worst_joint: float = 0.5
    w_energy: float = 0.0
    tracking_scale_deg: float = 5.0
    reference_cot: float = REFERENCE_COT
    error_cap: float = 10.0

    def __post_init__(self) -> None:
        for f in fields(self):
            check_number(getattr(self, f.name), _RULES[f.name], f.name, "SDFitnessConfig")

    @property
    def walking_bound(self) -> float:
        """No walking candidate scores above this; every fallen one scores above it + 1."""
        return walking_bound(tuple(getattr(self, w) for w in _WEIGHTS), self.error_cap)

    @classmethod
    def from_table(cls, table: Mapping[str, Any], *, source: str, prefix: str = "") -> SDFitnessConfig:
        """From a TOML table, e.g. `[fitness.sd]`."""
        return from_table(cls, table, _RULES, source=source, prefix=prefix)

    def to_table(self) -> dict[str, Any]:
        return asdict(self)


def sd_fitness_terms(metrics: Metrics, config: SDFitnessConfig) -> dict[str, np.ndarray]:
    """Each weighted, capped component, shape (B,), before the fallen/diverged rule."""
    cap = config.error_cap
    per_joint = np.asarray(metrics.tracking_rms_per_joint_deg, dtype=np.float64)
    if per_joint.ndim != 2 or per_joint.shape[1] == 0:
        worst = np.full(metrics.batch_size, np.nan)
    else:
        # NaN joints are ignored; a candidate with no finite joint gets NaN, hence the cap
        finite = np.where(np.isnan(per_joint), -np.inf, per_joint)
        worst = finite.max(axis=1)
        worst = np.where(np.isneginf(worst), np.nan, worst)
    scale = config.tracking_scale_deg
    rms = np.asarray(metrics.tracking_rms_deg, dtype=np.float64)
    cot = np.asarray(metrics.cost_of_transport, dtype=np.float64)
    with np.errstate(all="ignore"):  # overflow to inf is capped below
        tracking_err, worst_err, energy_err = rms / scale, worst / scale, cot / config.reference_cot
    return {
        "tracking": config.w_tracking * capped(tracking_err, cap),
        "worst_joint": config.w_worst_joint * capped(worst_err, cap),
        "energy": config.w_energy * capped(energy_err, cap),
    }


def sd_fitness(metrics: Metrics, config: SDFitnessConfig) -> np.ndarray:
    """Score of each candidate, float64 (B,), lower is better, never NaN."""
    terms = sd_fitness_terms(metrics, config)
    total = np.sum(np.stack(list(terms.values()), axis=0), axis=0)
    return apply_failures(total, metrics, config.walking_bound)
