"""Scoring phenotypes: text -> simulator parameters -> one batch of simulations -> fitness.

`PhenotypeFitness` is the batch fitness callable GE and CMA-ES call. It is a frozen, picklable
description (horse, simulation, search mode, fixed parts); the simulator itself is built once per
process and reused, so a process pool or Ray worker pays for the model only on its first batch.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from equigait.anatomy.names import gait_channels, joint_names
from equigait.fitness import GaitFitnessConfig, SDFitnessConfig, gait_fitness, sd_fitness
from equigait.gait import Gait
from equigait.optimise.horse import HorseRef
from equigait.optimise.phenotype import gait_of, parse_phenotype, sd_of
from equigait.optimise.space import channel_gains_to_joints
from equigait.physics.metrics_types import Metrics
from equigait.physics.mjx_backend import MjxSimulator, make_simulator
from equigait.physics.rollout import BatchResult, BatchSimulator
from equigait.physics.sim_config import SimConfig, started_from

MODES = ("sd", "gait", "combined")


# Held while a process's simulators are looked up and run: a simulator reuses its buffers between
# calls, and runs advanced in lockstep (optimise/lockstep.py) share them across threads.
_SIMULATORS = threading.RLock()


@functools.lru_cache(maxsize=4)
def simulator(horse: HorseRef, config: SimConfig) -> BatchSimulator | MjxSimulator:
    """One simulator per (horse, config) per process, kept alive between generations; the engine
    is `config.backend` (C MuJoCo or MJX, `physics.mjx_backend.make_simulator`)."""
    return make_simulator(None, horse.spec(), config)  # type: ignore[no-any-return]


@dataclass(frozen=True)
class Candidate:
    gait: Gait
    k: np.ndarray  # per gait channel
    b: np.ndarray


@dataclass(frozen=True)
class PhenotypeFitness:
    """mode "sd": phenotypes hold k and b, the gait is `gait`; "gait": phenotypes hold the gait, k and
    b are fixed; "combined": phenotypes hold both. See `score` for what each mode minimises."""

    horse: HorseRef
    sim: SimConfig
    mode: str
    gait: Gait  # the fixed gait (mode "sd"), or the fallback for channels a phenotype omits
    k: tuple[float, ...]  # fixed per-channel k (mode "gait")
    b: tuple[float, ...]
    gait_config: GaitFitnessConfig
    sd_config: SDFitnessConfig
    # Given: every candidate is simulated on a floor of each of these frictions (in place of the
    # nominal `sim.friction`; list it to score it too) and scored by its worst run: the same floor
    # with another grip (physics/sim_config.py). A real walk walks on a wet field and on rubber
    # matting alike. Empty: the nominal floor only.
    score_frictions: tuple[float, ...] = ()
    # Given: every candidate is also started from standing with its targets ramped in over each of
    # these many cycles (in place of `sim.ramp_cycles`; list it to score it too), each start measured
    # over as many cycles as the nominal one (sim_config.started_from), and scored by its worst run:
    # the open-loop horse has several limit cycles and its start picks one, so a walk selected from
    # one start can fall from another (bench/results/floor_switch_2026-12-24.md). With
    # `score_frictions`, every floor from every start. Empty: the nominal start only.
    score_start_ramps: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")

    @property
    def measured_cycles(self) -> int:
        return int(round(self.sim.cycles - self.sim.warmup_cycles))

    def scored_sims(self) -> list[SimConfig]:
        """The simulations every candidate is scored on, its worst counting: each floor of
        `score_frictions` (or the nominal) from each start of `score_start_ramps` (or the nominal)."""
        if not self.score_frictions and not self.score_start_ramps:
            return [self.sim]
        floors = [replace(self.sim, friction=mu) for mu in self.score_frictions] or [self.sim]
        if not self.score_start_ramps:
            return floors
        return [started_from(floor, ramp) for floor in floors for ramp in self.score_start_ramps]

    def candidate(self, phenotype: str) -> Candidate:
        ph = parse_phenotype(phenotype)
        channels = gait_channels()
        if self.mode == "sd":
            k, b = sd_of(ph, channels)
            return Candidate(self.gait, k, b)
        gait = gait_of(ph, limb_phases=self.gait.limb_phases, fallback=self.gait)
        if self.mode == "gait":
            return Candidate(gait, np.asarray(self.k), np.asarray(self.b))
        k, b = sd_of(ph, channels)
        return Candidate(gait, k, b)

    def simulate(
        self,
        candidates: Sequence[Candidate],
        *,
        record_qpos: bool = False,
        sim_config: SimConfig | None = None,
    ) -> BatchResult:
        kp = np.empty((len(candidates), len(joint_names())))
        kv = np.empty_like(kp)
        for i, c in enumerate(candidates):
            kp[i], kv[i] = channel_gains_to_joints(c.k, c.b)
        with _SIMULATORS:
            sim = simulator(self.horse, sim_config or self.sim)
            return sim.run([c.gait for c in candidates], kp, kv, record_qpos=record_qpos)

    def score(self, metrics: Metrics) -> np.ndarray:
        """Gait search: the gait fitness (Section 5.1). s-d search and combined search: the gait
        fitness plus the s-d component, as Section 6.1 scores the s-d optimisation ("the fitness
        function described in Section 5.1", with the extra s-d component of Section 5.1's end); the
        tracking-only s-d fitness of Section 5.2 scores the rapid range sweep (`sweep`)."""
        g = gait_fitness(metrics, self.gait_config, cycles=self.measured_cycles)
        if self.mode == "gait":
            return g
        return g + sd_fitness(metrics, self.sd_config)

    def __call__(self, phenotypes: Sequence[str]) -> list[float]:
        if not phenotypes:
            return []
        cands = [self.candidate(p) for p in phenotypes]
        sims = self.scored_sims()
        if sims == [self.sim]:
            return [float(v) for v in self.score(self.simulate(cands).metrics)]
        runs = [self.score(self.simulate(cands, sim_config=sim).metrics) for sim in sims]
        return [float(v) for v in np.max(np.stack(runs), axis=0)]
