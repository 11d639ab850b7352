"""The CMA-ES baseline (pycma) on the continuous box of a search space, at GE's evaluation budget.

Budget: population_size candidates for generations + 1 generations, as GE evaluates generation 0
and then `generations` more. Resume without pickle: every generation's fitness values are logged
as JSON; a resumed run re-creates the seeded strategy and replays ask/tell from the log (ask is
deterministic given the seed and the told values), checking each replayed point against the log's
fingerprint, then carries on simulating.

Start point: `start` (the grammar's centre as a phenotype, the point GE seeds its generation 0
with) is evaluated with generation 0's candidates, in the same batch; it counts as an evaluation
and can be the best, but is not told to the strategy (whose mean starts at the box centre anyway).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cma
import numpy as np

from equigait.errors import EquigaitError
from equigait.ge import GenerationStats
from equigait.ge.stats import write_stats_csv
from equigait.io import atomic_write_text
from equigait.optimise.encoding import Box

LOG_NAME = "cmaes_log.json"
STATS_NAME = "stats.csv"
INITIAL_SIGMA = 0.25  # of the unit box: a quarter of each grammar range


@dataclass(frozen=True)
class CMAESResult:
    best_phenotype: str
    best_fitness: float
    generations: int
    total_evaluations: int
    stats: tuple[GenerationStats, ...]


def _fingerprint(x: Sequence[np.ndarray]) -> str:
    return hashlib.sha256(np.ascontiguousarray(np.asarray(x, dtype=np.float64)).tobytes()).hexdigest()[:16]


def run_cmaes(
    box: Box,
    fitness: Callable[[Sequence[str]], Sequence[float]],
    *,
    population: int,
    generations: int,
    seed: int,
    out_dir: Path,
    evaluate: Callable[[Callable[[Sequence[str]], Sequence[float]], Sequence[str]], list[float]]
    | None = None,
    on_generation: Callable[[GenerationStats], None] | None = None,
    start: str | None = None,
) -> CMAESResult:
    out_dir.mkdir(parents=True, exist_ok=True)
    log_path = out_dir / LOG_NAME
    log: list[dict[str, object]] = (
        json.loads(log_path.read_text())["generations"] if log_path.exists() else []
    )
    # pycma treats seed 0 as "random": shift by one so every seed is reproducible.
    es = cma.CMAEvolutionStrategy(
        box.centre().tolist(),
        INITIAL_SIGMA,
        {"popsize": population, "seed": seed + 1, "bounds": [0.0, 1.0], "verbose": -9, "CMA_diagonal": False},
    )
    run = evaluate or (lambda f, p: list(f(p)))
    stats: list[GenerationStats] = []
    best: tuple[float, str] = (math.inf, "")
    total = 0
    for gen in range(generations + 1):
        t0 = time.perf_counter()
        xs = es.ask()
        phen = [box.decode(x) for x in xs]
        extra = [start] if gen == 0 and start is not None else []
        if gen < len(log):
            entry = log[gen]
            if entry["fingerprint"] != _fingerprint(xs):
                raise EquigaitError(
                    f"{log_path}: generation {gen} does not replay; the log belongs to another run"
                )
            logged = entry["fitness"]
            assert isinstance(logged, list)
            values = [float(v) for v in logged]
            wall = float(entry["wall_s"])  # type: ignore[arg-type]
            extra_values = [float(v) for v in entry.get("start_fitness", [])]  # type: ignore[attr-defined]
            if len(extra_values) != len(extra):
                raise EquigaitError(f"{log_path}: generation {gen} was run with another start point")
        else:
            scored = [v if math.isfinite(v) else 1e8 for v in (float(v) for v in run(fitness, extra + phen))]
            extra_values, values = scored[: len(extra)], scored[len(extra) :]
            wall = time.perf_counter() - t0
            log.append(
                {
                    "fingerprint": _fingerprint(xs),
                    "fitness": values,
                    "start_fitness": extra_values,
                    "wall_s": wall,
                }
            )
            atomic_write_text(
                log_path, json.dumps({"seed": seed, "population": population, "generations": log})
            )
        es.tell(xs, values)
        total += len(values) + len(extra_values)
        arr = np.asarray(extra_values + values)
        named = extra + phen
        i = int(np.argmin(arr))
        if arr[i] < best[0]:
            best = (float(arr[i]), named[i])
        row = GenerationStats(
            generation=gen,
            best=float(arr.min()),
            mean=float(arr.mean()),
            std=float(arr.std()),
            invalids=0,
            unique_phenotypes=len(set(named)),
            mean_used_codons=math.nan,
            mean_genome_length=float(box.dimension),
            mean_depth=math.nan,
            evaluations=len(arr),
            total_evaluations=total,
            cache_hits=0,
            wall_s=wall,
        )
        stats.append(row)
        # rebuilt from the log on resume, so a plain rewrite is enough
        write_stats_csv(out_dir / STATS_NAME, stats)
        if on_generation is not None:
            on_generation(row)
    return CMAESResult(best[1], best[0], generations, total, tuple(stats))
