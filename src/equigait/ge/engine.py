"""The GE engine: GEVA's generational (or steady-state) loop, ask/tell, checkpoints and resume.

Generational step (GEVA `Main/Run` pipeline), from population P of size N:

1. elites: the best `elite_size` VALID individuals of P (stable sort by fitness), kept with
   their fitness;
2. N tournaments of `tournament_size` over P (with replacement; lowest fitness wins);
3. crossover of consecutive pairs of the selected clones, then int-flip mutation of every clone;
4. all N offspring are mapped; invalid ones get 1e8 and are never evaluated; the valid
   phenotypes not in the fitness cache are sent to the fitness function at once (each distinct
   phenotype once); NaN/Inf fitness becomes 1e8;
5. the offspring are sorted by fitness (stable), the worst len(elites) are dropped and the elites
   appended: the next population.

Steady state (GEVA `MeritReplacementStrategy`): each step selects 2 by tournament, crosses and
mutates them, evaluates, joins them to P and drops the 2 worst of the N + 2 (stable sort, so on
ties the later one goes). A "generation" is ceil(N / 2) steps, so `generations` keeps its meaning
of about N evaluations each (GEVA rescales to gens * N / 2 steps); statistics and checkpoints
come at generation boundaries. Elitism is implicit there; `elite_size` is ignored.

Randomness: one `numpy.random.Generator(PCG64(seed))`. Draw order: initialisation (see
`initialise`), then per generation: tournament block, crossover draws per pair, mutation blocks
(see `operators`). Evaluation draws nothing, so any executor gives the same run.

Checkpoints: after every finished generation (generation 0 included) `out_dir/checkpoint.json`
is replaced atomically, `out_dir/stats.csv` gets one row (append + flush) and
`out_dir/best.json` is rewritten. A run killed at any moment and resumed from its out_dir
continues from the last checkpoint and ends with exactly the result of an uninterrupted run.

Long (over 400 lines) because one class holds GEVA's whole loop, generational and steady state,
with the state a checkpoint restores: the draw order stays readable in one place.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from equigait.errors import InputError
from equigait.ge.checkpoint import (
    CHECKPOINT_NAME,
    atomic_write_text,
    grammar_fingerprint,
    load_checkpoint,
    save_checkpoint,
)
from equigait.ge.grammar import Grammar
from equigait.ge.initialise import ramped_full_grow, random_genomes
from equigait.ge.mapper import Consumption, MapResult, map_genomes
from equigait.ge.operators import crossover_population, int_flip_mutation, tournament_select
from equigait.ge.params import GEParams
from equigait.ge.stats import (
    INVALID_FITNESS,
    GenerationStats,
    append_stats_csv,
    population_stats,
    write_stats_csv,
)

FitnessFn = Callable[[Sequence[str]], Sequence[float]]
STATS_NAME = "stats.csv"
BEST_NAME = "best.json"


class Executor(Protocol):
    def evaluate(self, fitness: FitnessFn, phenotypes: Sequence[str]) -> list[float]: ...


class DirectExecutor:
    """Calls the batch fitness function in this process (the default)."""

    def evaluate(self, fitness: FitnessFn, phenotypes: Sequence[str]) -> list[float]:
        return [float(v) for v in fitness(list(phenotypes))]


@dataclass(frozen=True)
class RunResult:
    best_phenotype: str
    best_fitness: float
    best_genome: tuple[int, ...]
    generations: int  # generations completed after generation 0
    total_evaluations: int
    stats: tuple[GenerationStats, ...]


@dataclass
class _Pending:
    genomes: list[np.ndarray]
    maps: list[MapResult]
    to_eval: list[str]
    elites: list[int]  # indices into the current population (generational)


def _clean(v: float) -> float:
    v = float(v)
    return v if math.isfinite(v) else INVALID_FITNESS


class Engine:
    """A resumable GE run. Use `ask`/`tell`, or `run` with a batch fitness function."""

    def __init__(
        self,
        grammar: Grammar,
        params: GEParams,
        seed: int | None = None,
        out_dir: str | Path | None = None,
        *,
        resume: bool = False,
        seed_genomes: Sequence[Sequence[int]] = (),
    ) -> None:
        """`seed_genomes` (like PonyGE2's seed individuals; GEVA has none) replace the first
        individuals of generation 0 after the initialiser has drawn the whole population, so the
        random stream is the same with or without them."""
        self.grammar = grammar
        self.params = params
        if len(seed_genomes) > params.population_size:
            raise InputError(f"{len(seed_genomes)} seed genomes for a population of {params.population_size}")
        self.seed_genomes = [np.asarray([int(c) for c in g], dtype=np.int64) for g in seed_genomes]
        if any(g.size == 0 or (g < 0).any() for g in self.seed_genomes):
            raise InputError("seed genomes must be non-empty lists of codons >= 0")
        seed = params.rng_seed if seed is None else seed
        if seed is None:
            raise InputError("no random seed: pass seed= or set rng_seed in the parameters")
        if not isinstance(seed, int) or seed < 0:
            raise InputError(f"seed must be an integer >= 0, got {seed!r}")
        self.seed = seed
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.rng = np.random.Generator(np.random.PCG64(seed))
        self.generation = -1  # last finished generation; -1 before generation 0 is evaluated
        self.genomes: list[np.ndarray] = []
        self.maps: list[MapResult] = []
        self.fitness = np.zeros(0)
        self.cache: dict[str, float] = {}
        self.stats: list[GenerationStats] = []
        self.total_evaluations = 0
        self.best: tuple[float, str, tuple[int, ...]] | None = None
        self.solved = False
        self._pending: _Pending | None = None
        self._gen_t0 = 0.0
        self._gen_evals = 0
        self._gen_hits = 0
        self._ss_step = 0
        self._fingerprint = grammar_fingerprint(grammar)
        if self.out_dir is not None:
            ck = self.out_dir / CHECKPOINT_NAME
            if ck.exists():
                if not resume:
                    raise InputError(
                        "output directory already holds a GE run; resume it or choose another directory",
                        source=str(self.out_dir),
                    )
                self._restore(load_checkpoint(ck), ck)
            else:
                self.out_dir.mkdir(parents=True, exist_ok=True)
            # a kill can land between checkpoint and CSV append: the CSV always follows the checkpoint
            write_stats_csv(self.out_dir / STATS_NAME, self.stats)

    # ----------------------------------------------------------------- public
    @property
    def done(self) -> bool:
        return self.generation >= self.params.generations or self.solved

    @property
    def steady_state(self) -> bool:
        return self.params.replacement_type == "steady_state"

    def ask(self) -> list[str]:
        """Distinct phenotypes that need a fitness value before the run can go on ([] when done)."""
        if self.done:
            return []
        if self._pending is None:
            if self._ss_step == 0:
                self._gen_t0 = time.perf_counter()
                self._gen_evals = self._gen_hits = 0
            self._pending = self._initialise() if self.generation < 0 else self._breed()
        return list(self._pending.to_eval)

    def tell(self, fitnesses: Sequence[float]) -> GenerationStats | None:
        """Fitness of the phenotypes of the last `ask`, in order. Returns the generation's
        statistics when this finished a generation (always, except mid steady-state)."""
        pend = self._pending
        if pend is None:
            raise RuntimeError("tell() without a pending ask()")
        values = [_clean(v) for v in fitnesses]
        if len(values) != len(pend.to_eval):
            raise ValueError(f"expected {len(pend.to_eval)} fitness values, got {len(values)}")
        fresh = dict(zip(pend.to_eval, values, strict=True))
        self.total_evaluations += len(values)
        self._gen_evals += len(values)
        n_valid = sum(m.valid for m in pend.maps)
        self._gen_hits += n_valid - len(values)
        if self.params.fitness_cache:
            self.cache.update(fresh)
        lookup = {**self.cache, **fresh} if self.params.fitness_cache else fresh
        fit = np.array([lookup[m.phenotype] if m.valid else INVALID_FITNESS for m in pend.maps])
        self._pending = None
        if self.generation < 0:
            self.genomes, self.maps, self.fitness = pend.genomes, pend.maps, fit
        elif self.steady_state:
            self._merit_replace(pend, fit)
            self._ss_step += 1
            if self._ss_step < math.ceil(self.params.population_size / 2):
                return None
            self._ss_step = 0
        else:
            self._generational_replace(pend, fit)
        return self._finish_generation()

    def run(
        self,
        fitness: FitnessFn,
        executor: Executor | None = None,
        callbacks: Sequence[Callable[[Engine, GenerationStats], None]] = (),
    ) -> RunResult:
        """Run (or continue) to the end; each callback gets (engine, stats) after each generation."""
        ex = executor if executor is not None else DirectExecutor()
        while not self.done:
            phen = self.ask()
            values = ex.evaluate(fitness, phen) if phen else []
            row = self.tell(values)
            if row is not None:
                for cb in callbacks:
                    cb(self, row)
        return self.result()

    def result(self) -> RunResult:
        bg: tuple[int, ...] = ()
        bf, bp = INVALID_FITNESS, ""
        if self.best is not None:
            bf, bp, bg = self.best
        return RunResult(bp, bf, bg, max(self.generation, 0), self.total_evaluations, tuple(self.stats))

    # --------------------------------------------------------------- internals
    def _map(self, genomes: list[np.ndarray]) -> list[MapResult]:
        p = self.params
        mode: Consumption = "eager" if p.codon_consumption == "eager" else "geva"
        return map_genomes(self.grammar, genomes, max_wraps=p.max_wraps, consumption=mode)

    def _to_eval(self, maps: list[MapResult]) -> list[str]:
        seen: dict[str, None] = {}
        for m in maps:
            if (
                m.valid
                and m.phenotype not in seen
                and not (self.params.fitness_cache and m.phenotype in self.cache)
            ):
                seen[m.phenotype] = None
        return list(seen)

    def _initialise(self) -> _Pending:
        p = self.params
        if p.initialiser == "random":
            genomes = random_genomes(self.rng, p.population_size, p.initial_chromosome_size)
            maps = self._map(genomes)
        else:
            inds = ramped_full_grow(
                self.grammar,
                self.rng,
                p.population_size,
                p.max_depth,
                p.grow_probability,
                eager=p.codon_consumption == "eager",
            )
            genomes = [i.genome for i in inds]
            maps = self._map(genomes)
            # an unfinished initial tree is invalid even if its codons happen to map
            maps = [
                m if i.ok else dataclasses.replace(m, valid=False, phenotype="")
                for m, i in zip(maps, inds, strict=True)
            ]
        if self.seed_genomes:
            k = len(self.seed_genomes)
            genomes = [*self.seed_genomes, *genomes[k:]]
            maps = [*self._map(self.seed_genomes), *maps[k:]]
        return _Pending(genomes, maps, self._to_eval(maps), [])

    def _vary(self, parents: np.ndarray) -> list[np.ndarray]:
        p = self.params
        sel = [self.genomes[i] for i in parents]
        used = [self.maps[i].used_codons for i in parents] if p.codons_used_sensitive else None
        kids = crossover_population(self.rng, sel, p.crossover_probability, p.fixed_point_crossover, used)
        return int_flip_mutation(self.rng, kids, p.mutation_probability)

    def _breed(self) -> _Pending:
        p = self.params
        if self.steady_state:
            parents = tournament_select(self.rng, self.fitness, 2, p.tournament_size)
            kids = self._vary(parents)
            maps = self._map(kids)
            return _Pending(kids, maps, self._to_eval(maps), [])
        elites: list[int] = []
        if p.elite_size > 0:
            order = np.argsort(self.fitness, kind="stable")
            elites = [int(i) for i in order if self.maps[i].valid][: p.elite_size]
        parents = tournament_select(self.rng, self.fitness, p.population_size, p.tournament_size)
        kids = self._vary(parents)
        maps = self._map(kids)
        return _Pending(kids, maps, self._to_eval(maps), elites)

    def _generational_replace(self, pend: _Pending, fit: np.ndarray) -> None:
        order = np.argsort(fit, kind="stable")
        keep = [int(i) for i in order[: len(order) - len(pend.elites)]]
        genomes = [pend.genomes[i] for i in keep] + [self.genomes[i] for i in pend.elites]
        maps = [pend.maps[i] for i in keep] + [self.maps[i] for i in pend.elites]
        fitness = np.concatenate([fit[keep], self.fitness[pend.elites]])
        self.genomes, self.maps, self.fitness = genomes, maps, fitness

    def _merit_replace(self, pend: _Pending, fit: np.ndarray) -> None:
        genomes = self.genomes + pend.genomes
        maps = self.maps + pend.maps
        fitness = np.concatenate([self.fitness, fit])
        order = np.argsort(fitness, kind="stable")[: self.params.population_size]
        self.genomes = [genomes[i] for i in order]
        self.maps = [maps[i] for i in order]
        self.fitness = fitness[order]

    def _finish_generation(self) -> GenerationStats:
        self.generation += 1
        valid = [i for i, m in enumerate(self.maps) if m.valid]
        if valid:
            i = min(valid, key=lambda j: self.fitness[j])
            cand = (float(self.fitness[i]), self.maps[i].phenotype, tuple(int(c) for c in self.genomes[i]))
            if self.best is None or cand[0] < self.best[0]:
                self.best = cand
        p = self.params
        if p.stop_when_solved and self.best is not None and self.best[0] <= p.solved_fitness:
            self.solved = True
        row = population_stats(
            self.generation,
            self.fitness,
            self.maps,
            [len(g) for g in self.genomes],
            self._gen_evals,
            self.total_evaluations,
            self._gen_hits,
            time.perf_counter() - self._gen_t0,
        )
        self.stats.append(row)
        if self.out_dir is not None:
            self._write_outputs(row)
        return row

    def _write_outputs(self, row: GenerationStats) -> None:
        assert self.out_dir is not None
        self.out_dir.mkdir(parents=True, exist_ok=True)
        # checkpoint first: a kill before the CSV append is repaired on resume (CSV rewritten)
        save_checkpoint(self.out_dir / CHECKPOINT_NAME, self._state())
        append_stats_csv(self.out_dir / STATS_NAME, row)
        if self.best is not None:
            best = {
                "generation": self.generation,
                "fitness": self.best[0],
                "phenotype": self.best[1],
                "genome": list(self.best[2]),
            }
            atomic_write_text(self.out_dir / BEST_NAME, json.dumps(best, indent=1) + "\n")

    def _state(self) -> dict[str, Any]:
        return {
            "seed": self.seed,
            "params": self.params.to_dict(),
            "grammar_sha256": self._fingerprint,
            "seed_genomes": [g.tolist() for g in self.seed_genomes],
            "generation": self.generation,
            "solved": self.solved,
            "rng": self.rng.bit_generator.state,
            "genomes": [g.tolist() for g in self.genomes],
            "valid": [m.valid for m in self.maps],
            "fitness": [float(f) for f in self.fitness],
            "cache": self.cache,
            "total_evaluations": self.total_evaluations,
            "best": None
            if self.best is None
            else {"fitness": self.best[0], "phenotype": self.best[1], "genome": list(self.best[2])},
            "stats": [s.to_dict() for s in self.stats],
        }

    def state(self) -> dict[str, Any]:
        """The run's full state as plain data (what the checkpoint holds)."""
        return self._state()

    def _restore(self, st: dict[str, Any], where: Path) -> None:
        if st.get("seed") != self.seed or st.get("params") != self.params.to_dict():
            raise InputError(
                "checkpoint was made with a different seed or parameters; use the same command to resume",
                source=str(where),
            )
        if st.get("grammar_sha256") != self._fingerprint:
            raise InputError("checkpoint was made with a different grammar", source=str(where))
        if st.get("seed_genomes", []) != [g.tolist() for g in self.seed_genomes]:
            raise InputError("checkpoint was made with different seed genomes", source=str(where))
        try:
            self.rng.bit_generator.state = st["rng"]
            self.generation = int(st["generation"])
            self.solved = bool(st["solved"])
            self.genomes = [np.asarray(g, dtype=np.int64) for g in st["genomes"]]
            maps = self._map(self.genomes)
            self.maps = [
                m if ok else dataclasses.replace(m, valid=False, phenotype="")
                for m, ok in zip(maps, st["valid"], strict=True)
            ]
            self.fitness = np.asarray(st["fitness"], dtype=float)
            self.cache = {str(k): float(v) for k, v in st["cache"].items()}
            self.total_evaluations = int(st["total_evaluations"])
            b = st["best"]
            self.best = (
                None
                if b is None
                else (float(b["fitness"]), str(b["phenotype"]), tuple(int(c) for c in b["genome"]))
            )
            self.stats = [GenerationStats(**s) for s in st["stats"]]
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"checkpoint is incomplete or damaged ({exc})", source=str(where)) from exc


def run_ge(
    grammar: Grammar,
    params: GEParams,
    fitness: FitnessFn,
    *,
    seed: int | None = None,
    out_dir: str | Path | None = None,
    resume: bool = False,
    executor: Executor | None = None,
    callbacks: Sequence[Callable[[Engine, GenerationStats], None]] = (),
    seed_genomes: Sequence[Sequence[int]] = (),
) -> RunResult:
    """One call: build an Engine (resuming from `out_dir` if asked) and run it to the end."""
    eng = Engine(grammar, params, seed, out_dir, resume=resume, seed_genomes=seed_genomes)
    return eng.run(fitness, executor, callbacks)
