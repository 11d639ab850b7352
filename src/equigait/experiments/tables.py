"""Mean ± sd tables per (model, approach): fitness, walk quality, validation falls, compute cost."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from equigait.experiments import measures
from equigait.experiments.collect import RunRecord

# (key, label, value of one run)
QUALITY: tuple[tuple[str, str, Callable[[RunRecord], float]], ...] = (
    ("best_fitness", "final best fitness (search)", lambda r: float(r.result["best_fitness"])),
    ("gait_fitness", "gait fitness", measures.final_gait_fitness),
    ("sd_fitness", "s-d fitness", lambda r: float(r.result["sd_fitness"])),
    ("speed_mps", "speed (m/s)", lambda r: float(r.result["metrics"]["speed_mps"])),
    ("duty_factor", "duty factor", lambda r: float(r.result["metrics"]["duty_factor"])),
    ("fallen_rate", "fallen at validation", lambda r: float(bool(r.result["validation"]["fallen"]))),
)
COST: tuple[tuple[str, str, Callable[[RunRecord], float]], ...] = (
    ("wall_s", "search wall time (s)", measures.wall_s),
    ("evaluations", "search evaluations", lambda r: float(measures.evaluations(r))),
    ("evaluations_with_sweep", "evaluations incl. sweep", lambda r: float(r.result["evaluations"])),
    ("cache_hits", "GE cache hits", lambda r: float(r.result["cache_hits"])),
)


def _stat(values: Sequence[float]) -> dict[str, float | int | None]:
    v = np.asarray(values, dtype=float)
    return {
        "n": int(v.size),
        "mean": float(v.mean()) if v.size else None,
        "sd": float(v.std(ddof=1)) if v.size > 1 else None,
    }


def table(
    records: Sequence[RunRecord],
    columns: Sequence[tuple[str, str, Callable[[RunRecord], float]]],
    *,
    by_model: bool = True,
) -> list[dict[str, Any]]:
    """One row per (model, approach) (or per approach), in design order."""
    keys: list[tuple[str, str]] = []
    for r in records:
        k = (r.spec.model if by_model else "all", r.spec.approach)
        if k not in keys:
            keys.append(k)
    keys.sort(key=lambda k: (len(k[0]), k[0]))
    rows = []
    for model, approach in keys:
        sel = [r for r in records if r.spec.approach == approach and (not by_model or r.spec.model == model)]
        rows.append(
            {
                "model": model,
                "approach": approach,
                "runs": len(sel),
                **{key: _stat([f(r) for r in sel]) for key, _label, f in columns},
            }
        )
    return rows


def labels(columns: Sequence[tuple[str, str, Callable[[RunRecord], float]]]) -> dict[str, str]:
    return {key: label for key, label, _f in columns}
