"""One search interface that GE and CMA-ES (and any later optimiser) implement.

A `SearchProblem` is what every optimiser gets: a grammar (GE) and the continuous box over the
same space (CMA-ES), the start point (the grammar's centre: base gait, swept s-d values) as a
phenotype and as GE's genome of it, the batch fitness, the budget and the seed, and its folder. A
search returns a `SearchResult`: its best, its per-generation statistics, and an explicit
`Archive` of every (phenotype, fitness) it evaluated, which the final selection reads.

The statistics schema is GE's `GenerationStats` (the stats.csv columns), shared on purpose rather
than a separate neutral type: the optimiser-neutral columns (generation, best, mean, std,
unique_phenotypes, evaluations, total_evaluations, wall_s) mean the same for every optimiser, so
one stats.csv reader, the experiments' all_generations.csv and the figures serve GE and CMA-ES
alike. CMA-ES (`cmaes_search.run_cmaes`) fills the GE-only columns with what they are for it:
mean_used_codons and mean_depth NaN (it has no codons or derivation trees), invalids and
cache_hits 0 (every vector decodes to a phenotype; it keeps no fitness cache), and
mean_genome_length the box's dimension (the length of its vectors).

Equal terms: both optimisers evaluate the start point in generation 0 (GE as a seed individual,
CMA-ES as an extra candidate beside its first population); both report the best ever evaluated;
both archives go through the same final selection; every simulation is counted.

The archive is written by `ArchiveRecorder`, which wraps the executor: each evaluated batch is
appended to `archive.jsonl` (and flushed) before the optimiser sees the values, so it is never
behind the optimiser's own checkpoint; a batch redone after a kill holds the same values (the
fitness is a pure function of the phenotype), and the first value of a phenotype is kept.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from equigait.errors import InputError
from equigait.ge import GenerationStats, GEParams, dialect_for, open_run, parse_grammar
from equigait.ge.executors import Executor, make_executor
from equigait.ge.mapper import Consumption
from equigait.ge.stats import INVALID_FITNESS
from equigait.jobs import JOB_EXECUTORS
from equigait.optimise.cmaes_search import run_cmaes
from equigait.optimise.encoding import Box

FitnessFn = Callable[[Sequence[str]], Sequence[float]]
ARCHIVE_NAME = "archive.jsonl"


@dataclass(frozen=True)
class Progress:
    phase: str
    phase_index: int
    phases: int
    generation: int
    generations: int
    best: float
    mean: float
    evaluations_per_s: float


@dataclass(frozen=True)
class Archive:
    """Every distinct phenotype a search evaluated, with its fitness (first evaluation order)."""

    entries: tuple[tuple[str, float], ...]

    def best(self, n: int) -> list[tuple[str, float]]:
        """The `n` best, by (fitness, phenotype): independent of evaluation order."""
        return sorted(self.entries, key=lambda kv: (kv[1], kv[0]))[:n]

    def __len__(self) -> int:
        return len(self.entries)


@dataclass(frozen=True)
class SearchProblem:
    mode: str  # "sd", "gait", "combined"
    grammar_text: str
    grammar_source: str
    box: Box
    start_phenotype: str | None  # the grammar's centre; None: no start point (edited grammar, or off)
    start_genome: tuple[int, ...] | None  # the same point as GE codons
    fitness: FitnessFn
    params: GEParams  # population_size, generations (and GE's own settings)
    seed: int
    out_dir: Path


@dataclass(frozen=True)
class SearchResult:
    best_phenotype: str
    best_fitness: float
    evaluations: int  # fitness calls (simulations), the start point included
    cache_hits: int  # candidates that needed no simulation (GE's fitness cache, duplicates)
    stats: tuple[GenerationStats, ...]
    archive: Archive

    @property
    def wall_s(self) -> float:
        """Wall time of every generation, summed over every segment of a resumed search."""
        return float(sum(s.wall_s for s in self.stats))


class Search(Protocol):
    name: str

    def run(
        self,
        problem: SearchProblem,
        *,
        executor: Executor | None,
        on_generation: Callable[[GenerationStats], None],
    ) -> SearchResult: ...


class ArchiveRecorder:
    """An executor that scores through `inner` (this process when None) and records every batch."""

    def __init__(self, path: Path, inner: Executor | None) -> None:
        self.path = path
        self.inner = inner
        self._entries: dict[str, float] = {}
        if path.exists():
            lines = path.read_text(encoding="utf-8").splitlines()
            for i, line in enumerate(lines):
                try:
                    batch = json.loads(line)
                except json.JSONDecodeError:
                    if i == len(lines) - 1:
                        break  # the batch a kill cut short: it is evaluated again
                    raise InputError(f"line {i + 1} is damaged", source=str(path)) from None
                self._add(batch["phenotypes"], batch["fitness"])

    def _add(self, phenotypes: Sequence[str], values: Sequence[float]) -> None:
        for p, v in zip(phenotypes, values, strict=True):
            self._entries.setdefault(p, float(v))

    def evaluate(self, fitness: FitnessFn, phenotypes: Sequence[str]) -> list[float]:
        batch = list(phenotypes)
        if self.inner is not None:
            values = self.inner.evaluate(fitness, batch)
        else:
            values = [float(v) for v in fitness(batch)]
        clean = [v if math.isfinite(v) else INVALID_FITNESS for v in values]
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps({"phenotypes": batch, "fitness": clean}) + "\n")
            fh.flush()
        self._add(batch, clean)
        return values

    def archive(self) -> Archive:
        return Archive(tuple(self._entries.items()))

    def close(self) -> None:
        """The inner executor belongs to the caller, who closes it."""


def load_archive(folder: Path) -> Archive:
    """The archive a search left in `folder` (empty if it evaluated nothing)."""
    return ArchiveRecorder(folder / ARCHIVE_NAME, None).archive()


def consumption(params: GEParams) -> Consumption:
    return "eager" if params.codon_consumption == "eager" else "geva"


class GESearch:
    """Grammatical Evolution (`equigait.ge.Engine`), resumed from its checkpoint in the folder."""

    name = "ge"

    def run(
        self,
        problem: SearchProblem,
        *,
        executor: Executor | None,
        on_generation: Callable[[GenerationStats], None],
    ) -> SearchResult:
        recorder = ArchiveRecorder(problem.out_dir / ARCHIVE_NAME, executor)
        engine, observers = open_run(
            parse_grammar(
                problem.grammar_text,
                source=problem.grammar_source,
                dialect=dialect_for(problem.params.codon_consumption),
            ),
            problem.params,
            problem.seed,
            problem.out_dir,
            resume=True,
            seed_genomes=[problem.start_genome] if problem.start_genome is not None else [],
        )
        for row in engine.stats:
            on_generation(row)
        res = engine.run(
            problem.fitness, recorder, callbacks=[lambda _e, row: on_generation(row)], observers=observers
        )
        return SearchResult(
            res.best_phenotype,
            res.best_fitness,
            res.total_evaluations,
            int(sum(s.cache_hits for s in res.stats)),
            res.stats,
            recorder.archive(),
        )


class CMAESSearch:
    """CMA-ES (pycma) on the box, at GE's budget; resumed by replaying its log."""

    name = "cmaes"

    def run(
        self,
        problem: SearchProblem,
        *,
        executor: Executor | None,
        on_generation: Callable[[GenerationStats], None],
    ) -> SearchResult:
        problem.out_dir.mkdir(parents=True, exist_ok=True)
        recorder = ArchiveRecorder(problem.out_dir / ARCHIVE_NAME, executor)
        res = run_cmaes(
            problem.box,
            problem.fitness,
            population=problem.params.population_size,
            generations=problem.params.generations,
            seed=problem.seed,
            out_dir=problem.out_dir,
            evaluate=recorder.evaluate,
            on_generation=on_generation,
            start=problem.start_phenotype,
        )
        return SearchResult(
            res.best_phenotype, res.best_fitness, res.total_evaluations, 0, res.stats, recorder.archive()
        )


SEARCHES: dict[str, Search] = {"ge": GESearch(), "cmaes": CMAESSearch()}


def open_executor(
    kind: str, *, workers: int | None = None, address: str | None = None
) -> tuple[Executor | None, int]:
    """The executor for `--executor`, and the rollout threads each simulator should use."""
    if kind not in JOB_EXECUTORS:
        raise InputError(f"expected one of {', '.join(JOB_EXECUTORS)}, got {kind!r}", source="--executor")
    if kind == "inprocess":
        return None, 0
    return make_executor(kind, workers=workers, address=address), 1
