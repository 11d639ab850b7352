"""The outputs of a finished run: best_gait.toml, best_sd.toml, best_phenotype.txt, result.json,
stats.csv and fitness.png.

Accounting (`result.json`): `evaluations` counts every simulation the run made, by kind in
`evaluations_by_kind`: the s-d sweep's grid, the searches' fitness calls (their start points
included), the final selection's validation runs, and this report's own runs (the best, the base
gait and the walk seed over the search cycles, the best over the validation cycles). The same
kinds are counted for every optimiser. `wall_s` sums the sweep, every search generation and the
selection over every segment of a resumed run (`wall_s_by_kind`), plus the report's own runs.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from equigait.anatomy import HorseSpec
from equigait.anatomy.names import gait_channels
from equigait.fitness import gait_fitness, predict, sd_fitness
from equigait.gait import Gait
from equigait.gait.io import save_gait
from equigait.io import atomic_write_text, jsonable, read_json, write_json
from equigait.optimise.config import OptimiseConfig
from equigait.optimise.evaluate import Candidate, PhenotypeFitness
from equigait.optimise.phenotype import format_gait, format_sd
from equigait.optimise.rundir import PhaseOutcome, RunDir
from equigait.optimise.space import channel_gains_to_joints, gait_space
from equigait.optimise.sweep import SweepResult
from equigait.optimise.transfer import StartPoint
from equigait.physics.sd_io import save_sd

REPORT_SIMULATIONS = 4  # best, base gait, walk seed (search cycles) + best (validation cycles)

# result.json keys under their former names: run folders written before a rename still hold the
# old key, and a reader must not tell such a run apart (`result_field`). `seed_gait_fitness` was
# the walk seed's fitness, a name easily misread as the search's start (the base gait).
RENAMED_RESULT_KEYS = {"walk_seed_fitness": "seed_gait_fitness"}


def result_field(result: Mapping[str, Any], key: str) -> Any:
    """`result[key]` from a result.json of any version: the current key, else its former name
    (`RENAMED_RESULT_KEYS`); KeyError naming the current key if neither is there."""
    if key in result:
        return result[key]
    old = RENAMED_RESULT_KEYS.get(key)
    if old is not None and old in result:
        return result[old]
    raise KeyError(key)


@dataclass(frozen=True)
class Answer:
    """What the run found: the gait and per-channel s-d that the outputs describe."""

    gait: Gait
    k: np.ndarray
    b: np.ndarray


def write_best(run: RunDir, cfg: OptimiseConfig, start: StartPoint, answer: Answer) -> None:
    kp, kv = channel_gains_to_joints(answer.k, answer.b)
    gait = replace(answer.gait, name="best_gait")
    save_gait(
        gait,
        run.file("best_gait.toml"),
        header=f"Best gait for a {cfg.age_days:g}-day horse (equigait optimise)",
    )
    save_sd(run.file("best_sd.toml"), kp, kv, name="best_sd", age_days=float(cfg.age_days))
    text = (
        format_sd(answer.k, answer.b, gait_channels()) + "\n" + format_gait(gait, gait_space(start.base_gait))
    )
    atomic_write_text(run.file("best_phenotype.txt"), text + "\n")


def write_result(
    run: RunDir,
    cfg: OptimiseConfig,
    spec: HorseSpec,
    start: StartPoint,
    sw: SweepResult,
    outcomes: Sequence[PhaseOutcome],
    answer: Answer,
    *,
    opt: PhenotypeFitness,
    val: PhenotypeFitness,
) -> dict[str, Any]:
    t0 = time.perf_counter()
    write_best(run, cfg, start, answer)
    swept_k, swept_b = np.array(sw.k), np.array(sw.b)
    cands = [
        Candidate(replace(answer.gait, name="best_gait"), answer.k, answer.b),
        Candidate(start.base_gait, swept_k, swept_b),
        Candidate(start.walk_seed, swept_k, swept_b),
    ]
    m = opt.simulate(cands).metrics
    mv = val.simulate(cands[:1]).metrics
    g = gait_fitness(m, cfg.gait_fitness, cycles=opt.measured_cycles)
    s = sd_fitness(m, cfg.sd_fitness)
    selection = run.selection(len(outcomes) - 1, outcomes[-1].name)
    summary = None if selection is None else {k: v for k, v in selection.items() if k != "outcome"}
    timing = read_json(run.file("timing.json")) if run.file("timing.json").exists() else {}
    by_kind = {
        "sweep": len(sw.k_multipliers) * len(sw.b_multipliers),
        "search": int(sum(o.evaluations for o in outcomes)),
        "selection": int(summary["evaluations"]) if summary else 0,
        "report": REPORT_SIMULATIONS,
    }
    wall = {
        "sweep": float(timing.get("sweep_s", 0.0)),
        "search": float(sum(o.wall_s for o in outcomes)),
        "selection": float(summary["wall_s"]) if summary else 0.0,
    }
    result = {
        "age_days": cfg.age_days,
        "approach": cfg.approach,
        "optimiser": cfg.optimiser,
        "backend": cfg.backend,
        "timestep": cfg.timestep,
        "cone": cfg.cone,
        "seed": cfg.seed,
        "mass_kg": spec.mass_kg,
        "hip_height_m": spec.hip_height_m,
        "froude_target": asdict(predict(spec.hip_height_m, cfg.gait_fitness.froude)),
        "sweep_best_multipliers": list(sw.best),
        "sweep_on_edge": sw.on_edge,
        "best_fitness": outcomes[-1].best_fitness,
        "gait_fitness": float(g[0]),
        "sd_fitness": float(s[0]),
        "combined_fitness": float(g[0] + s[0]),
        "base_gait_fitness": float(g[1]),
        "walk_seed_fitness": float(g[2]),
        "metrics": m.candidate(0),
        "validation_cycles": cfg.validation_cycles,
        "validation": mv.candidate(0),
        "phases": [asdict(o) for o in outcomes],
        "selection": summary,
        "evaluations": int(sum(by_kind.values())),
        "evaluations_by_kind": by_kind,
        "cache_hits": int(sum(o.cache_hits for o in outcomes)),
        "wall_s": float(sum(wall.values())) + time.perf_counter() - t0,
        "wall_s_by_kind": wall,
    }
    write_json(run.file("result.json"), result)
    rows = run.write_stats(outcomes)
    from equigait.optimise.plots import fitness_plot  # matplotlib only when a run finishes

    fitness_plot(rows, run.file("fitness.png"), title=f"{cfg.approach} ({cfg.optimiser}), {cfg.age_days:g} d")
    # what result.json holds (non-finite numbers as None: a stance-less hoof's slip is NaN), so a
    # caller sees the same document a later reader does
    return jsonable(result)


def without_wall_times(result: Any) -> Any:
    """A result.json document without its wall times (`wall_s`, `wall_s_by_kind`, at any depth):
    what two runs of one configuration must share bit for bit, whatever machine or executor."""
    if isinstance(result, dict):
        return {k: without_wall_times(v) for k, v in result.items() if not k.startswith("wall_s")}
    if isinstance(result, list):
        return [without_wall_times(v) for v in result]
    return result
