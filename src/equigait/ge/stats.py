"""Per-generation statistics (GEVA's columns plus cache/evaluation counts) and their CSV file."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from equigait.ge.mapper import MapResult

INVALID_FITNESS = 1e8  # GEVA BasicFitness.DEFAULT_FITNESS: the worst value under minimisation


@dataclass(frozen=True)
class GenerationStats:
    generation: int
    best: float  # best fitness in the population (nan if no valid individual)
    mean: float  # over valid individuals only, like GEVA
    std: float  # population standard deviation over valid individuals
    invalids: int
    unique_phenotypes: int  # distinct phenotypes among valid individuals
    mean_used_codons: float  # over valid individuals
    mean_genome_length: float  # over all individuals
    mean_depth: float  # derivation-tree depth, over valid individuals
    evaluations: int  # fitness-function calls made this generation (one per phenotype)
    total_evaluations: int
    cache_hits: int  # valid offspring that needed no call: cached or duplicated phenotypes
    wall_s: float  # wall time of this generation, evaluation included

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)


STATS_COLUMNS = tuple(f.name for f in fields(GenerationStats))


def _mean(x: np.ndarray) -> float:
    return float(x.mean()) if x.size else math.nan


def population_stats(
    generation: int,
    fitness: np.ndarray,
    maps: Sequence[MapResult],
    genome_lengths: Sequence[int],
    evaluations: int,
    total_evaluations: int,
    cache_hits: int,
    wall_s: float,
) -> GenerationStats:
    valid = np.array([m.valid for m in maps], dtype=bool)
    fv = fitness[valid]
    return GenerationStats(
        generation=generation,
        best=float(fv.min()) if fv.size else math.nan,
        mean=_mean(fv),
        std=float(fv.std()) if fv.size else math.nan,
        invalids=int((~valid).sum()),
        unique_phenotypes=len({m.phenotype for m in maps if m.valid}),
        mean_used_codons=_mean(np.array([m.used_codons for m in maps if m.valid], dtype=float)),
        mean_genome_length=_mean(np.asarray(genome_lengths, dtype=float)),
        mean_depth=_mean(np.array([m.depth for m in maps if m.valid], dtype=float)),
        evaluations=evaluations,
        total_evaluations=total_evaluations,
        cache_hits=cache_hits,
        wall_s=wall_s,
    )


def write_stats_csv(path: Path, rows: Sequence[GenerationStats]) -> None:
    """(Re)write the whole file: header plus `rows`."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(STATS_COLUMNS)
        for r in rows:
            w.writerow([repr(v) if isinstance(v, float) else v for v in asdict(r).values()])


def append_stats_csv(path: Path, row: GenerationStats) -> None:
    """Append one row and flush, so a killed run keeps every finished generation."""
    new = not path.exists()
    with path.open("a", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        if new:
            w.writerow(STATS_COLUMNS)
        w.writerow([repr(v) if isinstance(v, float) else v for v in asdict(row).values()])
        fh.flush()


def read_stats_csv(path: Path) -> list[dict[str, float]]:
    with path.open(newline="", encoding="utf-8") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]
