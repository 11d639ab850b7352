"""Generic Grammatical Evolution with GEVA v1.2 semantics (knows nothing about horses).

Public API::

    parse_grammar(text, source="<grammar>") -> Grammar      # BNF syntax: equigait.ge.bnf
    load_grammar(path) -> Grammar
    map_genome(grammar, genome, *, max_wraps=3, consumption="geva") -> MapResult
    map_genomes(grammar, genomes, *, max_wraps=3, consumption="geva") -> list[MapResult]
    GEParams(...) ; load_params(path) -> GEParams ; params_from_mapping(dict, where) -> GEParams
    Engine(grammar, params, seed=None, out_dir=None, *, resume=False)
        .ask() -> list[str]            # distinct phenotypes to evaluate
        .tell(fitnesses) -> GenerationStats | None
        .run(fitness, executor=None, callbacks=()) -> RunResult
        .done, .generation, .stats, .state()
    run_ge(grammar, params, fitness, *, seed=None, out_dir=None, resume=False, executor=None,
           callbacks=()) -> RunResult
    DirectExecutor                     # default executor: fitness(phenotypes) in-process
    save_checkpoint(path, state) ; load_checkpoint(path) -> dict

`fitness` is a batch callable ``Callable[[Sequence[str]], Sequence[float]]`` (minimised); an
executor is any object with ``evaluate(fitness, phenotypes) -> list[float]``
(`equigait.ge.executors` has in-process, process-pool and Ray ones). Invalid individuals are
never evaluated and get fitness 1e8 (`INVALID_FITNESS`), as do NaN/Inf values. Semantics of each
piece are in its module docstring: mapper, initialise, operators, engine, grammar (depth
convention), bnf (file syntax), checkpoint.
"""

from equigait.ge.checkpoint import load_checkpoint, save_checkpoint
from equigait.ge.engine import DirectExecutor, Engine, Executor, FitnessFn, RunResult, run_ge
from equigait.ge.grammar import Grammar, Production, Rule, Symbol
from equigait.ge.grammar_reader import load_grammar, parse_grammar
from equigait.ge.mapper import MapResult, map_genome, map_genomes
from equigait.ge.params import GEParams, load_params, params_from_mapping
from equigait.ge.stats import INVALID_FITNESS, GenerationStats

__all__ = [
    "INVALID_FITNESS",
    "DirectExecutor",
    "Engine",
    "Executor",
    "FitnessFn",
    "GEParams",
    "GenerationStats",
    "Grammar",
    "MapResult",
    "Production",
    "Rule",
    "RunResult",
    "Symbol",
    "load_checkpoint",
    "load_grammar",
    "load_params",
    "map_genome",
    "map_genomes",
    "params_from_mapping",
    "parse_grammar",
    "run_ge",
    "save_checkpoint",
]
