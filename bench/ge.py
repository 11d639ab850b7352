"""GE engine throughput on the real gait grammar: mappings per second, engine time per generation.

Grammar: the one the GrammarWriter writes for the gait search of the yearling (365 days; 207
rules), built with `optimise.grammar_writer` from the yearling's transferred base gait exactly as
the pipeline builds it. Genomes: what the engine maps, i.e. RampedFullGrow individuals with
Table 1 settings (max depth 10, grow probability 0.5) and their offspring after one round of
Table 1 crossover and mutation. One core.

Mappings per second: the best of several interleaved passes over the genomes (lists), for the
fast mapper (`map_genome`), the plain reference mapper (`map_genome_reference`, a baseline
measured in the same run) and `map_genomes` on numpy genomes (the engine's path).
Engine time: Table 1 settings (pop 75, 50 generations) with a trivial fitness; everything but
the fitness call (selection, variation, mapping, bookkeeping, stats), once without observers
and once with the run-directory observers (checkpoint + CSV + best.json after every generation).
Quartic (3 rules) alongside, for scale.
Last line: ``mappings_per_s=<n> engine_ms_per_generation=<x>`` (gait grammar; n: `map_genome`,
best pass; x: with persistence).
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Sequence

import numpy as np

from equigait.anatomy import build_spec
from equigait.ge import Engine, Grammar, load_params, map_genome, map_genomes, open_run, parse_grammar
from equigait.ge.initialise import ramped_full_grow
from equigait.ge.mapper import map_genome_reference
from equigait.ge.operators import crossover_population, int_flip_mutation
from equigait.ge.problems import table1_params_path
from equigait.optimise import grammar_writer
from equigait.optimise.calibration_data import load_base_gait
from equigait.optimise.default_walk import ADULT_AGE_DAYS, scaled_gait
from equigait.optimise.space import gait_space

REPEATS = 5
YEARLING_DAYS = 365
POPULATIONS = 20  # x 75 individuals, plus as many offspring: 3,000 genomes


def yearling_gait_grammar() -> str:
    """The GrammarWriter's gait grammar for the yearling (the pipeline's gait-phase grammar)."""
    yearling, adult = build_spec(YEARLING_DAYS), build_spec(ADULT_AGE_DAYS)
    gait = scaled_gait(load_base_gait(), yearling.hip_height_m, adult.hip_height_m)
    return grammar_writer.gait_grammar(gait_space(gait))


def engine_genomes(g: Grammar) -> list[np.ndarray]:
    """RampedFullGrow populations (Table 1) and one generation of their offspring."""
    p = load_params(table1_params_path())
    rng = np.random.default_rng(0)
    out: list[np.ndarray] = []
    for _ in range(POPULATIONS):
        pop = [i.genome for i in ramped_full_grow(g, rng, p.population_size, p.max_depth, p.grow_probability)]
        kids = crossover_population(rng, pop, p.crossover_probability, p.fixed_point_crossover)
        out += pop + int_flip_mutation(rng, kids, p.mutation_probability)
    return out


def mapping_rates(g: Grammar, genomes: Sequence[np.ndarray]) -> dict[str, float]:
    lists = [x.tolist() for x in genomes]

    def one_by_one(fn: Callable[[Grammar, list[int]], object]) -> Callable[[], None]:
        def run() -> None:
            for x in lists:
                fn(g, x)

        return run

    passes = {
        "map_genome": one_by_one(map_genome),
        "map_genome_reference": one_by_one(map_genome_reference),
        "map_genomes(numpy)": lambda: map_genomes(g, genomes),
    }
    best = dict.fromkeys(passes, float("inf"))
    for _ in range(REPEATS):  # interleaved, so machine load hits every mapper alike
        for name, run in passes.items():
            t = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - t)
    return {name: len(lists) / s for name, s in best.items()}


def engine_ms_per_generation(g: Grammar, *, persist: bool) -> tuple[float, int]:
    params = load_params(table1_params_path())
    fit_time = 0.0

    def trivial(ph: Sequence[str]) -> list[float]:
        nonlocal fit_time
        t0 = time.perf_counter()
        out = [float(len(p)) for p in ph]
        fit_time += time.perf_counter() - t0
        return out

    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        if persist:
            eng, observers = open_run(g, params, 1, d)
        else:
            eng, observers = Engine(g, params, 1), []
        res = eng.run(trivial, observers=observers)
        total = time.perf_counter() - t
    return (total - fit_time) * 1000 / (res.generations + 1), res.generations + 1


def main() -> None:
    g = parse_grammar(yearling_gait_grammar(), "yearling gait grammar")
    genomes = engine_genomes(g)
    maps = map_genomes(g, genomes)
    valid = [m for m in maps if m.valid]
    print(
        f"gait grammar (yearling, GrammarWriter): rules={len(g.rules)} genomes={len(genomes)} "
        f"valid={len(valid)} mean length={np.mean([len(x) for x in genomes]):.1f} "
        f"mean used codons={np.mean([m.used_codons for m in valid]):.1f}"
    )
    rate = mapping_rates(g, genomes)
    for name, r in rate.items():
        print(
            f"  {name}: {r:.0f} mappings/s (best of {REPEATS}); x{r / rate['map_genome_reference']:.2f} vs reference"
        )

    quartic = parse_grammar(
        "<expr> ::= <expr> <op> <expr> | ( <expr> <op> <expr> ) | <var>\n<op> ::= + | - | * | /\n<var> ::= x\n"
    )
    per = {}
    for name, grammar in (("gait", g), ("quartic", quartic)):
        for persist in (False, True):
            ms, gens = engine_ms_per_generation(grammar, persist=persist)
            per[name, persist] = ms
            how = "with checkpoint/CSV/best.json observers" if persist else "no observers"
            print(f"engine {name}: {gens} generations, {ms:.2f} ms/generation without fitness ({how})")
    print(f"mappings_per_s={rate['map_genome']:.0f} engine_ms_per_generation={per['gait', True]:.2f}")


if __name__ == "__main__":
    main()
