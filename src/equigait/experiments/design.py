"""The experiment design: scales, approach series, one `RunSpec` per run, each with its own seed.

Approach series (the name used in run directories, the CSV and the report):

    sequential           pipeline "sequential", GE: s-d search then gait search (Sect. 6.1)
    parallel             pipeline "parallel", GE: one combined search (Sect. 6.2)
    hybrid               pipeline "hybrid", GE: s-d, gait, s-d, gait of half the generations each
    cmaes                pipeline "sequential" with the CMA-ES optimiser (the numerical baseline)
    parallel_equal_time  pipeline "parallel", GE, twice the generations: the paper's "parallel
                         approach given equivalent time" (Sect. 7), i.e. sequential's budget

Seeds: a run's seed is a hash of (base seed, model, approach, run index), so it does not depend on
which other models or approaches are in the design, nor on which worker runs it.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, replace
from typing import Any

from equigait import limits
from equigait.errors import InputError
from equigait.experiments.models import MODELS
from equigait.fitness.config_file import FitnessConfigs
from equigait.ge import GEParams, load_params
from equigait.optimise.calibration_data import data_path
from equigait.optimise.config import (
    LEGACY_SELECTION_CANDIDATES,
    LEGACY_TIMESTEP_S,
    LEGACY_VALIDATION_CYCLES,
    OMITTED_AT_DEFAULT,
    SELECTION_CANDIDATES,
    SELECTION_KICK_CYCLE,
    SELECTION_START_RAMPS,
    SWEEP_EXTEND_STEPS,
    TIMESTEP_S,
    VALIDATION_CYCLES,
    OptimiseConfig,
    check_score_frictions,
    check_start_ramps,
    other_starts,
    without_defaults,
)
from equigait.physics.mjx_backend import BACKENDS
from equigait.physics.sim_config import CONES, DEFAULT_CONE, LEGACY_CONE

# manifest.json settings added after experiments existed: written only when not at their default,
# so an experiment made before them still resumes with the same manifest
MANIFEST_OMITTED_AT_DEFAULT = {
    **OMITTED_AT_DEFAULT,
    "validation_cycles": LEGACY_VALIDATION_CYCLES,
    "calibration": None,
}


@dataclass(frozen=True)
class Series:
    pipeline_approach: str
    optimiser: str
    generation_factor: int


SERIES: dict[str, Series] = {
    "sequential": Series("sequential", "ge", 1),
    "parallel": Series("parallel", "ge", 1),
    "hybrid": Series("hybrid", "ge", 1),
    "cmaes": Series("sequential", "cmaes", 1),
    "parallel_equal_time": Series("parallel", "ge", 2),
}
DEFAULT_APPROACHES = ("sequential", "parallel", "hybrid", "cmaes", "parallel_equal_time")


@dataclass(frozen=True)
class Scale:
    runs: int
    generations: int
    population: int
    cycles: float


SCALES: dict[str, Scale] = {
    # a first look: minutes on 2 cores
    "quick": Scale(runs=3, generations=6, population=12, cycles=2.0),
    # the paper: 30 runs, Table 1 (50 generations x 75), 4 simulated gait cycles per evaluation
    "paper": Scale(runs=30, generations=50, population=75, cycles=4.0),
}


@dataclass(frozen=True)
class ExperimentConfig:
    models: tuple[str, ...] = ("I", "II")
    approaches: tuple[str, ...] = DEFAULT_APPROACHES
    runs: int = SCALES["quick"].runs
    generations: int = SCALES["quick"].generations
    population: int = SCALES["quick"].population
    cycles: float = SCALES["quick"].cycles
    base_seed: int = 1
    sweep_steps: tuple[int, int] = (8, 4)  # the pipeline's s-d range sweep: k steps x b steps
    sweep_extend_steps: int = SWEEP_EXTEND_STEPS  # steps it may grow past an edge (OptimiseConfig)
    fitness: FitnessConfigs | None = None  # `--fitness FILE`; None: the documented defaults
    backend: str = "mujoco"  # every run's physics engine (OptimiseConfig.backend)
    validation_cycles: float = VALIDATION_CYCLES  # every run's final selection (OptimiseConfig)
    timestep: float = TIMESTEP_S  # every run's physics timestep (OptimiseConfig.timestep)
    selection_candidates: int = SELECTION_CANDIDATES  # every run's final selection (OptimiseConfig)
    selection_walk_checks: bool = True  # likewise
    selection_start_ramps: tuple[float, ...] = SELECTION_START_RAMPS  # likewise
    selection_start_same_walk: bool = True  # likewise
    # the floors and starts every run's searches score each candidate on, the worst run counting
    # (OptimiseConfig.score_frictions, score_start_ramps); none: the nominal floor and start only
    score_frictions: tuple[float, ...] = ()
    score_start_ramps: tuple[float, ...] = ()
    # `--calibration DIR`: (s-d base range file, base gait file), absolute paths; None: the one every
    # run picks up itself (the user data folder's if written, else the shipped one), as before
    calibration: tuple[str, str] | None = None
    cone: str = DEFAULT_CONE  # every run's friction cone (OptimiseConfig.cone)

    def __post_init__(self) -> None:
        limits.check_timestep(self.timestep, field="ExperimentConfig.timestep")
        if self.cone not in CONES:
            raise InputError(
                f"expected one of {', '.join(CONES)}, got {self.cone!r}", source="ExperimentConfig.cone"
            )
        limits.check_count(
            self.selection_candidates,
            1,
            limits.MAX_SELECTION_CANDIDATES,
            field="ExperimentConfig.selection_candidates",
        )
        # the final selection kicks and pushes the horse at the start of cycle SELECTION_KICK_CYCLE
        v = self.validation_cycles
        if not (
            isinstance(v, int | float)
            and not isinstance(v, bool)
            and SELECTION_KICK_CYCLE < v <= limits.MAX_CYCLES
        ):
            raise InputError(
                f"expected a number of cycles above {SELECTION_KICK_CYCLE:g} (the final selection kicks the "
                f"horse at cycle {SELECTION_KICK_CYCLE:g}) and at most {limits.MAX_CYCLES:g}, got {v!r}",
                source="ExperimentConfig.validation_cycles",
            )
        check_start_ramps(
            self.selection_start_ramps, float(v), field="ExperimentConfig.selection_start_ramps"
        )
        check_score_frictions(self.score_frictions, field="ExperimentConfig.score_frictions")
        if self.backend not in BACKENDS:
            raise InputError(
                f"expected one of {', '.join(BACKENDS)}, got {self.backend!r}",
                source="ExperimentConfig.backend",
            )
        for name in self.models:
            if name not in MODELS:
                raise InputError(
                    f"unknown model {name!r}; expected {', '.join(MODELS)}", source="ExperimentConfig.models"
                )
        for a in self.approaches:
            if a not in SERIES:
                raise InputError(
                    f"unknown approach {a!r}; expected one of {', '.join(SERIES)}",
                    source="ExperimentConfig.approaches",
                )
        if not self.models or not self.approaches:
            raise InputError(
                "needs at least one model and one approach", source="ExperimentConfig.models/approaches"
            )
        _at_least(self.runs, 1, "ExperimentConfig.runs")
        _at_least(self.generations, 1, "ExperimentConfig.generations")
        _at_least(self.population, 2, "ExperimentConfig.population")
        if not (isinstance(self.cycles, int | float) and self.cycles >= 2):
            raise InputError(f"expected a number >= 2, got {self.cycles!r}", source="ExperimentConfig.cycles")
        check_start_ramps(
            self.score_start_ramps,
            float(self.cycles),
            field="ExperimentConfig.score_start_ramps",
            within="search",
        )
        if len(self.sweep_steps) != 2:
            raise InputError(f"expected K,B, got {self.sweep_steps!r}", source="ExperimentConfig.sweep_steps")
        for n in self.sweep_steps:
            _at_least(n, 1, "ExperimentConfig.sweep_steps")
        limits.check_count(
            self.sweep_extend_steps,
            0,
            limits.MAX_SWEEP_EXTEND_STEPS,
            field="ExperimentConfig.sweep_extend_steps",
        )
        if not isinstance(self.base_seed, int) or self.base_seed < 0:
            raise InputError(
                f"expected a whole number >= 0, got {self.base_seed!r}", source="ExperimentConfig.base_seed"
            )

    def ge_params(self) -> GEParams:
        return table1_params(self.generations, self.population)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["models"] = {m: MODELS[m] for m in self.models}
        d["approaches"] = list(self.approaches)
        d["sweep_steps"] = list(self.sweep_steps)
        if self.calibration is not None:
            d["calibration"] = list(self.calibration)
        d["ge_params"] = asdict(self.ge_params())
        # only when set: experiments made before the option resume with the same manifest
        d.pop("fitness")
        if self.fitness is not None:
            d["fitness"] = self.fitness.to_json()
        # the rule for a start changes nothing without another start (selection's or scored)
        if not other_starts(self.selection_start_ramps, self.score_start_ramps):
            d.pop("selection_start_same_walk")
        return without_defaults(d, MANIFEST_OMITTED_AT_DEFAULT)


def table1_params(generations: int, population: int) -> GEParams:
    """Table 1 with these generations and population (the elite size kept below the population)."""
    p = load_params(data_path("table1.toml"))
    return replace(
        p, generations=generations, population_size=population, elite_size=min(p.elite_size, population - 1)
    )


def _at_least(value: int, minimum: int, field: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(f"expected a whole number >= {minimum}, got {value!r}", source=field)


SEED_MODULUS = 10**7  # run seeds short enough to read and type (any seed >= 0 works)


def run_seed(base_seed: int, model: str, approach: str, run: int) -> int:
    digest = hashlib.sha256(f"equigait-experiment/{base_seed}/{model}/{approach}/{run}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % SEED_MODULUS


@dataclass(frozen=True)
class RunSpec:
    model: str
    age_days: float
    approach: str  # the series name (SERIES key)
    run: int  # 1-based index within (model, approach)
    seed: int
    generations: int  # GE/CMA-ES generations of the pipeline (series factor applied)
    population: int
    cycles: float
    sweep_steps: tuple[int, int] = (8, 4)
    sweep_extend_steps: int = SWEEP_EXTEND_STEPS
    fitness: FitnessConfigs | None = None
    backend: str = "mujoco"
    validation_cycles: float = VALIDATION_CYCLES
    timestep: float = TIMESTEP_S
    selection_candidates: int = SELECTION_CANDIDATES
    selection_walk_checks: bool = True
    selection_start_ramps: tuple[float, ...] = SELECTION_START_RAMPS
    selection_start_same_walk: bool = True
    score_frictions: tuple[float, ...] = ()  # ExperimentConfig.score_frictions
    score_start_ramps: tuple[float, ...] = ()  # ExperimentConfig.score_start_ramps
    calibration: tuple[str, str] | None = None  # ExperimentConfig.calibration
    cone: str = DEFAULT_CONE

    @property
    def run_id(self) -> str:
        return f"{self.model}_{self.approach}_{self.run}"

    @property
    def series(self) -> Series:
        return SERIES[self.approach]

    def optimise_config(self) -> OptimiseConfig:
        return OptimiseConfig(
            age_days=self.age_days,
            params=table1_params(self.generations, self.population),
            approach=self.series.pipeline_approach,
            optimiser=self.series.optimiser,
            seed=self.seed,
            cycles=self.cycles,
            sweep_k_steps=self.sweep_steps[0],
            sweep_b_steps=self.sweep_steps[1],
            sweep_extend_steps=self.sweep_extend_steps,
            gait_fitness=(self.fitness or FitnessConfigs()).gait,
            sd_fitness=(self.fitness or FitnessConfigs()).sd,
            backend=self.backend,
            validation_cycles=self.validation_cycles,
            timestep=self.timestep,
            selection_candidates=self.selection_candidates,
            selection_walk_checks=self.selection_walk_checks,
            selection_start_ramps=self.selection_start_ramps,
            selection_start_same_walk=self.selection_start_same_walk,
            score_frictions=self.score_frictions,
            score_start_ramps=self.score_start_ramps,
            base_range_file=self.calibration[0] if self.calibration else None,
            base_gait_file=self.calibration[1] if self.calibration else None,
            cone=self.cone,
        )

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("fitness")
        if self.fitness is not None:
            d["fitness"] = self.fitness.to_json()
        d["sweep_steps"] = list(self.sweep_steps)
        if self.calibration is not None:
            d["calibration"] = list(self.calibration)
        d["run_id"] = self.run_id
        d["pipeline_approach"] = self.series.pipeline_approach
        d["optimiser"] = self.series.optimiser
        # backend and validation cycles only when not at their default, the timestep when not 2 ms:
        # experiments made before the options resume with the same manifest
        if not other_starts(self.selection_start_ramps, self.score_start_ramps):  # likewise
            d.pop("selection_start_same_walk")
        return without_defaults(d, MANIFEST_OMITTED_AT_DEFAULT)

    @staticmethod
    def from_json(d: dict[str, Any]) -> RunSpec:
        return RunSpec(
            model=str(d["model"]),
            age_days=float(d["age_days"]),
            approach=str(d["approach"]),
            run=int(d["run"]),
            seed=int(d["seed"]),
            generations=int(d["generations"]),
            population=int(d["population"]),
            cycles=float(d["cycles"]),
            sweep_steps=(int(d["sweep_steps"][0]), int(d["sweep_steps"][1])),
            sweep_extend_steps=int(d.get("sweep_extend_steps", 0)),  # before the setting: the box alone
            fitness=FitnessConfigs.from_json(d["fitness"], source="manifest.json")
            if d.get("fitness")
            else None,
            backend=str(d.get("backend", "mujoco")),
            validation_cycles=float(d.get("validation_cycles", LEGACY_VALIDATION_CYCLES)),
            timestep=float(d.get("timestep", LEGACY_TIMESTEP_S)),  # manifests from before the setting
            selection_candidates=int(d.get("selection_candidates", LEGACY_SELECTION_CANDIDATES)),
            selection_walk_checks=bool(d.get("selection_walk_checks", False)),  # before the setting
            selection_start_ramps=tuple(float(x) for x in d.get("selection_start_ramps", ())),  # likewise
            # before the setting: a start that stood passed (without ramps it changes nothing)
            selection_start_same_walk=bool(
                d.get(
                    "selection_start_same_walk",
                    not other_starts(d.get("selection_start_ramps", ()), d.get("score_start_ramps", ())),
                )
            ),
            # manifests from before the settings: the nominal floor and start only
            score_frictions=tuple(float(x) for x in d.get("score_frictions", ())),
            score_start_ramps=tuple(float(x) for x in d.get("score_start_ramps", ())),
            calibration=(str(d["calibration"][0]), str(d["calibration"][1]))
            if d.get("calibration")
            else None,
            cone=str(d.get("cone", LEGACY_CONE)),  # manifests from before the setting: pyramidal
        )


def run_specs(config: ExperimentConfig) -> list[RunSpec]:
    """Every run of the design, run index outermost so that a partial experiment is balanced."""
    return [
        RunSpec(
            model=m,
            age_days=MODELS[m],
            approach=a,
            run=k,
            seed=run_seed(config.base_seed, m, a, k),
            generations=config.generations * SERIES[a].generation_factor,
            population=config.population,
            cycles=float(config.cycles),
            sweep_steps=(int(config.sweep_steps[0]), int(config.sweep_steps[1])),
            sweep_extend_steps=int(config.sweep_extend_steps),
            fitness=config.fitness,
            backend=config.backend,
            validation_cycles=float(config.validation_cycles),
            timestep=float(config.timestep),
            selection_candidates=int(config.selection_candidates),
            selection_walk_checks=bool(config.selection_walk_checks),
            selection_start_ramps=tuple(float(x) for x in config.selection_start_ramps),
            selection_start_same_walk=bool(config.selection_start_same_walk),
            score_frictions=tuple(float(x) for x in config.score_frictions),
            score_start_ramps=tuple(float(x) for x in config.score_start_ramps),
            calibration=config.calibration,
            cone=config.cone,
        )
        for k in range(1, config.runs + 1)
        for m in config.models
        for a in config.approaches
    ]
