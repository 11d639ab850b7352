"""The Fig. 2 pipeline for one generated horse, resumable from its run directory.

    base-model calibration (shipped)  ->  horse of the requested age      (`calibration_data`)
      -> base gait transferred by dynamic similarity                       (`transfer`)
      -> s-d range sweep                                                   (`sweep`)
      -> GrammarWriter -> the phases of the chosen approach, each one search (`config.phase_plan`,
         GE or CMA-ES through one interface)                               (`grammar_writer`, `search`)
      -> final selection over the validation cycles, from the last search's archive (`selection`)
      -> best_sd.toml, best_gait.toml, result.json, stats.csv, fitness.png  (`reporting`)

Each phase runs in its own folder with its own checkpoint and writes `phase.json` when it is done,
so a killed run, started again with the same command, skips finished phases and resumes the
unfinished one from its last generation (`rundir`). The run folder is locked while a run works on
it. Seeds: phase i of a run with seed s uses `phase_seed(s, i)`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from equigait.anatomy.names import gait_channels
from equigait.gait import Gait
from equigait.ge import GenerationStats, map_genome, parse_grammar
from equigait.ge.executors import Executor
from equigait.io import write_json
from equigait.jobs import exclusive_dir
from equigait.optimise import calibration_data as cal
from equigait.optimise import grammar_writer
from equigait.optimise.config import ADULT_AGE_DAYS, OptimiseConfig, phase_plan, phase_seed
from equigait.optimise.encoding import Box
from equigait.optimise.evaluate import Candidate, PhenotypeFitness
from equigait.optimise.phenotype import gait_of, parse_phenotype, sd_of
from equigait.optimise.playback import load_phenotype
from equigait.optimise.reporting import Answer, write_result
from equigait.optimise.rundir import PhaseOutcome, RunDir
from equigait.optimise.search import (
    SEARCHES,
    Progress,
    SearchProblem,
    consumption,
    load_archive,
    open_executor,
)
from equigait.optimise.selection import select_robust
from equigait.optimise.space import gait_space, sd_space
from equigait.optimise.sweep import SweepResult, sweep
from equigait.optimise.transfer import start_point
from equigait.physics.sim_config import SimConfig
from equigait.physics.stability import spring_limit

# Kept importable from here for the callers of the one-module pipeline.
__all__ = ["ADULT_AGE_DAYS", "OptimiseConfig", "Pipeline", "Progress", "open_executor", "phase_plan"]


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
        base_range: cal.BaseRange | None = None,
        calibration_start: Gait | None = None,
    ) -> None:
        """`base_gait` / `base_range` replace the shipped calibration (used by calibration itself);
        `calibration_start`: a calibration's first-round centre, pinned with them in the folder's
        calibration fingerprint. Everything is validated here, before any simulation starts."""
        self.config = config
        self.dir = RunDir(out_dir)
        self.out = self.dir.root
        self.executor = executor
        self.progress = progress
        self.sim = SimConfig(
            cycles=config.cycles, timestep=config.timestep, nthread=nthread, backend=config.backend,
            cone=config.cone,
        )  # fmt: skip
        self.sim_validation = replace(self.sim, cycles=config.validation_cycles)
        self.spec = config.horse.spec()
        self.base_range = base_range or cal.load_base_range(
            Path(config.base_range_file) if config.base_range_file else None, cone=config.cone
        )
        if base_gait is None:
            base_gait = cal.load_base_gait(Path(config.base_gait_file) if config.base_gait_file else None)
        self.start = start_point(self.spec, base_gait)
        # the search's start (its centre individual's gait): the base gait, transferred to this horse;
        # not the walk seed (`self.start.walk_seed`), which is only scored for reference
        self.base_gait = self.start.base_gait
        self.plan = phase_plan(config.approach, config.params.generations)
        fingerprint = cal.calibration_fingerprint(self.base_range, base_gait, start_gait=calibration_start)
        self.dir.prepare(config, calibration=fingerprint)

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
            score_frictions=self.config.score_frictions,
            score_start_ramps=self.config.score_start_ramps,
        )

    # ------------------------------------------------------------------ Fig. 2
    def run(self) -> dict[str, Any]:
        with exclusive_dir(self.out, "equigait optimise"):
            sw = self.run_sweep()
            gait, k, b = self.base_gait, np.array(sw.k), np.array(sw.b)
            outcomes: list[PhaseOutcome] = []
            for index, (name, mode, gens) in enumerate(self.plan):
                o = self.run_phase(index, name, mode, gens, gait, k, b)
                if index == len(self.plan) - 1 and mode != "sd":
                    o = self.select(index, o, gait, k, b)
                outcomes.append(o)
                ph = parse_phenotype(o.best_phenotype, source=f"{name} best phenotype")
                if mode in ("sd", "combined"):
                    k, b = sd_of(ph, gait_channels())
                if mode in ("gait", "combined"):
                    gait = gait_of(ph, limb_phases=gait.limb_phases, fallback=gait)
            return write_result(
                self.dir,
                self.config,
                self.spec,
                self.start,
                sw,
                outcomes,
                Answer(gait, k, b),
                opt=self.evaluator("combined", gait, k, b),
                val=self.evaluator("combined", gait, k, b, sim=self.sim_validation),
            )

    def run_sweep(self, *, geometric: bool = False, name: str = "sweep.json") -> SweepResult:
        done = self.dir.sweep(name)
        if done is not None:
            return done
        t0 = time.perf_counter()
        ev, cfg = self.evaluator("sd", self.base_gait, [0.0] * 12, [0.0] * 12), self.config
        limit = spring_limit(self.spec, self.start.base_kp, cfg.timestep)  # omega*dt 1: grow k no further
        result = sweep(
            ev, self.base_gait, self.start.base_kp, self.start.base_kv, self.base_range,
            k_steps=cfg.sweep_k_steps, b_steps=cfg.sweep_b_steps, geometric=geometric,
            extend_steps=cfg.sweep_extend_steps, k_limit=limit,
        )  # fmt: skip
        write_json(self.dir.file(name), result.to_json())
        write_json(self.dir.file("timing.json"), {"sweep_s": time.perf_counter() - t0})
        return result

    def run_phase(
        self, index: int, name: str, mode: str, generations: int, gait: Gait, k: np.ndarray, b: np.ndarray
    ) -> PhaseOutcome:
        done = self.dir.outcome(index, name)
        if done is not None:
            return done
        problem = self.problem(index, name, mode, generations, gait, k, b)

        def report(row: GenerationStats) -> None:
            if self.progress is not None:
                rate = row.evaluations / row.wall_s if row.wall_s > 0 else 0.0
                at = (row.generation, generations, row.best, row.mean, rate)
                self.progress(Progress(name, index, len(self.plan), *at))

        res = SEARCHES[self.config.optimiser].run(problem, executor=self.executor, on_generation=report)
        outcome = PhaseOutcome(
            name, mode, res.best_phenotype, res.best_fitness, res.evaluations, res.cache_hits, res.wall_s
        )
        self.dir.write_outcome(index, outcome)
        return outcome

    def problem(
        self, index: int, name: str, mode: str, generations: int, gait: Gait, k: np.ndarray, b: np.ndarray
    ) -> SearchProblem:
        """The GrammarWriter's grammar and box of one phase, centred on (gait, k, b)."""
        gs, ss = gait_space(gait), sd_space(k, b)
        if mode == "sd":
            written, box = grammar_writer.sd_grammar(ss), Box(gait=None, sd=ss)
            centre = grammar_writer.sd_genome(ss, k, b)
        elif mode == "gait":
            written, box = grammar_writer.gait_grammar(gs), Box(gait=gs, sd=None)
            centre = grammar_writer.gait_centre_genome(gs)
        else:
            written, box = grammar_writer.combined_grammar(ss, gs), Box(gait=gs, sd=ss)
            centre = grammar_writer.sd_genome(ss, k, b) + grammar_writer.gait_centre_genome(gs)
        text, path = self.dir.grammar(name, written)
        # the centre genome belongs to the grammar as written; a grammar the user edited gets none
        start = self.config.seed_individual and text == written
        params = replace(self.config.params, generations=generations)
        mapped = map_genome(
            parse_grammar(text), centre, max_wraps=params.max_wraps, consumption=consumption(params)
        )
        return SearchProblem(
            mode=mode,
            grammar_text=text,
            grammar_source=str(path),
            box=box,
            start_phenotype=mapped.phenotype if start and mapped.valid else None,
            start_genome=tuple(centre) if start else None,
            fitness=self.evaluator(mode, gait, k, b),
            params=params,
            seed=phase_seed(self.config.seed, index),
            out_dir=self.dir.phase_dir(index, name),
        )

    def select(self, index: int, o: PhaseOutcome, gait: Gait, k: np.ndarray, b: np.ndarray) -> PhaseOutcome:
        """The final answer, from the last search's archive (`selection.select_robust`)."""
        done = self.dir.selection(index, o.name)
        if done is not None:
            return PhaseOutcome(**done["outcome"])
        archive = load_archive(self.dir.phase_dir(index, o.name))
        val = self.evaluator(o.mode, gait, k, b, sim=self.sim_validation)
        harder = [
            self.evaluator(o.mode, gait, k, b, sim=replace(self.sim_validation, **cond))
            for cond in self.config.selection_conditions()
        ]
        finer = [
            self.evaluator(o.mode, gait, k, b, sim=replace(self.sim_validation, timestep=dt))
            for dt in self.config.finer_timesteps()
        ]
        chosen, doc = select_robust(
            o,
            archive,
            val,
            self.config.validation_cycles,
            harder=harder,
            finer=finer,
            candidates=self.config.selection_candidates,
            walk_checks=self.config.selection_walk_checks,
            start_same_walk=self.config.selection_start_same_walk,
        )
        self.dir.write_selection(index, o.name, doc)
        return chosen

    def load_phenotype(self, text: str, *, source: str) -> Candidate:
        return load_phenotype(self.dir, self.base_gait, text, source=source)
