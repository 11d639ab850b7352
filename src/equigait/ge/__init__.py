"""Generic Grammatical Evolution with GEVA v1.2 semantics (knows nothing about horses).

Public API::

    parse_grammar(text, source="<grammar>", *, dialect="geva") -> Grammar   # syntax: ge.bnf
    load_grammar(path, *, dialect="geva") -> Grammar    # dialect "geva" or "ponyge2"
    dialect_for(consumption) -> "geva" | "ponyge2"      # the dialect of a consumption mode
    map_genome(grammar, genome, *, max_wraps=3, consumption="geva") -> MapResult
    map_genomes(grammar, genomes, *, max_wraps=3, consumption="geva") -> list[MapResult]
    GEParams(...) ; load_params(path) -> GEParams ; params_from_mapping(dict, where) -> GEParams
    Engine(grammar, params, seed=None, *, seed_genomes=())      # no file I/O
        .ask() -> list[str]            # distinct phenotypes to evaluate
        .tell(fitnesses) -> GenerationStats | None
        .run(fitness, executor=None, callbacks=(), observers=()) -> RunResult
        .done, .generation, .stats, .state() ; Engine.from_state(grammar, params, state, seed)
    open_run(grammar, params, seed, out_dir, *, resume=False) -> (Engine, observers)
    CheckpointObserver, StatsCsvObserver, BestJsonObserver     # persistence, passed to run()
    run_ge(grammar, params, fitness, *, seed=None, out_dir=None, resume=False, executor=None,
           callbacks=(), observers=()) -> RunResult
    Executor, InProcessExecutor (alias DirectExecutor)        # equigait.ge.executors
    save_checkpoint(path, state) ; load_checkpoint(path) -> dict

`fitness` is a batch callable ``Callable[[Sequence[str]], Sequence[float]]`` (minimised); an
executor is any object with ``evaluate(fitness, phenotypes) -> list[float]`` and ``close()``
(`equigait.ge.executors.Executor`; that module has in-process, process-pool and Ray ones). Invalid individuals are
never evaluated and get fitness 1e8 (`INVALID_FITNESS`), as do NaN/Inf values. Semantics of each
piece are in its module docstring: mapper, initialise, operators, engine, rundir (persistence),
grammar (depth convention), bnf (file syntax and dialects), checkpoint, executors.
"""

from equigait.ge.bnf import DIALECTS, Dialect, dialect_for
from equigait.ge.checkpoint import load_checkpoint, save_checkpoint
from equigait.ge.engine import Engine, FitnessFn, Observer, RunResult
from equigait.ge.executors import DirectExecutor, Executor, InProcessExecutor
from equigait.ge.grammar import Grammar, Production, Rule, Symbol
from equigait.ge.grammar_reader import load_grammar, parse_grammar
from equigait.ge.mapper import MapResult, map_genome, map_genomes
from equigait.ge.params import GEParams, load_params, params_from_mapping
from equigait.ge.rundir import BestJsonObserver, CheckpointObserver, StatsCsvObserver, open_run, run_ge
from equigait.ge.stats import INVALID_FITNESS, GenerationStats

__all__ = [
    "DIALECTS",
    "INVALID_FITNESS",
    "BestJsonObserver",
    "CheckpointObserver",
    "Dialect",
    "DirectExecutor",
    "Engine",
    "Executor",
    "FitnessFn",
    "GEParams",
    "GenerationStats",
    "Grammar",
    "InProcessExecutor",
    "MapResult",
    "Observer",
    "Production",
    "Rule",
    "RunResult",
    "StatsCsvObserver",
    "Symbol",
    "dialect_for",
    "load_checkpoint",
    "load_grammar",
    "load_params",
    "map_genome",
    "map_genomes",
    "open_run",
    "params_from_mapping",
    "parse_grammar",
    "run_ge",
    "save_checkpoint",
]
