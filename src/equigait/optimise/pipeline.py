"""The Fig. 2 pipeline for one generated horse, resumable from its run directory.

    base-model calibration (shipped)  ->  horse of the requested age
      -> s-d range sweep  -> GrammarWriter  -> phases of the chosen approach:
           sequential: s-d search (base gait; gait fitness + s-d component, as Section 6.1), then
                       gait search (best s-d, gait fitness)
           parallel:   one search on the combined grammar (gait fitness + s-d fitness)
           hybrid:     s-d, gait, s-d, gait phases of half the generations each, every phase
                       re-centred on the best so far (the paper's proposed future work)
      -> final selection: of the last search's 8 best phenotypes, the best that walks the
         validation cycles (10) without falling (`Pipeline.select_robust`)
      -> best_sd.toml, best_gait.toml, result.json, stats.csv, fitness.png

Each phase runs in its own sub-directory with its own checkpoint and writes `phase.json` when it is
done, so a killed run, started again with the same command, skips finished phases and resumes the
unfinished one from its last generation. Seeds: phase i of a run with seed s uses
`phase_seed(s, i)` (numpy SeedSequence([s, i]), so phases draw independent streams).

The base gait is transferred to the horse by dynamic similarity: at equal Froude number the stride
period scales with sqrt(hip height), so the base gait's period is scaled by sqrt(h / h_base).
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from equigait.anatomy import build_spec
from equigait.anatomy.names import gait_channels
from equigait.errors import InputError
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig, gait_fitness, predict, sd_fitness
from equigait.gait import Gait
from equigait.gait.io import save_gait
from equigait.gait.seed import seed_gait
from equigait.ge import GEParams, dialect_for, open_run, parse_grammar
from equigait.ge.checkpoint import atomic_write_text
from equigait.ge.executors import Executor, make_executor
from equigait.ge.stats import STATS_COLUMNS, GenerationStats
from equigait.optimise import grammar_writer
from equigait.optimise.calibration_data import BaseRange, load_base_gait, load_base_range
from equigait.optimise.cmaes_search import run_cmaes
from equigait.optimise.default_walk import ADULT_AGE_DAYS, scaled_gait
from equigait.optimise.encoding import Box
from equigait.optimise.evaluate import Candidate, PhenotypeFitness
from equigait.optimise.horse import HorseRef
from equigait.optimise.phenotype import (
    check_gait,
    check_sd,
    format_gait,
    format_sd,
    gait_of,
    parse_phenotype,
    sd_of,
)
from equigait.optimise.space import (
    channel_gains_to_joints,
    gait_space,
    sd_space,
)
from equigait.optimise.sweep import SweepResult, sweep
from equigait.physics.model import default_gains
from equigait.physics.sd_io import save_sd
from equigait.physics.sim_config import SimConfig

APPROACHES = ("sequential", "parallel", "hybrid")
OPTIMISERS = ("ge", "cmaes")
EXECUTORS = ("inprocess", "local", "ray")

SELECTION_CANDIDATES = 8  # best distinct phenotypes of the last search re-checked over the validation cycles


@dataclass(frozen=True)
class OptimiseConfig:
    age_days: float
    params: GEParams
    approach: str = "sequential"
    optimiser: str = "ge"
    seed: int = 1
    cycles: float = 4.0
    validation_cycles: float = 10.0
    conformation: tuple[tuple[str, float], ...] = ()
    breed_file: str | None = None
    sweep_k_steps: int = 8
    sweep_b_steps: int = 4
    gait_fitness: GaitFitnessConfig = field(default_factory=GaitFitnessConfig)
    sd_fitness: SDFitnessConfig = field(default_factory=SDFitnessConfig)
    base_gait_file: str | None = None
    base_range_file: str | None = None
    # GE only: generation 0 holds the grammar's centre (the seed gait, the swept s-d values) as one
    # of its individuals, so a search can only improve on where it starts. GEVA has no seeding
    # (PonyGE2 has seed individuals); switch off for GEVA's pure RampedFullGrow start.
    seed_individual: bool = True
    # Final selection: a candidate must also walk the validation cycles at this floor friction and
    # after lateral kicks of +-this velocity at cycle 2 (walking-notes: optimising the worst of a
    # nominal and two kicked rollouts raised push tolerance from 100 N to 500 N). [ESTIMATE]s.
    selection_friction: float = 0.6
    selection_kick_mps: float = 0.1

    def __post_init__(self) -> None:
        if self.approach not in APPROACHES:
            raise InputError(f"--approach: expected one of {', '.join(APPROACHES)}, got {self.approach!r}")
        if self.optimiser not in OPTIMISERS:
            raise InputError(f"--optimiser: expected one of {', '.join(OPTIMISERS)}, got {self.optimiser!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"--seed: expected a whole number >= 0, got {self.seed!r}")

    @property
    def horse(self) -> HorseRef:
        return HorseRef(float(self.age_days), self.conformation, self.breed_file)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["params"] = asdict(self.params)
        d["conformation"] = dict(self.conformation)
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> OptimiseConfig:
        """The inverse of `to_json` (a run directory's config.json)."""
        from equigait.ge import params_from_mapping

        kw = dict(d)
        kw["params"] = params_from_mapping(dict(d["params"]), "config.json params")
        kw["conformation"] = tuple(sorted(dict(d["conformation"]).items()))
        gait_kw: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in d["gait_fitness"].items()
        }
        kw["gait_fitness"] = GaitFitnessConfig(**gait_kw)
        sd_kw: dict[str, Any] = dict(d["sd_fitness"])
        kw["sd_fitness"] = SDFitnessConfig(**sd_kw)
        return cls(**kw)


@dataclass(frozen=True)
class PhaseOutcome:
    name: str
    mode: str
    best_phenotype: str
    best_fitness: float
    evaluations: int
    cache_hits: int
    wall_s: float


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


def _json_default(o: object) -> object:
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def _finite(o: object) -> object:
    """JSON has no inf or NaN: a fallen horse's cost of transport (inf) is written as null."""
    if isinstance(o, float | np.floating):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_finite(v) for v in o]
    if isinstance(o, np.ndarray):
        return _finite(o.tolist())
    return o


def write_json(path: Path, payload: object) -> None:
    atomic_write_text(
        path, json.dumps(_finite(payload), indent=2, default=_json_default, allow_nan=False) + "\n"
    )


def phase_seed(seed: int, index: int) -> int:
    """Independent seed of phase `index` of a run; below 2**31 so every optimiser (pycma) takes it."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1, np.uint32)[0]) % (2**31 - 1)


def phase_plan(approach: str, generations: int) -> list[tuple[str, str, int]]:
    """(phase name, mode, generations) in order."""
    if approach == "sequential":
        return [("sd", "sd", generations), ("gait", "gait", generations)]
    if approach == "parallel":
        return [("combined", "combined", generations)]
    half = max(1, generations // 2)
    return [("sd_1", "sd", half), ("gait_1", "gait", half), ("sd_2", "sd", half), ("gait_2", "gait", half)]


class Pipeline:
    """One optimisation run. `run()` does (or finishes) it; the run directory is the state."""

    def __init__(
        self,
        config: OptimiseConfig,
        out_dir: str | Path,
        *,
        executor: Executor | None = None,
        nthread: int = 0,
        progress: Callable[[Progress], None] | None = None,
        base_gait: Gait | None = None,
        base_range: BaseRange | None = None,
    ) -> None:
        """`base_gait` / `base_range` replace the shipped calibration (used by calibration itself)."""
        self.config = config
        self.out = Path(out_dir)
        self.executor = executor
        self.progress = progress
        self.sim = SimConfig(cycles=config.cycles, nthread=nthread)
        self.sim_validation = SimConfig(cycles=config.validation_cycles, nthread=nthread)
        # Validate everything before any simulation starts.
        self.spec = config.horse.spec()
        self.base_spec = build_spec(ADULT_AGE_DAYS)
        self.base_range = base_range or load_base_range(
            Path(config.base_range_file) if config.base_range_file else None
        )
        if base_gait is None:
            base_gait = load_base_gait(Path(config.base_gait_file) if config.base_gait_file else None)
        self.seed_gait = scaled_gait(base_gait, self.spec.hip_height_m, self.base_spec.hip_height_m)
        self.walk_seed = scaled_gait(seed_gait(), self.spec.hip_height_m, self.base_spec.hip_height_m)
        # the sweep's multipliers scale this horse's own mass-scaled defaults (k = c m g h)
        self.base_kp, self.base_kv = default_gains(self.spec)
        self._prepare_dir()

    @property
    def n_phases(self) -> int:
        return len(phase_plan(self.config.approach, self.config.params.generations))

    # ------------------------------------------------------------------ run directory
    def _prepare_dir(self) -> None:
        cfg = self.config.to_json()
        path = self.out / "config.json"
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            probe = self.out / ".write-test"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise InputError(
                f"output directory is not writable: {exc.strerror}", source=str(self.out)
            ) from None
        if path.exists():
            old = json.loads(path.read_text())
            if old != json.loads(json.dumps(cfg, default=_json_default)):
                raise InputError(
                    "holds a run with another configuration; resume it with the same options or use another --out",
                    source=str(self.out),
                )
        else:
            write_json(path, cfg)
        # Grammars already in the run directory (written earlier, perhaps edited) must parse now,
        # not after the sweep has run.
        for g in sorted((self.out / "grammars").glob("*.bnf")) if (self.out / "grammars").is_dir() else []:
            parse_grammar(g.read_text(encoding="utf-8"), source=str(g))

    def evaluator(
        self, mode: str, gait: Gait, k: npt.ArrayLike, b: npt.ArrayLike, *, sim: SimConfig | None = None
    ) -> PhenotypeFitness:
        return PhenotypeFitness(
            horse=self.config.horse,
            sim=sim or self.sim,
            mode=mode,
            gait=gait,
            k=tuple(float(x) for x in np.asarray(k, dtype=np.float64)),
            b=tuple(float(x) for x in np.asarray(b, dtype=np.float64)),
            gait_config=self.config.gait_fitness,
            sd_config=self.config.sd_fitness,
        )

    # ------------------------------------------------------------------ steps
    def run_sweep(self, *, geometric: bool = False, name: str = "sweep.json") -> SweepResult:
        path = self.out / name
        if path.exists():
            return SweepResult.from_json(json.loads(path.read_text()))
        ev = self.evaluator("sd", self.seed_gait, [0.0] * 12, [0.0] * 12)
        result = sweep(
            ev,
            self.seed_gait,
            self.base_kp,
            self.base_kv,
            self.base_range,
            k_steps=self.config.sweep_k_steps,
            b_steps=self.config.sweep_b_steps,
            geometric=geometric,
        )
        write_json(path, result.to_json())
        return result

    def run_phase(
        self, index: int, name: str, mode: str, generations: int, gait: Gait, k: np.ndarray, b: np.ndarray
    ) -> PhaseOutcome:
        phase_dir = self.out / "phases" / f"{index}_{name}"
        done = phase_dir / "phase.json"
        if done.exists():
            return PhaseOutcome(**json.loads(done.read_text()))
        gs = gait_space(gait)
        ss = sd_space(k, b)
        grammars = self.out / "grammars"
        grammars.mkdir(exist_ok=True)
        if mode == "sd":
            text = grammar_writer.sd_grammar(ss)
            box = Box(gait=None, sd=ss)
            centre = grammar_writer.sd_genome(ss, k, b)
        elif mode == "gait":
            text = grammar_writer.gait_grammar(gs)
            box = Box(gait=gs, sd=None)
            centre = grammar_writer.gait_centre_genome(gs)
        else:
            text = grammar_writer.combined_grammar(ss, gs)
            box = Box(gait=gs, sd=ss)
            centre = grammar_writer.sd_genome(ss, k, b) + grammar_writer.gait_centre_genome(gs)
        written = text
        grammar_file = grammars / f"{name}.bnf"
        if grammar_file.exists():
            # The user may have edited the written grammar before (re)starting: it is theirs now.
            text = grammar_file.read_text(encoding="utf-8")
        else:
            atomic_write_text(grammar_file, text)
        fitness = self.evaluator(mode, gait, k, b)
        params = replace(self.config.params, generations=generations)
        seed = phase_seed(self.config.seed, index)
        t0 = time.perf_counter()
        n_phases = self.n_phases

        def report(row: GenerationStats) -> None:
            if self.progress is not None:
                rate = row.evaluations / row.wall_s if row.wall_s > 0 else 0.0
                self.progress(
                    Progress(name, index, n_phases, row.generation, generations, row.best, row.mean, rate)
                )

        if self.config.optimiser == "ge":
            # the centre genome belongs to the grammar as written; a grammar the user edited gets none
            seeds = [centre] if self.config.seed_individual and text == written else []
            engine, observers = open_run(
                parse_grammar(text, source=str(grammar_file), dialect=dialect_for(params.codon_consumption)),
                params,
                seed,
                phase_dir,
                resume=True,
                seed_genomes=seeds,
            )
            for row in engine.stats:
                report(row)
            res = engine.run(
                fitness, self.executor, callbacks=[lambda _e, row: report(row)], observers=observers
            )
            outcome = PhaseOutcome(
                name,
                mode,
                res.best_phenotype,
                res.best_fitness,
                res.total_evaluations,
                int(sum(s.cache_hits for s in res.stats)),
                time.perf_counter() - t0,
            )
        else:
            cres = run_cmaes(
                box,
                fitness,
                population=params.population_size,
                generations=generations,
                seed=seed,
                out_dir=phase_dir,
                evaluate=self.executor.evaluate if self.executor else None,
                on_generation=report,
            )
            outcome = PhaseOutcome(
                name,
                mode,
                cres.best_phenotype,
                cres.best_fitness,
                cres.total_evaluations,
                0,
                time.perf_counter() - t0,
            )
        write_json(done, asdict(outcome))
        return outcome

    def run(self) -> dict[str, Any]:
        sw = self.run_sweep()
        gait, k, b = self.seed_gait, np.array(sw.k), np.array(sw.b)
        outcomes: list[PhaseOutcome] = []
        for index, (name, mode, gens) in enumerate(
            phase_plan(self.config.approach, self.config.params.generations)
        ):
            o = self.run_phase(index, name, mode, gens, gait, k, b)
            if index == self.n_phases - 1 and mode != "sd":
                o = self.select_robust(index, o, gait, k, b)
            outcomes.append(o)
            ph = parse_phenotype(o.best_phenotype, source=f"{name} best phenotype")
            if mode in ("sd", "combined"):
                k, b = sd_of(ph, gait_channels())
            if mode in ("gait", "combined"):
                gait = gait_of(ph, limb_phases=gait.limb_phases, fallback=gait)
        return self.finish(sw, outcomes, gait, k, b)

    def select_robust(
        self, index: int, o: PhaseOutcome, gait: Gait, k: np.ndarray, b: np.ndarray
    ) -> PhaseOutcome:
        """The final answer: of the last search's `SELECTION_CANDIDATES` best distinct phenotypes (by
        fitness, from every generation), the best one that also walks the validation cycles without
        falling; the search's best if none does. Open-loop gaits optimised on a few cycles can drift
        and fall later, and a near-best one that stays up is what a user wants to play."""
        phase_dir = self.out / "phases" / f"{index}_{o.name}"
        path = phase_dir / "selection.json"
        if path.exists():
            return PhaseOutcome(**json.loads(path.read_text())["outcome"])
        ck = phase_dir / "checkpoint.json"
        if not ck.exists():  # CMA-ES keeps no phenotype table: its best stands
            return o
        cache: dict[str, float] = json.loads(ck.read_text())["cache"]
        ranked = sorted(cache.items(), key=lambda kv: (kv[1], kv[0]))[:SELECTION_CANDIDATES]
        ev = self.evaluator(o.mode, gait, k, b, sim=self.sim_validation)
        cands = [ev.candidate(p) for p, _ in ranked]
        metrics = ev.simulate(cands).metrics
        walks = ~(np.asarray(metrics.fallen) | np.asarray(metrics.diverged))
        validation_fitness = gait_fitness(metrics, self.config.gait_fitness, cycles=ev.measured_cycles)
        robust = walks.copy()
        for cond in self.selection_conditions():
            ec = self.evaluator(o.mode, gait, k, b, sim=replace(self.sim_validation, **cond))
            mc = ec.simulate(cands).metrics
            robust &= ~(np.asarray(mc.fallen) | np.asarray(mc.diverged))
        # the robust candidate that walks the validation run best; else the best that walks it
        pool = robust if robust.any() else walks
        rank = int(np.argmin(np.where(pool, validation_fitness, np.inf))) if pool.any() else 0
        chosen = replace(o, best_phenotype=ranked[rank][0], best_fitness=float(ranked[rank][1]))
        write_json(
            path,
            {
                "outcome": asdict(chosen),
                "candidates": [
                    {
                        "fitness": f,
                        "walks_validation": bool(w),
                        "robust": bool(r),
                        "validation_fitness": float(v),
                    }
                    for (_, f), w, r, v in zip(ranked, walks, robust, validation_fitness, strict=True)
                ],
                "conditions": self.selection_conditions(),
                "chosen_rank": rank,
                "validation_cycles": self.config.validation_cycles,
            },
        )
        return chosen

    def selection_conditions(self) -> list[dict[str, Any]]:
        """The harder conditions a final candidate must also walk (validation cycles each)."""
        conds: list[dict[str, Any]] = []
        if self.config.selection_friction > 0:
            conds.append({"friction": self.config.selection_friction})
        if self.config.selection_kick_mps > 0:
            conds += [
                {"kick_mps": v, "kick_cycle": 2.0}
                for v in (self.config.selection_kick_mps, -self.config.selection_kick_mps)
            ]
        return conds

    def _selection_summary(self, index: int, name: str) -> dict[str, Any] | None:
        path = self.out / "phases" / f"{index}_{name}" / "selection.json"
        if not path.exists():
            return None
        d = json.loads(path.read_text())
        return {k: v for k, v in d.items() if k != "outcome"}

    def load_phenotype(self, text: str, *, source: str) -> Candidate:
        """A phenotype a user wrote by hand, checked against the bounds of this run's first grammars
        (gait around the seed gait, s-d around the sweep's values); parts it leaves out come from the
        run's best result, or from the seed gait and the sweep when the run has not finished."""
        sweep_path = self.out / "sweep.json"
        if not sweep_path.exists():
            raise InputError(
                "the run has no s-d sweep yet: run `equigait optimise` first", source=str(self.out)
            )
        sw = SweepResult.from_json(json.loads(sweep_path.read_text()))
        ph = parse_phenotype(text, source=source)
        gait, k, b = self.seed_gait, np.array(sw.k), np.array(sw.b)
        best = self.out / "best_phenotype.txt"
        if best.exists():
            bp = parse_phenotype(best.read_text(), source=str(best))
            gait = gait_of(bp, limb_phases=gait.limb_phases, fallback=gait)
            k, b = sd_of(bp, gait_channels())
        if ph.has_gait():
            check_gait(ph, gait_space(self.seed_gait), source=source, partial=True)
            gait = gait_of(ph, limb_phases=gait.limb_phases, fallback=gait)
        if ph.has_sd():
            check_sd(ph, sd_space(sw.k, sw.b), source=source, partial=True)
            chans = gait_channels()
            k = np.array([ph.k.get(c, k[i]) for i, c in enumerate(chans)])
            b = np.array([ph.b.get(c, b[i]) for i, c in enumerate(chans)])
        if not ph.has_gait() and not ph.has_sd():
            raise InputError("holds no statement", source=source)
        return Candidate(gait, k, b)

    # ------------------------------------------------------------------ outputs
    def finish(
        self, sw: SweepResult, outcomes: list[PhaseOutcome], gait: Gait, k: np.ndarray, b: np.ndarray
    ) -> dict[str, Any]:
        kp, kv = channel_gains_to_joints(k, b)
        gait = replace(gait, name="best_gait")
        save_gait(
            gait,
            self.out / "best_gait.toml",
            header=f"Best gait for a {self.config.age_days:g}-day horse (equigait optimise)",
        )
        save_sd(self.out / "best_sd.toml", kp, kv, name="best_sd", age_days=float(self.config.age_days))
        gs = gait_space(self.seed_gait)
        best_text = format_sd(k, b, gait_channels()) + "\n" + format_gait(gait, gs)
        atomic_write_text(self.out / "best_phenotype.txt", best_text + "\n")

        opt = self.evaluator("combined", gait, k, b)
        val = self.evaluator("combined", gait, k, b, sim=self.sim_validation)
        cands = [
            Candidate(gait, k, b),
            Candidate(self.seed_gait, np.array(sw.k), np.array(sw.b)),
            Candidate(self.walk_seed, np.array(sw.k), np.array(sw.b)),
        ]
        m = opt.simulate(cands).metrics
        mv = val.simulate(cands[:1]).metrics
        cyc = opt.measured_cycles
        g = gait_fitness(m, self.config.gait_fitness, cycles=cyc)
        s = sd_fitness(m, self.config.sd_fitness)
        pred = predict(self.spec.hip_height_m, self.config.gait_fitness.froude)
        result = {
            "age_days": self.config.age_days,
            "approach": self.config.approach,
            "optimiser": self.config.optimiser,
            "seed": self.config.seed,
            "mass_kg": self.spec.mass_kg,
            "hip_height_m": self.spec.hip_height_m,
            "froude_target": asdict(pred),
            "sweep_best_multipliers": list(sw.best),
            "sweep_on_edge": sw.on_edge,
            "best_fitness": outcomes[-1].best_fitness,
            "gait_fitness": float(g[0]),
            "sd_fitness": float(s[0]),
            "combined_fitness": float(g[0] + s[0]),
            "base_gait_fitness": float(g[1]),
            "seed_gait_fitness": float(g[2]),
            "metrics": m.candidate(0),
            "validation_cycles": self.config.validation_cycles,
            "validation": mv.candidate(0),
            "phases": [asdict(o) for o in outcomes],
            "selection": self._selection_summary(len(outcomes) - 1, outcomes[-1].name),
            "evaluations": int(sum(o.evaluations for o in outcomes))
            + len(sw.k_multipliers) * len(sw.b_multipliers),
            "cache_hits": int(sum(o.cache_hits for o in outcomes)),
            "wall_s": float(sum(o.wall_s for o in outcomes)),
        }
        write_json(self.out / "result.json", result)
        self.write_stats(outcomes)
        return result

    def write_stats(self, outcomes: list[PhaseOutcome]) -> None:
        rows: list[dict[str, Any]] = []
        offset = 0
        for index, o in enumerate(outcomes):
            path = self.out / "phases" / f"{index}_{o.name}" / "stats.csv"
            with open(path, newline="") as f:
                phase_rows = list(csv.DictReader(f))
            for r in phase_rows:
                rows.append({"phase": o.name, "mode": o.mode, "step": offset + int(r["generation"]), **r})
            offset += len(phase_rows)
        cols = ["phase", "mode", "step", *STATS_COLUMNS]
        lines = [",".join(cols)] + [",".join(str(r[c]) for c in cols) for r in rows]
        atomic_write_text(self.out / "stats.csv", "\n".join(lines) + "\n")
        from equigait.optimise.plots import fitness_plot

        fitness_plot(
            rows,
            self.out / "fitness.png",
            title=f"{self.config.approach} ({self.config.optimiser}), {self.config.age_days:g} d",
        )


def open_executor(
    kind: str, *, workers: int | None = None, address: str | None = None
) -> tuple[Executor | None, int]:
    """The executor for `--executor`, and the rollout threads each simulator should use."""
    if kind not in EXECUTORS:
        raise InputError(f"--executor: expected one of {', '.join(EXECUTORS)}, got {kind!r}")
    if kind == "inprocess":
        return None, 0
    return make_executor(kind, workers=workers, address=address), 1


def stats_rows(path: Path) -> list[Mapping[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
