"""Wall-time estimate of a design, from a few measured generations per (model, search mode).

For each model, one sequential and one parallel pipeline run of PROBE_GENERATIONS generations are
timed here on one thread (an experiment runs one single-threaded run per core), with the design's
own run settings (timestep, friction cone, calibration, fitness; before 2026-12-24 the probes ran
the defaults whatever `--timestep` said). Generation 0 (a
fresh RampedFullGrow population, every phenotype new) and the later generations (the GE fitness
cache already answering repeats: measured on a Table-1 run, later s-d generations evaluate ~35 of
75 and cost ~40 % of generation 0) are timed apart; the s-d sweep, the final selection and the
delivery are the per-run overhead. With t0 the first generation's time and t the mean of the
later ones, a run of each series is

    sequential, cmaes      (t0 + G t)_sd + (t0 + G t)_gait + overhead
    parallel               (t0 + G t)_combined + overhead
    parallel_equal_time    (t0 + 2G t)_combined + overhead
    hybrid                 2 [(t0 + (G // 2) t)_sd + (t0 + (G // 2) t)_gait] + overhead

and the design's total is spread over the cores (runs are independent). Generations past the probe
repeat more phenotypes still as the population converges, so for GE this stays an upper estimate;
the closing note of the throughput issue compares it with a measured run. CMA-ES has no cache.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

from equigait.experiments.design import SERIES, ExperimentConfig, run_specs
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.rundir import stats_rows

PROBE_GENERATIONS = 2  # generations 1..PROBE_GENERATIONS give the later-generation time


@dataclass(frozen=True)
class GenerationTimes:
    model: str
    sd_s: float  # a later generation of each phase (mean over the probe's generations 1..)
    gait_s: float
    combined_s: float
    overhead_s: float  # sweep + final selection + delivery, per run
    sd_first_s: float = 0.0  # generation 0 of each phase
    gait_first_s: float = 0.0
    combined_first_s: float = 0.0


def probe_config(config: ExperimentConfig, model: str, approach: str) -> OptimiseConfig:
    """The probe run of `model` and `approach`: the design's own run settings (timestep, cone,
    calibration, fitness, sweep, final selection), seed 1, PROBE_GENERATIONS generations."""
    spec = run_specs(replace(config, models=(model,), approaches=(approach,), runs=1))[0]
    return replace(spec, seed=1, generations=PROBE_GENERATIONS).optimise_config()


def time_generations(model: str, config: ExperimentConfig) -> GenerationTimes:
    times: dict[str, float] = {}
    first: dict[str, float] = {}
    overheads = []
    with tempfile.TemporaryDirectory(prefix="equigait-estimate-") as tmp:
        for approach in ("sequential", "parallel"):
            out = Path(tmp) / approach
            t0 = time.perf_counter()
            cfg = probe_config(config, model, approach)
            Pipeline(cfg, out, nthread=1).run()
            total = time.perf_counter() - t0
            gen = 0.0
            for phase_dir in sorted((out / "phases").iterdir()):
                walls = [float(r["wall_s"]) for r in stats_rows(phase_dir / "stats.csv")]
                name = phase_dir.name.split("_", 1)[1]
                first[name] = walls[0]
                times[name] = sum(walls[1:]) / len(walls[1:])
                gen += sum(walls)
            overheads.append(total - gen)
    return GenerationTimes(
        model,
        times["sd"],
        times["gait"],
        times["combined"],
        sum(overheads) / len(overheads),
        first["sd"],
        first["gait"],
        first["combined"],
    )


def run_seconds(t: GenerationTimes, approach: str, generations: int) -> float:
    g = generations * SERIES[approach].generation_factor

    def phase(t0: float, later: float, n: int) -> float:
        return t0 + n * later

    if approach in ("sequential", "cmaes"):
        return phase(t.sd_first_s, t.sd_s, g) + phase(t.gait_first_s, t.gait_s, g) + t.overhead_s
    if approach == "hybrid":
        half = max(1, g // 2)
        return 2 * (phase(t.sd_first_s, t.sd_s, half) + phase(t.gait_first_s, t.gait_s, half)) + t.overhead_s
    return phase(t.combined_first_s, t.combined_s, g) + t.overhead_s


def estimate(config: ExperimentConfig, cores: int) -> dict[str, object]:
    per_model = {m: time_generations(m, config) for m in config.models}
    per_run = {
        m: {a: run_seconds(t, a, config.generations) for a in config.approaches} for m, t in per_model.items()
    }
    core_s = config.runs * sum(sum(v.values()) for v in per_run.values())
    return {
        "generation_s": {
            m: {
                "sd": t.sd_s,
                "gait": t.gait_s,
                "combined": t.combined_s,
                "sd_first": t.sd_first_s,
                "gait_first": t.gait_first_s,
                "combined_first": t.combined_first_s,
                "overhead": t.overhead_s,
            }
            for m, t in per_model.items()
        },
        "run_s": per_run,
        "core_hours": core_s / 3600,
        "cores": cores,
        "wall_hours": core_s / 3600 / cores,
    }
