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
    # credible-walk measures of the validation walk (physics/walk_metrics.py); NaN where a run
    # predates them
    ("planted_duty_min", "planted duty factor (worst hoof)", lambda r: _walk(r, "planted_duty_factors", min)),
    ("slip_max_cm", "slip per stance, worst hoof (cm)", lambda r: 100.0 * _walk(r, "slip_per_stance_m", max)),
    (
        "peak_fore_load",
        "peak fore-hoof load (N/kg)",
        lambda r: _walk(r, "peak_hoof_load_n_per_kg", None, "fore"),
    ),
    ("drift_m", "|lateral drift| per 10 cycles (m)", lambda r: abs(_walk(r, "lateral_drift_m"))),
    ("crab_deg", "|crab angle| (deg)", lambda r: abs(_walk(r, "crab_angle_deg"))),
    ("cot", "per-joint cost of transport", lambda r: _walk(r, "cost_of_transport")),
)


def _walk(
    r: RunRecord, key: str, reduce: Callable[..., float] | None = None, part: str | None = None
) -> float:
    v = r.result.get("validation", {}).get(key)
    if v is None:
        return float("nan")
    if part is not None:
        return float(v[part])
    if isinstance(v, dict):
        vals = [float(x) for x in v.values()]
        return float(reduce(vals)) if reduce else float("nan")
    return float(v)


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
