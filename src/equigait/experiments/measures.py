"""Per-run quantities the tables, claims and figures use, each computed from one `RunRecord`.

Every quantity is read from `all_generations.csv` rows or the run's `result.json`, so anyone can
recompute the report's statistics from those files.
"""

from __future__ import annotations

import math

import numpy as np

from equigait.experiments.collect import RunRecord

GAIT_MODES = ("gait", "combined")  # phases scored with the gait fitness


def final_gait_fitness(rec: RunRecord) -> float:
    """The final best gait and s-d re-scored with the gait fitness alone (comparable across approaches;
    a parallel run's search fitness also holds the s-d term)."""
    return float(rec.result["gait_fitness"])


def final_phase_rows(rec: RunRecord) -> list[dict[str, object]]:
    last = max(int(r["phase_index"]) for r in rec.rows)  # type: ignore[call-overload]
    return [r for r in rec.rows if r["phase_index"] == last]


def average_fitness(rec: RunRecord) -> float:
    """Mean over the generations of the final phase of the population's average fitness (Fig. 5's
    "average fitness" curve reduced to one number per run)."""
    vals = np.array([float(r["mean"]) for r in final_phase_rows(rec)])  # type: ignore[arg-type]
    vals = vals[np.isfinite(vals)]
    return float(vals.mean()) if vals.size else math.nan


def sd_rows(rec: RunRecord) -> list[dict[str, object]]:
    """Rows of the first s-d phase (sequential's s-d search: Figs. 3-4)."""
    first = [r for r in rec.rows if r["mode"] == "sd"]
    if not first:
        return []
    index = first[0]["phase_index"]
    return [r for r in first if r["phase_index"] == index]


def sd_best(rec: RunRecord) -> float:
    rows = sd_rows(rec)
    vals = np.array([float(r["best"]) for r in rows])  # type: ignore[arg-type]
    vals = vals[np.isfinite(vals)]
    return float(vals.min()) if vals.size else math.nan


def sd_start(rec: RunRecord, column: str) -> float:
    rows = sd_rows(rec)
    return float(rows[0][column]) if rows else math.nan  # type: ignore[arg-type]


def evaluations(rec: RunRecord) -> int:
    return rec.total_evaluations


def wall_s(rec: RunRecord) -> float:
    return rec.total_wall_s
