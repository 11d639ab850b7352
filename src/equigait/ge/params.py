"""GE run parameters: a frozen dataclass and a strict TOML loader.

Keys are GEVA's property names (`geva.Util.Constants`); defaults are GEVA's stock values where
GEVA has one. `codon_consumption`, `fitness_cache` and `solved_fitness` are this library's
additions. The operator-class keys (`selection_operation`, `crossover_operation`,
`mutation_operation`) are accepted with GEVA's stock class names only, which are the operators
implemented here; `initialiser` takes a GEVA class name or the short names "ramped_full_grow" /
"random". Override single values with `dataclasses.replace(params, generations=10)`.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import equigait.limits as limits
from equigait.errors import InputError

INITIALISERS = {
    "ramped_full_grow": "ramped_full_grow",
    "RampedFullGrow": "ramped_full_grow",
    "geva.Operator.RampedFullGrowInitialiser": "ramped_full_grow",
    "random": "random",
    "Random": "random",
    "geva.Operator.Initialiser": "random",
}
REPLACEMENTS = ("generational", "steady_state")
_STOCK_OPERATORS = {
    "selection_operation": ("geva.Operator.Operations.TournamentSelect", "TournamentSelect"),
    "crossover_operation": ("geva.Operator.Operations.SinglePointCrossover", "SinglePointCrossover"),
    "mutation_operation": ("geva.Operator.Operations.IntFlipMutation", "IntFlipMutation"),
}


@dataclass(frozen=True)
class GEParams:
    generations: int = 100
    population_size: int = 100
    max_wraps: int = 3
    replacement_type: str = "generational"
    elite_size: int = -1  # GEVA: -1 (or 0) = no elitism
    tournament_size: int = 3
    initialiser: str = "ramped_full_grow"
    max_depth: int = 10
    grow_probability: float = 0.5
    crossover_probability: float = 0.9
    fixed_point_crossover: bool = True
    codons_used_sensitive: bool = False
    mutation_probability: float = 0.02
    initial_chromosome_size: int = 200
    codon_consumption: str = "geva"
    rng_seed: int | None = None
    stop_when_solved: bool = False
    solved_fitness: float = 0.0
    fitness_cache: bool = True

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _check(f.name, getattr(self, f.name), "GEParams")
        if self.elite_size >= self.population_size:
            raise InputError(
                f"key 'elite_size': expected fewer elites than population_size={self.population_size} "
                f"(-1 or 0: no elitism), got {self.elite_size}",
                source="GEParams",
            )

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_INT_MIN = {
    "generations": 0,
    "population_size": 2,
    "max_wraps": 0,
    "elite_size": -1,
    "tournament_size": 1,
    "max_depth": 1,
    "initial_chromosome_size": 1,
}
# Upper bounds (see equigait.limits for why): past them a run cannot finish, only fill memory.
_INT_MAX = {
    "generations": limits.MAX_GENERATIONS,
    "population_size": limits.MAX_POPULATION,
    "max_wraps": limits.MAX_WRAPS,
    "elite_size": limits.MAX_POPULATION,
    "tournament_size": limits.MAX_POPULATION,
    "max_depth": 10_000,
    "initial_chromosome_size": 1_000_000,
}
_PROBS = ("grow_probability", "crossover_probability", "mutation_probability")
_BOOLS = ("fixed_point_crossover", "codons_used_sensitive", "stop_when_solved", "fitness_cache")


def _check(key: str, v: Any, where: str) -> None:
    def bad(expected: str) -> InputError:
        return InputError(f"key {key!r}: expected {expected}, got {v!r}", source=where)

    if key in _INT_MIN:
        if not isinstance(v, int) or isinstance(v, bool) or not _INT_MIN[key] <= v <= _INT_MAX[key]:
            raise bad(f"an integer in [{_INT_MIN[key]}, {_INT_MAX[key]}]")
    elif key in _PROBS:
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= float(v) <= 1.0:
            raise bad("a number in [0, 1]")
    elif key in _BOOLS:
        if not isinstance(v, bool):
            raise bad("true or false")
    elif key == "replacement_type":
        if v not in REPLACEMENTS:
            raise bad(" or ".join(repr(r) for r in REPLACEMENTS))
    elif key == "initialiser":
        if v not in ("ramped_full_grow", "random"):
            raise bad("'ramped_full_grow' or 'random'")
    elif key == "codon_consumption":
        if v not in ("geva", "eager"):
            raise bad("'geva' or 'eager'")
    elif key == "rng_seed":
        if v is not None and (not isinstance(v, int) or isinstance(v, bool) or v < 0):
            raise bad("an integer >= 0")
    elif key == "solved_fitness" and (isinstance(v, bool) or not isinstance(v, int | float)):
        raise bad("a number")


def params_from_mapping(data: dict[str, Any], where: str = "parameters") -> GEParams:
    """Build GEParams from a dict of GEVA keys; unknown keys and bad values raise InputError."""
    names = {f.name for f in dataclasses.fields(GEParams)}
    kwargs: dict[str, Any] = {}
    for key, v in data.items():
        if key in _STOCK_OPERATORS:
            if v not in _STOCK_OPERATORS[key]:
                raise InputError(
                    f"key {key!r}: only {_STOCK_OPERATORS[key][0]} is implemented, got {v!r}", source=where
                )
            continue
        if key not in names:
            raise InputError(
                f"unknown key {key!r}; known keys: {', '.join(sorted(names | set(_STOCK_OPERATORS)))}",
                source=where,
            )
        if key == "initialiser":
            if v not in INITIALISERS:
                raise InputError(
                    f"key 'initialiser': expected one of {', '.join(map(repr, INITIALISERS))}, got {v!r}",
                    source=where,
                )
            v = INITIALISERS[v]
        if key in _PROBS + ("solved_fitness",) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        _check(key, v, where)
        kwargs[key] = v
    return GEParams(**kwargs)


def load_params(path: str | Path) -> GEParams:
    """Read a TOML parameter file (flat table of GEVA keys)."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read parameter file: {exc.strerror or exc}", source=str(p)) from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid TOML: {exc}", source=str(p)) from exc
    return params_from_mapping(data, str(p))
