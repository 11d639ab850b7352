"""Base-model calibration (paper Fig. 2, done once, shipped, regenerable with `equigait calibrate`).

1. s-d base range: a wide geometric sweep of uniform (k, b) multiplier doubles of the adult's
   default gains, playing the seed walk (or `seed_walk`, the CLI's `--sweep-gait`: the range is
   where the adult walks with that gait); the adult "can move" with a double when it neither falls
   nor diverges. The base range is the largest rectangle of grid doubles that all move and that
   holds the sweep's best double (the default walk's gains) -- never the hull of a patchy set,
   inside which the adult may fall, nor a block beside the best double. The wide box's top k
   keeps every joint's omega*dt <= 1 at 2 ms (omega = sqrt(k / I), I the joint-space inertia plus armature at the stand pose): about 3.1x the
   default gains at every age (physics/stability.py). Calibration fails loudly if the sweep's best
   double sits on the wide box's edge: the box would then be cutting off the optimum.
2. Base-model gait: GE gait optimisation of the seed walk on the adult, with the sweep's most
   stable double, in `rounds` successive GE runs (Table 1 each); every round's grammar is written
   around the best gait so far, so the gait may move further than one +-25 % box. Each round's
   answer is chosen by the final selection of an optimise run (`selection.select_robust`: walks
   the validation cycles under the harder conditions and at the finer timesteps). `rounds` 0:
   no GE, the base gait is the start gait as given (a sweep-only calibration: the range and the
   most stable double for a gait changed by hand, which must walk at that double).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from equigait.errors import InputError
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig
from equigait.fitness import gait_fitness as gait_scores  # calibrate() has a gait_fitness argument
from equigait.gait import Gait
from equigait.gait.io import save_gait
from equigait.gait.seed import seed_gait
from equigait.ge import GEParams
from equigait.ge.executors import Executor
from equigait.io import write_json
from equigait.jobs import exclusive_dir
from equigait.optimise.calibration_data import BaseRange
from equigait.optimise.config import (
    ADULT_AGE_DAYS,
    SELECTION_CANDIDATES,
    TIMESTEP_S,
    VALIDATION_CYCLES,
    OptimiseConfig,
)
from equigait.optimise.evaluate import Candidate
from equigait.optimise.phenotype import gait_of, parse_phenotype
from equigait.optimise.pipeline import Pipeline
from equigait.optimise.search import Progress
from equigait.physics.sim_config import DEFAULT_CONE

WIDE_RANGE = BaseRange(k_multiplier=(0.25, 3.0), b_multiplier=(0.25, 4.0))


def largest_rectangle(
    ok: np.ndarray, *, min_side: int = 1, containing: tuple[int, int] | None = None
) -> tuple[slice, slice] | None:
    """Index ranges of the largest-area all-True rectangle of a small 2-D grid with at least
    `min_side` rows and columns (ties: first found); None if there is none. The calibration asks
    for 2: a 1 x 4 line found first must not hide a 2 x 2 block of the same area. `containing`
    (row, column): only rectangles that hold that cell count."""
    best: tuple[int, tuple[slice, slice]] | None = None
    n, m = ok.shape
    for i0 in range(n):
        for i1 in range(i0 + min_side, n + 1):
            rows = np.asarray(ok[i0:i1].all(axis=0))
            j = 0
            while j < m:
                if not rows[j]:
                    j += 1
                    continue
                j1 = j
                while j1 < m and rows[j1]:
                    j1 += 1
                area = (i1 - i0) * (j1 - j)
                holds = containing is None or (i0 <= containing[0] < i1 and j <= containing[1] < j1)
                if j1 - j >= min_side and holds and (best is None or area > best[0]):
                    best = (area, (slice(i0, i1), slice(j, j1)))
                j = j1
    return None if best is None else best[1]


@dataclass(frozen=True)
class Calibration:
    base_range: BaseRange
    base_gait: Gait
    best_fitness: float
    sd_multipliers: tuple[float, float]
    cone: str = DEFAULT_CONE  # the friction cone it was made on (a search must use the same)
    rounds: int = 3  # GE rounds; 0: the base gait is the start gait, unchanged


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
    seed_walk: Gait | None = None,
    start_gait: Gait | None = None,
    timestep: float = TIMESTEP_S,
    cone: str = DEFAULT_CONE,
    validation_cycles: float = VALIDATION_CYCLES,
    selection_candidates: int = SELECTION_CANDIDATES,
    selection_walk_checks: bool = True,
    selection_start_same_walk: bool = True,
    gait_fitness: GaitFitnessConfig | None = None,
    sd_fitness: SDFitnessConfig | None = None,
    score_frictions: tuple[float, ...] = (),
    score_start_ramps: tuple[float, ...] = (),
) -> Calibration:
    """`seed_walk`: the gait the sweep plays and, unless `start_gait` is given, the first GE round
    starts from (default: the reconstructed walk seed, `gait.seed.seed_gait()`); `start_gait`: the
    first round's centre instead, e.g. an earlier calibration's base gait to go on from;
    `timestep`, `cone`: of every simulation of the calibration (OptimiseConfig's);
    `validation_cycles`, `selection_candidates`, `selection_walk_checks`, `selection_start_same_walk`:
    of each round's final selection; `gait_fitness`, `sd_fitness`: the GE rounds' and the s-d
    sweep's fitness (default: every run's); `score_frictions`: floors every GE round scores each candidate on, the worst
    counting (OptimiseConfig.score_frictions; the sweep plays the nominal floor);
    `score_start_ramps`: likewise the starts from standing (OptimiseConfig.score_start_ramps)."""
    if rounds < 0:
        raise InputError(f"must be >= 0, got {rounds}", source="calibrate.rounds")
    cfg = OptimiseConfig(
        age_days=ADULT_AGE_DAYS,
        params=params,
        approach="sequential",
        seed=seed,
        cycles=cycles,
        sweep_k_steps=11,
        sweep_b_steps=4,
        sweep_extend_steps=0,  # the wide box: a best on its edge fails the calibration loudly (above)
        timestep=timestep,
        cone=cone,
        validation_cycles=validation_cycles,
        selection_candidates=selection_candidates,
        selection_walk_checks=selection_walk_checks,
        selection_start_same_walk=selection_start_same_walk,
        gait_fitness=gait_fitness or GaitFitnessConfig(),
        sd_fitness=sd_fitness or SDFitnessConfig(),
        score_frictions=tuple(float(mu) for mu in score_frictions),
        score_start_ramps=tuple(float(r) for r in score_start_ramps),
    )
    with exclusive_dir(Path(out_dir), "equigait calibrate"):
        walk = seed_gait() if seed_walk is None else seed_walk
        start = walk if start_gait is None else start_gait
        return _calibrate(
            out_dir, cfg, params, rounds, seed, cycles, executor, nthread, progress, walk, start
        )


def _calibrate(
    out_dir: Path,
    cfg: OptimiseConfig,
    params: GEParams,
    rounds: int,
    seed: int,
    cycles: float,
    executor: Executor | None,
    nthread: int,
    progress: Callable[[Progress], None] | None,
    seed_walk: Gait,
    start_gait: Gait,
) -> Calibration:
    pipe = Pipeline(
        cfg,
        out_dir,
        executor=executor,
        nthread=nthread,
        progress=progress,
        base_gait=seed_walk,
        base_range=WIDE_RANGE,
        # the first round's start too: a rerun with another --start-gait is another calibration
        calibration_start=start_gait,
    )
    sw = pipe.run_sweep(geometric=True, name="range_sweep.json")
    moving = ~np.array(sw.fallen)
    if not moving.any():
        raise InputError(
            "the adult falls with every s-d double of the wide range; check the model", source=str(out_dir)
        )
    km, bm = np.array(sw.k_multipliers), np.array(sw.b_multipliers)
    # The range must hold the sweep's best double: it is the calibration's sd_multipliers (the
    # default walk's gains, the rounds' gains), and a range beside it sends every run's sweep to
    # the range's edge nearest it (measured: a calibration whose largest block lay at b x1.59-4
    # while its best double was b x0.63; both its must-show runs' sweeps ended on b x1.59).
    at = (int(np.argmin(np.abs(km - sw.best[0]))), int(np.argmin(np.abs(bm - sw.best[1]))))
    rect = largest_rectangle(moving, min_side=2, containing=at)
    if rect is None:
        raise InputError(
            f"the sweep's best s-d double (k x{sw.best[0]:.3g}, b x{sw.best[1]:.3g}) is on no 2 x 2 block of "
            "doubles where the adult moves; the base range would be a line or would leave it out",
            source=str(out_dir),
        )
    rk, rb = rect
    base_range = BaseRange(
        (float(km[rk.start]), float(km[rk.stop - 1])), (float(bm[rb.start]), float(bm[rb.stop - 1]))
    )
    if sw.on_edge:
        raise InputError(
            f"the sweep's best s-d double (k x{sw.best[0]:.3g}, b x{sw.best[1]:.3g}) sits on the wide box's "
            "edge: the box cuts off the optimum",
            source=str(out_dir),
        )
    gait, k, b = start_gait, np.array(sw.k), np.array(sw.b)
    best_key: tuple[float, ...] = (np.inf,)
    best, best_gait = np.inf, gait
    chosen: list[dict[str, Any]] = []
    if rounds == 0:
        best = _start_gait_fitness(pipe, cfg, start_gait, k, b, out_dir)
    for r in range(rounds):
        name = f"gait_{r + 1}"
        o = pipe.run_phase(r, name, "gait", params.generations, best_gait, k, b)
        # Each round's answer is its final selection's, as an optimise run's is: the best of the
        # round's near-best gaits that walks the validation cycles under the harder conditions and
        # at the finer timestep. Its own best alone was tuned to the search's few cycles at one
        # timestep (a 1 ms round's best fell within 20 cycles at 0.5 ms and at 2 ms).
        o = pipe.select(r, o, best_gait, k, b)
        doc = pipe.dir.selection(r, name)
        assert doc is not None  # select() wrote it
        cand = doc["candidates"][doc["chosen_rank"]] if doc["candidates"] else None
        walks = bool(cand and cand["walks_validation"])
        passed = sum(bool(x) for x in cand["conditions_passed"]) if cand else 0
        chosen.append(
            {"round": r + 1, "fitness": o.best_fitness, "walks": walks, "conditions_passed": passed}
        )
        # A round starts from a random population around the best so far and may end worse than
        # it: the next round is centred on the best of all rounds (walks, then most conditions
        # passed, then fitness).
        key = (0.0 if walks else 1.0, -float(passed), o.best_fitness)
        if key < best_key:
            best_key, best = key, o.best_fitness
            best_gait = gait_of(
                parse_phenotype(o.best_phenotype), limb_phases=gait.limb_phases, fallback=best_gait
            )
    gait = replace(best_gait, name="base_gait")
    result = Calibration(
        base_range, gait, float(best), (float(sw.best[0]), float(sw.best[1])), cone=cfg.cone, rounds=rounds
    )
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
            "round_selections": chosen,
            "cycles": cycles,
            "seed": seed,
            "cone": cfg.cone,
        },
    )
    return result


def _start_gait_fitness(
    pipe: Pipeline, cfg: OptimiseConfig, gait: Gait, k: np.ndarray, b: np.ndarray, out_dir: Path
) -> float:
    """A sweep-only calibration's base gait fitness: the start gait's gait fitness at the sweep's
    best double (as `result.json`'s base_gait_fitness is measured); it must walk there."""
    ev = pipe.evaluator("gait", gait, k, b)
    m = ev.simulate([Candidate(gait, k, b)]).metrics
    if bool(m.fallen[0] or m.diverged[0]):
        raise InputError(
            "--rounds 0 keeps the start gait as the base gait, but it falls at the sweep's best s-d double; "
            "give it as --sweep-gait too, or calibrate with rounds",
            source=str(out_dir),
        )
    return float(gait_scores(m, cfg.gait_fitness, cycles=ev.measured_cycles)[0])


def base_range_toml(c: Calibration, *, command: str) -> str:
    lo_k, hi_k = c.base_range.k_multiplier
    lo_b, hi_b = c.base_range.b_multiplier
    return "\n".join(
        [
            "# s-d base range of the adult base model (paper Fig. 2): uniform multipliers of a horse's own",
            "# mass-scaled default gains (equigait.physics.model.default_gains, k = c m g h) within which the",
            "# adult moves (neither falls nor diverges) playing the seed walk (or the command's --sweep-gait):",
            "# the largest rectangle of grid doubles that all move and hold the most stable double below.",
            "# [DERIVED] by simulation, not measured.",
            f"# Regenerate with: {command}",
            "[base_range]",
            f"k_multiplier = [{lo_k!r}, {hi_k!r}]",
            f"b_multiplier = [{lo_b!r}, {hi_b!r}]",
            "",
            "[calibration]",
            f"sd_multipliers = [{c.sd_multipliers[0]!r}, {c.sd_multipliers[1]!r}]  # the most stable double",
            f"base_gait_fitness = {c.best_fitness!r}",
            f'cone = "{c.cone}"  # the friction cone it was made on; a search must use the same',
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
            if c.rounds
            else f"Base-model gait: the calibration's --start-gait, unchanged (a sweep-only calibration). Made with: {command}"
        ),
    )
    return rng_path, gait_path
