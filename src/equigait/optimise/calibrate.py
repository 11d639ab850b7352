"""Base-model calibration (paper Fig. 2, done once, shipped, regenerable with `equigait calibrate`).

1. s-d base range: a wide geometric sweep of uniform (k, b) multiplier doubles of the adult's
   default gains, playing the seed walk; the adult "can move" with a double when it neither falls
   nor diverges. The base range is the span of the doubles it can move with.
2. Base-model gait: GE gait optimisation of the seed walk on the adult, with the sweep's most
   stable double, in `rounds` successive GE runs (Table 1 each); every round's grammar is written
   around the best gait so far, so the gait may move further than one +-25 % box.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from equigait.errors import InputError
from equigait.gait import Gait
from equigait.gait.io import save_gait
from equigait.gait.seed import seed_gait
from equigait.ge import GEParams
from equigait.ge.executors import Executor
from equigait.optimise.calibration_data import BaseRange
from equigait.optimise.phenotype import gait_of, parse_phenotype
from equigait.optimise.pipeline import ADULT_AGE_DAYS, OptimiseConfig, Pipeline, Progress, write_json

WIDE_RANGE = BaseRange(k_multiplier=(0.25, 8.0), b_multiplier=(0.5, 4.0))


@dataclass(frozen=True)
class Calibration:
    base_range: BaseRange
    base_gait: Gait
    best_fitness: float
    sd_multipliers: tuple[float, float]


def calibrate(
    out_dir: Path,
    params: GEParams,
    *,
    rounds: int = 3,
    seed: int = 1,
    cycles: float = 6.0,
    executor: Executor | None = None,
    nthread: int = 0,
    progress: Callable[[Progress], None] | None = None,
) -> Calibration:
    if rounds < 1:
        raise InputError(f"must be >= 1, got {rounds}", source="calibrate.rounds")
    cfg = OptimiseConfig(
        age_days=ADULT_AGE_DAYS,
        params=params,
        approach="sequential",
        seed=seed,
        cycles=cycles,
        sweep_k_steps=11,
        sweep_b_steps=4,
    )
    pipe = Pipeline(
        cfg,
        out_dir,
        executor=executor,
        nthread=nthread,
        progress=progress,
        base_gait=seed_gait(),
        base_range=WIDE_RANGE,
    )
    sw = pipe.run_sweep(geometric=True, name="range_sweep.json")
    moving = ~np.array(sw.fallen)
    if not moving.any():
        raise InputError(
            "the adult falls with every s-d double of the wide range; check the model", source=str(out_dir)
        )
    ki, bi = np.nonzero(moving)
    km, bm = np.array(sw.k_multipliers), np.array(sw.b_multipliers)
    base_range = BaseRange(
        (float(km[ki].min()), float(km[ki].max())), (float(bm[bi].min()), float(bm[bi].max()))
    )
    if (
        base_range.k_multiplier[0] == base_range.k_multiplier[1]
        or base_range.b_multiplier[0] == base_range.b_multiplier[1]
    ):
        # A single moving double: widen to its neighbours so the sweep of a generated model has a range.
        base_range = BaseRange(
            (float(km[max(ki.min() - 1, 0)]), float(km[min(ki.max() + 1, len(km) - 1)])),
            (float(bm[max(bi.min() - 1, 0)]), float(bm[min(bi.max() + 1, len(bm) - 1)])),
        )
    gait, k, b = seed_gait(), np.array(sw.k), np.array(sw.b)
    best, best_gait = np.inf, gait
    for r in range(rounds):
        o = pipe.run_phase(r, f"gait_{r + 1}", "gait", params.generations, best_gait, k, b)
        # A round starts from a random population around the best so far and may end worse than
        # it: the next round is centred on the best of all rounds.
        if o.best_fitness < best:
            best = o.best_fitness
            best_gait = gait_of(
                parse_phenotype(o.best_phenotype), limb_phases=gait.limb_phases, fallback=best_gait
            )
    gait = replace(best_gait, name="base_gait")
    result = Calibration(base_range, gait, float(best), (float(sw.best[0]), float(sw.best[1])))
    write_json(
        out_dir / "calibration.json",
        {
            "base_range": {
                "k_multiplier": list(base_range.k_multiplier),
                "b_multiplier": list(base_range.b_multiplier),
            },
            "sd_multipliers": list(result.sd_multipliers),
            "best_fitness": result.best_fitness,
            "rounds": rounds,
            "cycles": cycles,
            "seed": seed,
        },
    )
    return result


def base_range_toml(c: Calibration, *, command: str) -> str:
    lo_k, hi_k = c.base_range.k_multiplier
    lo_b, hi_b = c.base_range.b_multiplier
    return "\n".join(
        [
            "# s-d base range of the adult base model (paper Fig. 2): uniform multipliers of the adult's",
            "# mass-based default gains (equigait.physics.model.default_gains) within which the adult moves",
            "# (neither falls nor diverges) playing the seed walk. [DERIVED] by simulation, not measured.",
            f"# Regenerate with: {command}",
            "[base_range]",
            f"k_multiplier = [{lo_k!r}, {hi_k!r}]",
            f"b_multiplier = [{lo_b!r}, {hi_b!r}]",
            "",
            "[calibration]",
            f"sd_multipliers = [{c.sd_multipliers[0]!r}, {c.sd_multipliers[1]!r}]  # the most stable double",
            f"base_gait_fitness = {c.best_fitness!r}",
            "",
        ]
    )


def write_calibration(c: Calibration, data_dir: Path, *, command: str) -> tuple[Path, Path]:
    data_dir.mkdir(parents=True, exist_ok=True)
    rng_path = data_dir / "sd_base_range.toml"
    gait_path = data_dir / "base_gait.toml"
    rng_path.write_text(base_range_toml(c, command=command), encoding="utf-8")
    save_gait(
        c.base_gait,
        gait_path,
        header=(
            "Base-model gait: the seed walk (walk_seed.toml, a RECONSTRUCTION from published values) "
            f"optimised by GE for the adult base model [DERIVED by simulation]. Regenerate with: {command}"
        ),
    )
    return rng_path, gait_path
