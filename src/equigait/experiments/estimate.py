"""Wall-time estimate of a design, from one measured generation per (model, search mode).

For each model, one sequential and one parallel pipeline run with zero generations (generation 0
only: one population of `population` evaluations per phase) are timed here; the s-d sweep and the
final re-scoring and validation are timed as the per-run overhead. A run of each series is then

    sequential, cmaes      (G + 1) (t_sd + t_gait) + overhead
    parallel               (G + 1) t_combined + overhead
    parallel_equal_time    (2G + 1) t_combined + overhead
    hybrid                 2 (G // 2 + 1) (t_sd + t_gait) + overhead

and the design's total is spread over the cores (runs are independent). The GE fitness cache saves
evaluations in later generations, so this is an upper estimate for GE; CMA-ES has no cache.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from equigait.experiments.design import SERIES, ExperimentConfig, table1_params
from equigait.experiments.models import MODELS
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.rundir import stats_rows


@dataclass(frozen=True)
class GenerationTimes:
    model: str
    sd_s: float
    gait_s: float
    combined_s: float
    overhead_s: float  # sweep + final scoring + validation, per run


def time_generations(model: str, population: int, cycles: float) -> GenerationTimes:
    params = table1_params(0, population)
    times: dict[str, float] = {}
    overheads = []
    with tempfile.TemporaryDirectory(prefix="equigait-estimate-") as tmp:
        for approach in ("sequential", "parallel"):
            out = Path(tmp) / approach
            t0 = time.perf_counter()
            cfg = OptimiseConfig(
                age_days=MODELS[model], params=params, approach=approach, seed=1, cycles=cycles
            )
            Pipeline(cfg, out, nthread=1).run()
            total = time.perf_counter() - t0
            gen = 0.0
            for phase_dir in sorted((out / "phases").iterdir()):
                wall = sum(float(r["wall_s"]) for r in stats_rows(phase_dir / "stats.csv"))
                times[phase_dir.name.split("_", 1)[1]] = wall
                gen += wall
            overheads.append(total - gen)
    return GenerationTimes(
        model, times["sd"], times["gait"], times["combined"], sum(overheads) / len(overheads)
    )


def run_seconds(t: GenerationTimes, approach: str, generations: int) -> float:
    g = generations * SERIES[approach].generation_factor
    if approach in ("sequential", "cmaes"):
        return (g + 1) * (t.sd_s + t.gait_s) + t.overhead_s
    if approach == "hybrid":
        return 2 * (max(1, g // 2) + 1) * (t.sd_s + t.gait_s) + t.overhead_s
    return (g + 1) * t.combined_s + t.overhead_s


def estimate(config: ExperimentConfig, cores: int) -> dict[str, object]:
    per_model = {m: time_generations(m, config.population, config.cycles) for m in config.models}
    per_run = {
        m: {a: run_seconds(t, a, config.generations) for a in config.approaches} for m, t in per_model.items()
    }
    core_s = config.runs * sum(sum(v.values()) for v in per_run.values())
    return {
        "generation_s": {
            m: {"sd": t.sd_s, "gait": t.gait_s, "combined": t.combined_s, "overhead": t.overhead_s}
            for m, t in per_model.items()
        },
        "run_s": per_run,
        "core_hours": core_s / 3600,
        "cores": cores,
        "wall_hours": core_s / 3600 / cores,
    }
